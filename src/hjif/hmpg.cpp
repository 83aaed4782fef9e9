// .hmpg: the MPEG-I Haptics binary stream (ISO/IEC 23090-31 MIHS units) as
// the MPEG reference software writes and reads it (src/hjif/README.md,
// ".hmpg"): an initialization unit (timing and metadata packets), then
// temporal units of data packets, one per 128-tick window, silent units over
// the gaps. Bit fields are most significant bit first.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "hjif/hjif.h"

namespace haptic::hjif {
namespace {

// Unit types and packet types (their order in the reference software).
enum Unit : uint32_t { kInitialization = 0, kTemporal = 1, kSpatial = 2, kSilent = 3 };
enum Packet : uint32_t {
  kTiming = 0,
  kMetadataHaptics = 1,
  kMetadataPerception = 2,
  kMetadataChannel = 3,
  kMetadataBand = 4,
  kData = 5,
  kEffectLibrary = 6,
  kCrc32 = 7,
  kCrc16 = 8,
  kGlobalCrc16 = 9,
  kGlobalCrc32 = 10,
  kInitializationTiming = 11
};
constexpr uint32_t kPacketTicks = 128;    // the reference's default packet duration
constexpr uint32_t kBandCurve = 1;        // band_type Curve
constexpr double kMaxFloat = 10000.0;     // range of the 32-bit "float" fields
constexpr size_t kUnitHeaderBytes = 9;    // 6+2+4+24+32+4 bits
constexpr size_t kPacketHeaderBytes = 3;  // 6+17+1 bits
constexpr uint32_t kMaxPacketPayload = (1u << 17) - 1;

// Perception modalities by code.
const char *const kModalities[] = {"Other",    "Pressure",      "Acceleration",         "Velocity",
                                   "Position", "Temperature",   "Vibrotactile",         "Water",
                                   "Wind",     "Force",         "Vibrotactile Texture", "Stiffness",
                                   "Friction", "Electrotactile"};
int modality_code(const std::string &m) {
  for (int i = 0; i < int(sizeof kModalities / sizeof *kModalities); ++i)
    if (m == kModalities[i]) return i;
  if (m == "Vibration") return 6;
  if (m == "Kinesthetic") return 9;
  if (m == "Texture") return 10;
  return -1;
}

struct Bits {
  std::string bytes;
  size_t nbits = 0;
  bool truncate = false;  // Quantisation::Truncate
  void put(uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) {
      if (nbits % 8 == 0) bytes.push_back(0);
      if ((v >> i) & 1u) bytes.back() = char(uint8_t(bytes.back()) | (0x80u >> (nbits % 8)));
      ++nbits;
    }
  }
  void str(const std::string &s) {
    put(s.size(), 8);
    for (char c : s) put(uint8_t(c), 8);
  }
  // A value in [lo, hi] on n bits, code = value's place × (2^n − 1), rounded.
  // Truncate: as the reference writer, in float then truncated.
  void real(double v, double lo, double hi, int n) {
    const double top = double((uint64_t(1) << n) - 1);
    if (truncate) {
      const float u = std::clamp((float(v) - float(lo)) / (float(hi) - float(lo)), 0.0f, 1.0f);
      put(uint64_t(double(u) * top), n);
      return;
    }
    const double u = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    put(uint64_t(std::llround(u * top)), n);
  }
};

struct Reader {
  const uint8_t *p = nullptr;
  size_t end_bit = 0, bit = 0;
  size_t base = 0;  // byte offset of p in the file
  std::string *err = nullptr;
  bool failed = false;
  bool fail(const std::string &what) {
    if (!failed && err) *err = "byte " + std::to_string(base + bit / 8) + ": " + what;
    failed = true;
    return false;
  }
  bool get(int n, uint64_t *v, const char *field) {
    if (failed) return false;
    if (end_bit - bit < size_t(n))
      return fail(std::string(field) + ": truncated (the packet ends before it)");
    uint64_t x = 0;
    for (int i = 0; i < n; ++i, ++bit) x = (x << 1) | ((p[bit / 8] >> (7 - bit % 8)) & 1u);
    *v = x;
    return true;
  }
  uint64_t u(int n, const char *field) {
    uint64_t v = 0;
    get(n, &v, field);
    return v;
  }
  bool str(std::string *s, const char *field) {
    const uint64_t n = u(8, field);
    s->clear();
    for (uint64_t i = 0; i < n && !failed; ++i) s->push_back(char(u(8, field)));
    if (!failed && !utf8(*s)) return fail(std::string(field) + ": is not UTF-8 text");
    return !failed;
  }
  // Well-formed UTF-8 (the .hjif text the experience may be written to is).
  static bool utf8(const std::string &s) {
    for (size_t i = 0; i < s.size();) {
      const uint8_t c = uint8_t(s[i]);
      const size_t n = c < 0x80         ? 1
                       : (c >> 5) == 6  ? 2
                       : (c >> 4) == 14 ? 3
                       : (c >> 3) == 30 ? 4
                                        : 0;
      if (n == 0 || s.size() - i < n) return false;
      uint32_t cp = n == 1 ? c : n == 2 ? (c & 0x1Fu) : n == 3 ? (c & 0x0Fu) : (c & 0x07u);
      for (size_t k = 1; k < n; ++k) {
        const uint8_t d = uint8_t(s[i + k]);
        if ((d >> 6) != 2) return false;
        cp = (cp << 6) | (d & 0x3Fu);
      }
      const uint32_t least[5] = {0, 0, 0x80, 0x800, 0x10000};
      if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
      i += n;
    }
    return true;
  }
  double real(double lo, double hi, int n, const char *field) {
    const uint64_t c = u(n, field);
    return lo + (hi - lo) * double(c) / double((uint64_t(1) << n) - 1);
  }
};

void packet(std::string *o, uint32_t type, const Bits &payload) {
  Bits h;
  h.put(type, 6);
  h.put(payload.bytes.size(), 17);
  h.put(0, 1);
  o->append(h.bytes);
  o->append(payload.bytes);
}

void unit(std::string *o, uint32_t type, uint32_t sync, uint32_t duration,
          const std::string &packets) {
  Bits h;
  h.put(type, 6);
  h.put(sync, 2);
  h.put(0, 4);  // layer
  h.put(duration, 24);
  h.put(packets.size(), 32);
  h.put(0, 4);
  o->append(h.bytes);
  o->append(packets);
}

// One data packet: a band's keyframes in [t0, t0 + kPacketTicks).
struct DataPacket {
  uint32_t t0 = 0;
  bool rau = true;
  std::string bytes;  // the whole packet, header included
};

// The 8-bit amplitude code of a in [-1, 1]: round((a + 1) / 2 × 255), or
// truncated as the reference writer does.
uint32_t amplitude_code(double a, bool truncate) {
  if (truncate) {
    const float u = std::clamp((float(a) + 1.0f) / 2.0f, 0.0f, 1.0f);
    return uint32_t(double(u) * 255.0);
  }
  return uint32_t(std::lround((std::clamp(a, -1.0, 1.0) + 1.0) * 127.5));
}

}  // namespace

bool write_hmpg(const Experience &e, std::string *bytes, std::string *error) {
  return write_hmpg(e, bytes, error, Quantisation::Nearest);
}

bool write_hmpg(const Experience &e, std::string *bytes, std::string *error, Quantisation q) {
  const bool trunc = q == Quantisation::Truncate;
  const std::string err = validate(e);
  auto fail = [&](const std::string &what) {
    if (error) *error = what;
    return false;
  };
  if (!err.empty()) return fail(err);
  auto fits = [](uint64_t v, int n) { return v < (uint64_t(1) << n); };
  if (!fits(e.perceptions.size(), 8)) return fail("/perceptions: more than 255 for .hmpg");
  for (const std::string *s : {&e.version, &e.profile, &e.date, &e.description})
    if (s->size() > 255) return fail("a header string is longer than 255 bytes for .hmpg");
  if (e.level < 0 || e.level > 255) return fail("/level: beyond the 8 bits of .hmpg");
  // The stream names channels by id across the experience and joins a
  // band's packets by effect id: both must be unique there.
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi)
    for (size_t ci = 0; ci < e.perceptions[pi].channels.size(); ++ci) {
      const Channel &c = e.perceptions[pi].channels[ci];
      const std::string cp =
          "/perceptions/" + std::to_string(pi) + "/channels/" + std::to_string(ci);
      for (size_t pj = 0; pj <= pi; ++pj)
        for (size_t cj = 0; cj < (pj == pi ? ci : e.perceptions[pj].channels.size()); ++cj)
          if (e.perceptions[pj].channels[cj].id == c.id)
            return fail(cp + "/id: " + std::to_string(c.id) +
                        " is not unique in the experience (.hmpg names channels by id)");
      if (!(std::fabs(c.gain) <= kMaxFloat) || !(c.mixing_coefficient >= 0.0) ||
          !(c.mixing_coefficient <= kMaxFloat))
        return fail(cp + ": gain or mixing_coefficient beyond the range of .hmpg (±10000)");
      for (size_t bi = 0; bi < c.bands.size(); ++bi) {
        const std::vector<Effect> &fx = c.bands[bi].effects;
        for (size_t fi = 0; fi < fx.size(); ++fi)
          for (size_t fj = 0; fj < fi; ++fj)
            if (fx[fj].id == fx[fi].id)
              return fail(cp + "/bands/" + std::to_string(bi) + "/effects/" + std::to_string(fi) +
                          "/id: " + std::to_string(fx[fi].id) +
                          " is not unique in its band (.hmpg joins packets by effect id)");
      }
    }
  std::string meta;
  {
    Bits b;
    b.truncate = trunc;
    b.str(e.version);
    b.str(e.profile);
    b.put(uint32_t(e.level), 8);
    b.str(e.date);
    b.str(e.description);
    b.put(e.perceptions.size(), 8);
    b.put(0, 8);  // avatars: none
    packet(&meta, kMetadataHaptics, b);
  }
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi) {
    const Perception &p = e.perceptions[pi];
    const std::string pp = "/perceptions/" + std::to_string(pi);
    const int mod = modality_code(p.modality);
    if (mod < 0) return fail(pp + "/perception_modality: unknown to .hmpg");
    if (!fits(uint32_t(p.id), 8) || !fits(uint32_t(p.avatar_id), 8) || p.description.size() > 255 ||
        !fits(p.reference_devices.size(), 8) || !fits(p.channels.size(), 16))
      return fail(pp + ": id, avatar_id, description or counts too large for .hmpg");
    Bits b;
    b.truncate = trunc;
    b.put(uint32_t(p.id), 8);
    b.put(0, 8);  // priority
    b.str(p.description);
    b.put(uint32_t(mod), 8);
    b.put(uint32_t(p.avatar_id), 8);
    b.put(0, 16);                   // effect library: empty
    b.put(0, 1);                    // no effect semantic scheme
    b.put(uint8_t(int8_t(-3)), 8);  // unit exponent: the reference's default
    b.put(0, 8);                    // perception unit exponent
    b.put(p.reference_devices.size(), 8);
    for (const ReferenceDevice &r : p.reference_devices) {
      if (!fits(uint32_t(r.id), 8) || r.name.size() > 255)
        return fail(pp + "/reference_devices: id or name too large for .hmpg");
      if (!(r.maximum_amplitude >= 0.0) || !(r.maximum_amplitude <= kMaxFloat))
        return fail(pp + "/reference_devices: maximum_amplitude beyond [0, 10000] of .hmpg");
      b.put(uint32_t(r.id), 8);
      b.str(r.name);
      b.put(0, 32);  // body part mask
      // Information mask: only maximum_amplitude (the 4th of 12 fields).
      b.put(0b000100000000, 12);
      b.real(r.maximum_amplitude, 0.0, kMaxFloat, 32);
    }
    b.put(p.channels.size(), 16);
    packet(&meta, kMetadataPerception, b);
  }
  // Channels, then bands (numbered across the experience).
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi) {
    const Perception &p = e.perceptions[pi];
    for (size_t ci = 0; ci < p.channels.size(); ++ci) {
      const Channel &c = p.channels[ci];
      const std::string cp =
          "/perceptions/" + std::to_string(pi) + "/channels/" + std::to_string(ci);
      if (!fits(uint32_t(c.id), 16) || c.description.size() > 255 || !fits(c.bands.size(), 8) ||
          c.reference_device_id > 254)
        return fail(cp + ": id, description, reference_device_id or bands too large for .hmpg");
      Bits b;
      b.truncate = trunc;
      b.put(uint32_t(c.id), 16);
      b.put(uint32_t(p.id), 8);
      b.put(0, 8);  // priority
      b.str(c.description);
      b.put(c.reference_device_id < 0 ? 255u : uint32_t(c.reference_device_id), 8);
      b.real(c.gain, -kMaxFloat, kMaxFloat, 32);
      b.real(c.mixing_coefficient, 0.0, kMaxFloat, 32);
      const bool has_dir = c.direction != std::array<int8_t, 3>{{0, 0, 0}};
      b.put(0b001u | (has_dir ? 0b100u : 0u), 8);  // body part mask (+ direction)
      b.put(c.body_part_mask, 32);
      b.put(0, 32);  // frequency sampling: none
      if (has_dir)
        for (int8_t d : c.direction) b.put(uint8_t(d), 8);
      b.put(0, 16);  // vertices
      b.put(c.bands.size(), 8);
      packet(&meta, kMetadataChannel, b);
    }
  }
  // Data packets per band, windows of kPacketTicks from 0.
  std::vector<DataPacket> data;
  uint32_t band_id = 0;
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi) {
    const Perception &p = e.perceptions[pi];
    for (size_t ci = 0; ci < p.channels.size(); ++ci) {
      const Channel &c = p.channels[ci];
      for (size_t bi = 0; bi < c.bands.size(); ++bi, ++band_id) {
        const Band &band = c.bands[bi];
        const std::string bp = "/perceptions/" + std::to_string(pi) + "/channels/" +
                               std::to_string(ci) + "/bands/" + std::to_string(bi);
        if (!fits(band_id, 8)) return fail(bp + ": more than 256 bands for .hmpg");
        if (!fits(uint32_t(band.lower_frequency_limit_hz), 16) ||
            !fits(uint32_t(band.upper_frequency_limit_hz), 16))
          return fail(bp + ": frequency limits beyond 16 bits for .hmpg");
        Bits b;
        b.truncate = trunc;
        b.put(band_id, 8);
        b.put(uint32_t(p.id), 8);
        b.put(uint32_t(c.id), 16);
        b.put(0, 8);  // priority
        b.put(kBandCurve, 3);
        b.put(band.curve == CurveType::Cubic ? 1u : band.curve == CurveType::Linear ? 2u : 0u, 4);
        b.put(uint32_t(band.lower_frequency_limit_hz), 16);
        b.put(uint32_t(band.upper_frequency_limit_hz), 16);
        b.put(band.effects.size() & 0xFFFF, 16);
        packet(&meta, kMetadataBand, b);
        // Keyframes per window: (effect index, first keyframe, count).
        struct Run {
          size_t effect, first, count;
        };
        std::map<uint32_t, std::vector<Run>> windows;
        for (size_t fi = 0; fi < band.effects.size(); ++fi) {
          const Effect &f = band.effects[fi];
          const std::string fp = bp + "/effects/" + std::to_string(fi);
          if (!fits(uint32_t(f.id), 16)) return fail(fp + "/id: beyond 16 bits for .hmpg");
          for (size_t k = 0; k < f.keyframes.size(); ++k) {
            const int64_t rel = f.keyframes[k].relative_position;
            if (rel > 0xFFFF)
              return fail(fp + "/keyframes/" + std::to_string(k) +
                          "/relative_position: beyond the 16 bits of .hmpg (split the effect)");
            const int64_t t = int64_t(f.position) + rel;
            if (t < 0 || t > int64_t(std::numeric_limits<int32_t>::max()))
              return fail(fp + ": a keyframe before 0 or beyond 32 bits of ticks");
            const uint32_t w = uint32_t(t) / kPacketTicks * kPacketTicks;
            std::vector<Run> &runs = windows[w];
            if (!runs.empty() && runs.back().effect == fi)
              ++runs.back().count;
            else
              runs.push_back({fi, k, 1});
          }
        }
        for (const auto &[t0, runs] : windows) {
          Bits d;
          DataPacket dp;
          dp.t0 = t0;
          for (const Run &r : runs) dp.rau = r.first == 0;  // the last effect's, as the reference
          d.put(dp.rau ? 0u : 1u, 1);
          d.put(uint32_t(p.id), 8);
          d.put(uint32_t(c.id), 16);
          d.put(band_id, 8);
          d.put(runs.size(), 16);
          for (const Run &r : runs) {
            const Effect &f = band.effects[r.effect];
            const int64_t pos = int64_t(f.position) - int64_t(t0);
            if (pos < -(int64_t(1) << 24))
              return fail(bp + ": an effect starts too long before its keyframes for .hmpg");
            d.put(uint32_t(f.id), 16);
            d.put(0, 2);  // Basis
            d.put(uint64_t(pos) & ((uint64_t(1) << 25) - 1), 25);
            d.put(0, 1);  // no semantic
            d.put(r.count, 16);
            for (size_t k = r.first; k < r.first + r.count; ++k) {
              d.put(amplitude_code(f.keyframes[k].amplitude, trunc), 8);
              d.put(uint32_t(f.keyframes[k].relative_position), 16);
            }
          }
          if (d.bytes.size() > kMaxPacketPayload) return fail(bp + ": a data packet too large");
          packet(&dp.bytes, kData, d);
          data.push_back(std::move(dp));
        }
      }
    }
  }
  std::stable_sort(data.begin(), data.end(),
                   [](const DataPacket &a, const DataPacket &b) { return a.t0 < b.t0; });
  std::string out;
  {
    Bits t;
    t.put(0, 32);  // time
    t.put(e.timescale, 32);
    t.put(kPacketTicks, 24);  // nominal duration
    t.put(0, 24);             // duration deviation
    t.put(0, 1);              // not overlapping
    std::string packets;
    packet(&packets, kInitializationTiming, t);
    packets += meta;
    unit(&out, kInitialization, 0, 0, packets);
  }
  // Temporal units per window, silent units over gaps (sync flag: that of
  // the next temporal unit).
  uint32_t now = 0;
  for (size_t i = 0; i < data.size();) {
    const uint32_t t0 = data[i].t0;
    std::string packets;
    bool rau = true;
    for (; i < data.size() && data[i].t0 == t0; ++i) {
      packets += data[i].bytes;
      rau = rau && data[i].rau;
    }
    if (t0 > now) {
      unit(&out, kSilent, rau ? 0 : 1, t0 - now, "");
      now = t0;
    }
    unit(&out, kTemporal, rau ? 0 : 1, kPacketTicks, packets);
    now += kPacketTicks;
  }
  *bytes = std::move(out);
  return true;
}

bool read_hmpg(const std::string &bytes, Experience *out, std::string *error) {
  const uint8_t *p = reinterpret_cast<const uint8_t *>(bytes.data());
  Experience e;
  e.perceptions.clear();
  e.syncs.clear();
  std::string err;
  auto fail = [&](size_t at, const std::string &what) {
    if (error) *error = "byte " + std::to_string(at) + ": " + what;
    return false;
  };
  if (bytes.empty()) return fail(0, "empty file");
  struct BandRef {
    size_t perception, channel, band;
  };
  std::map<uint32_t, BandRef> bands;     // band id → where
  std::map<uint64_t, size_t> effect_at;  // band id << 16 | effect id → index in its band
  auto find_perception = [&](uint32_t id) -> int {
    for (size_t i = 0; i < e.perceptions.size(); ++i)
      if (uint32_t(e.perceptions[i].id) == id) return int(i);
    return -1;
  };
  bool have_timing = false, have_header = false;
  uint64_t now = 0;
  size_t at = 0;
  while (at < bytes.size()) {
    if (bytes.size() - at < kUnitHeaderBytes) return fail(at, "unit header: truncated");
    Reader u{p + at, kUnitHeaderBytes * 8, 0, at, &err};
    const uint32_t type = uint32_t(u.u(6, "unit type"));
    u.u(2, "sync");
    u.u(4, "layer");
    const uint64_t duration = u.u(24, "unit duration");
    const uint64_t length = u.u(32, "unit length");
    if (type > kSilent) return fail(at, "unit type " + std::to_string(type) + " is unknown");
    if (type == kSpatial) return fail(at, "spatial units are not read (no spatial modality)");
    if (length > bytes.size() - at - kUnitHeaderBytes)
      return fail(at, "unit length " + std::to_string(length) + " runs past the end of the file");
    if (at == 0 && type != kInitialization)
      return fail(at, "the stream does not start with an initialization unit");
    size_t q = at + kUnitHeaderBytes;
    const size_t unit_end = q + size_t(length);
    while (q < unit_end) {
      if (unit_end - q < kPacketHeaderBytes) return fail(q, "packet header: truncated");
      Reader h{p + q, kPacketHeaderBytes * 8, 0, q, &err};
      const uint32_t ptype = uint32_t(h.u(6, "packet type"));
      const size_t plen = size_t(h.u(17, "payload length"));
      if (plen > unit_end - q - kPacketHeaderBytes)
        return fail(q, "packet payload length " + std::to_string(plen) + " runs past its unit");
      Reader r{p + q + kPacketHeaderBytes, plen * 8, 0, q + kPacketHeaderBytes, &err};
      const size_t pq = q;
      auto bad = [&](const std::string &what) { return fail(pq, what); };
      switch (ptype) {
        case kInitializationTiming: {
          now = r.u(32, "time");
          const uint64_t ts = r.u(32, "timescale");
          r.u(24, "nominal duration");
          r.u(24, "duration deviation");
          r.u(1, "overlapping");
          if (r.failed) break;
          if (ts == 0) return bad("initialization timing: timescale 0");
          if (have_timing && ts != e.timescale)
            return bad("initialization timing: timescale changes");
          e.timescale = uint32_t(ts);
          if (std::find(e.syncs.begin(), e.syncs.end(), int32_t(now)) == e.syncs.end())
            e.syncs.push_back(int32_t(std::min<uint64_t>(now, uint64_t(INT32_MAX))));
          have_timing = true;
          break;
        }
        case kTiming:
          now = r.u(32, "time");
          break;
        case kMetadataHaptics: {
          if (have_header) break;  // repeated at a sync: the first one counts
          r.str(&e.version, "version");
          r.str(&e.profile, "profile");
          e.level = int32_t(r.u(8, "level"));
          r.str(&e.date, "date");
          r.str(&e.description, "description");
          r.u(8, "perception count");
          const uint64_t avatars = r.u(8, "avatar count");
          for (uint64_t i = 0; i < avatars && !r.failed; ++i) {
            r.u(8, "avatar id");
            r.u(8, "avatar lod");
            if (r.u(8, "avatar type") == 0) {
              std::string mesh;
              r.str(&mesh, "avatar mesh");
            }
          }
          if (!r.failed && (e.level < 1 || e.level > 2))
            return bad("level " + std::to_string(e.level) + " is out of range [1, 2]");
          have_header = true;
          break;
        }
        case kMetadataPerception: {
          Perception per;
          per.id = int32_t(r.u(8, "perception id"));
          r.u(8, "perception priority");
          r.str(&per.description, "perception description");
          const uint64_t mod = r.u(8, "perception modality");
          per.avatar_id = int32_t(r.u(8, "perception avatar id"));
          if (r.u(16, "effect library count") != 0 && !r.failed)
            return bad("perception " + std::to_string(per.id) + ": effect libraries are not read");
          if (r.u(1, "semantic flag") == 1) {
            std::string scheme;
            r.str(&scheme, "effect semantic scheme");
          }
          r.u(8, "unit exponent");
          r.u(8, "perception unit exponent");
          const uint64_t devs = r.u(8, "reference device count");
          for (uint64_t i = 0; i < devs && !r.failed; ++i) {
            ReferenceDevice d;
            d.id = int32_t(r.u(8, "reference device id"));
            if (!r.failed && d.id == 0) return bad("reference device id 0 (ids start at 1)");
            r.str(&d.name, "reference device name");
            r.u(32, "reference device body part mask");
            const uint64_t mask = r.u(12, "reference device information mask");
            for (int f = 0; f < 11; ++f)
              if ((mask >> (11 - f)) & 1u) {
                const double lo = f == 10 ? -kMaxFloat : 0.0;
                const double v = r.real(lo, kMaxFloat, 32, "reference device field");
                if (f == 3) d.maximum_amplitude = v;
              }
            if (mask & 1u) r.u(4, "reference device type");
            per.reference_devices.push_back(d);
          }
          r.u(16, "channel count");
          if (r.failed) break;
          if (mod >= sizeof kModalities / sizeof *kModalities)
            return bad("perception modality " + std::to_string(mod) + " is unknown");
          per.modality = kModalities[mod];
          const int known = find_perception(uint32_t(per.id));
          if (known >= 0) break;  // repeated at a sync
          e.perceptions.push_back(std::move(per));
          break;
        }
        case kMetadataChannel: {
          Channel c;
          c.id = int32_t(r.u(16, "channel id"));
          const int pi = find_perception(uint32_t(r.u(8, "channel perception id")));
          r.u(8, "channel priority");
          r.str(&c.description, "channel description");
          const uint64_t dev = r.u(8, "channel reference device id");
          c.reference_device_id = dev == 255 ? -1 : int32_t(dev);
          c.gain = r.real(-kMaxFloat, kMaxFloat, 32, "channel gain");
          c.mixing_coefficient = r.real(0.0, kMaxFloat, 32, "channel mixing weight");
          const uint64_t opt = r.u(8, "channel optional fields");
          if (opt & 1u) {
            c.body_part_mask = uint32_t(r.u(32, "channel body part mask"));
          } else if (opt & 2u) {
            r.u(24, "channel actuator resolution");
            const uint64_t parts = r.u(8, "body part target count");
            for (uint64_t i = 0; i < parts && !r.failed; ++i) r.u(8, "body part target");
            const uint64_t targets = r.u(8, "actuator target count");
            for (uint64_t i = 0; i < targets && !r.failed; ++i) r.u(24, "actuator target");
          }
          if (r.u(32, "channel frequency sampling") > 0) r.u(32, "channel sample count");
          if (opt & 4u)
            for (int8_t &d : c.direction) d = int8_t(uint8_t(r.u(8, "channel direction")));
          const uint64_t verts = r.u(16, "channel vertex count");
          for (uint64_t i = 0; i < verts && !r.failed; ++i) r.u(32, "channel vertex");
          r.u(8, "channel band count");
          if (r.failed) break;
          if (pi < 0) return bad("channel " + std::to_string(c.id) + ": no such perception");
          // One code of the 32-bit field is 2.3e-6: a gain of 0 may come back
          // as ±that.
          if (std::fabs(c.gain) < 1e-5) c.gain = 0.0;
          if (c.gain < 0.0) return bad("channel " + std::to_string(c.id) + ": negative gain");
          if (c.reference_device_id == 0)
            return bad("channel " + std::to_string(c.id) +
                       ": reference device id 0 (ids start at 1)");
          bool known = false;
          for (const Perception &q2 : e.perceptions)
            for (const Channel &c2 : q2.channels) known |= c2.id == c.id;
          if (!known) e.perceptions[size_t(pi)].channels.push_back(std::move(c));
          break;
        }
        case kMetadataBand: {
          const uint32_t id = uint32_t(r.u(8, "band id"));
          const uint32_t pid = uint32_t(r.u(8, "band perception id"));
          const uint32_t cid = uint32_t(r.u(16, "band channel id"));
          r.u(8, "band priority");
          const uint64_t bt = r.u(3, "band type");
          uint64_t curve = 0;
          if (bt == kBandCurve) curve = r.u(4, "curve type");
          Band b;
          b.lower_frequency_limit_hz = int32_t(r.u(16, "lower frequency limit"));
          b.upper_frequency_limit_hz = int32_t(r.u(16, "upper frequency limit"));
          r.u(16, "band effect count");
          if (r.failed) break;
          if (b.lower_frequency_limit_hz > 10000 || b.upper_frequency_limit_hz > 10000)
            return bad("band " + std::to_string(id) + ": a frequency limit above 10000 Hz");
          if (bt != kBandCurve)
            return bad("band " + std::to_string(id) + ": band type " + std::to_string(bt) +
                       " (only Curve is read)");
          if (curve > 2)
            return bad("band " + std::to_string(id) + ": curve type " + std::to_string(curve) +
                       " (only Unknown, Cubic, Linear are read)");
          b.curve = curve == 1   ? CurveType::Cubic
                    : curve == 2 ? CurveType::Linear
                                 : CurveType::Unknown;
          if (bands.count(id)) break;  // repeated at a sync
          const int pi = find_perception(pid);
          if (pi < 0) return bad("band " + std::to_string(id) + ": no such perception");
          Perception &per = e.perceptions[size_t(pi)];
          size_t ci = 0;
          while (ci < per.channels.size() && uint32_t(per.channels[ci].id) != cid) ++ci;
          if (ci == per.channels.size())
            return bad("band " + std::to_string(id) + ": no channel " + std::to_string(cid));
          per.channels[ci].bands.push_back(b);
          bands[id] = {size_t(pi), ci, per.channels[ci].bands.size() - 1};
          break;
        }
        case kData: {
          if (type != kTemporal) return bad("a data packet outside a temporal unit");
          r.u(1, "AU type");
          const uint32_t pid = uint32_t(r.u(8, "data perception id"));
          const uint32_t cid = uint32_t(r.u(16, "data channel id"));
          const uint32_t bid = uint32_t(r.u(8, "data band id"));
          const uint64_t count = r.u(16, "effect count");
          if (r.failed) break;
          const auto it = bands.find(bid);
          if (it == bands.end())
            return bad("data for band " + std::to_string(bid) + " before its metadata");
          Perception &per = e.perceptions[it->second.perception];
          Channel &ch = per.channels[it->second.channel];
          if (uint32_t(per.id) != pid || uint32_t(ch.id) != cid)
            return bad("data for band " + std::to_string(bid) + " names another channel");
          Band &band = ch.bands[it->second.band];
          for (uint64_t i = 0; i < count && !r.failed; ++i) {
            const int32_t id = int32_t(r.u(16, "effect id"));
            const uint64_t ft = r.u(2, "effect type");
            const uint64_t raw = r.u(25, "effect position");
            if (r.failed) break;
            if (ft != 0)
              return bad("effect " + std::to_string(id) + ": only Basis effects are read");
            const int64_t rel =
                (raw & (uint64_t(1) << 24)) ? int64_t(raw) - (int64_t(1) << 25) : int64_t(raw);
            if (r.u(1, "semantic flag") == 1) r.u(12, "effect semantic");
            const uint64_t kfs = r.u(16, "keyframe count");
            const int64_t pos = int64_t(now) + rel;
            if (!r.failed && (pos < 0 || pos > INT32_MAX))
              return bad("effect " + std::to_string(id) + ": position before 0 or beyond 32 bits");
            if (r.failed) break;
            const uint64_t key = (uint64_t(bid) << 16) | uint64_t(id);
            const auto known = effect_at.find(key);
            Effect *f = nullptr;
            if (known != effect_at.end()) {
              f = &band.effects[known->second];
              if (f->position != int32_t(pos))
                return bad("effect " + std::to_string(id) + " of band " + std::to_string(bid) +
                           ": position " + std::to_string(pos) + " differs from " +
                           std::to_string(f->position) + " in its first packet");
            } else {
              effect_at[key] = band.effects.size();
              band.effects.push_back(Effect{});
              f = &band.effects.back();
              f->id = id;
              f->position = int32_t(pos);
            }
            for (uint64_t k = 0; k < kfs && !r.failed; ++k) {
              Keyframe kf;
              kf.amplitude = double(r.u(8, "keyframe amplitude")) / 127.5 - 1.0;
              kf.relative_position = int32_t(r.u(16, "keyframe position"));
              if (!r.failed) f->keyframes.push_back(kf);
            }
          }
          break;
        }
        case kEffectLibrary:
          return bad("effect library packets are not read");
        case kCrc16:
        case kCrc32:
        case kGlobalCrc16:
        case kGlobalCrc32:
          break;  // the reference writer emits none; not checked
        default:
          return bad("packet type " + std::to_string(ptype) + " is unknown");
      }
      if (r.failed) {
        if (error) *error = err;
        return false;
      }
      q += kPacketHeaderBytes + plen;
    }
    now += duration;
    at = unit_end;
  }
  if (!have_timing || !have_header)
    return fail(0, "no initialization unit with timing and metadata");
  if (e.syncs.empty()) e.syncs.push_back(0);
  // Effects in time order, keyframes as read; validate() checks the rest.
  for (Perception &per : e.perceptions)
    for (Channel &c : per.channels)
      for (Band &b : c.bands)
        std::stable_sort(b.effects.begin(), b.effects.end(), [](const Effect &a, const Effect &b2) {
          return a.position < b2.position;
        });
  const std::string v = validate(e);
  if (!v.empty()) {
    if (error) *error = "the stream's experience: " + v;
    return false;
  }
  *out = std::move(e);
  return true;
}

}  // namespace haptic::hjif
