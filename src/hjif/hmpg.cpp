// .hmpg: gst-haptic's packetised binary form of an experience
// (src/hjif/README.md, "The binary format"): a metadata packet, then timing
// and data packets in time order, then a CRC-32 packet.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hjif/hjif.h"

namespace haptic::hjif {
namespace {

enum PacketType : uint8_t { kMetadata = 0x01, kTiming = 0x02, kData = 0x05, kCrc32 = 0x7F };
constexpr size_t kHeaderBytes = 6;  // type, flags, u32 payload length
constexpr size_t kMaxKeyframesPerPacket = 4096;
constexpr int32_t kMaxRelative = 0xFFFF;  // 16-bit positions within a packet

uint32_t crc32(const uint8_t *p, size_t n) {
  static uint32_t table[256];
  static bool init = false;
  if (!init) {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
    init = true;
  }
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put16(std::string *o, uint32_t v) {
  o->push_back(char((v >> 8) & 0xFF));
  o->push_back(char(v & 0xFF));
}
void put32(std::string *o, uint32_t v) {
  put16(o, v >> 16);
  put16(o, v & 0xFFFF);
}
void packet(std::string *o, uint8_t type, const std::string &payload) {
  o->push_back(char(type));
  o->push_back(0);
  put32(o, uint32_t(payload.size()));
  o->append(payload);
}

int8_t quantize(double a) {
  const double c = std::round(std::max(-1.0, std::min(1.0, a)) * 127.0);
  return int8_t(c);
}

struct Cursor {
  const uint8_t *p;
  size_t n, i = 0;
  bool has(size_t k) const { return n - i >= k; }
  uint32_t u8() { return p[i++]; }
  uint32_t u16() {
    const uint32_t v = (uint32_t(p[i]) << 8) | p[i + 1];
    i += 2;
    return v;
  }
  uint32_t u32() {
    const uint32_t hi = u16();
    return (hi << 16) | u16();
  }
};

}  // namespace

bool write_hmpg(const Experience &e, std::string *bytes, std::string *error) {
  const std::string err = validate(e);
  if (!err.empty()) {
    if (error) *error = err;
    return false;
  }
  if (e.perceptions.size() > 0xFFFF) {
    if (error) *error = "/perceptions: more than 65535 for the binary format";
    return false;
  }
  std::string o;
  Experience meta = e;
  for (Perception &p : meta.perceptions)
    for (Channel &c : p.channels)
      for (Band &b : c.bands) b.effects.clear();
  packet(&o, kMetadata, write_hjif(meta));

  // Every (perception, channel, band, effect), in the order of the effects'
  // start times, so a reader can play the stream as it arrives.
  struct Item {
    int32_t position;
    uint16_t p, c, b;
    const Effect *f;
  };
  std::vector<Item> items;
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi) {
    const Perception &p = e.perceptions[pi];
    if (p.channels.size() > 0xFFFF) {
      if (error) *error = "/perceptions/" + std::to_string(pi) + "/channels: more than 65535";
      return false;
    }
    for (size_t ci = 0; ci < p.channels.size(); ++ci)
      for (size_t bi = 0; bi < p.channels[ci].bands.size() && bi <= 0xFFFF; ++bi)
        for (const Effect &f : p.channels[ci].bands[bi].effects)
          items.push_back({f.position, uint16_t(pi), uint16_t(ci), uint16_t(bi), &f});
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item &a, const Item &b) { return a.position < b.position; });
  size_t kf_total = 0;
  for (const Item &it : items) kf_total += it.f->keyframes.size();
  o.reserve(o.size() + kf_total * 3 + items.size() * 40 + 16);

  int64_t time = -1;
  std::string payload;
  for (const Item &it : items) {
    const std::vector<Keyframe> &k = it.f->keyframes;
    size_t i = 0;
    do {
      // One packet: from keyframe i, at most kMaxKeyframesPerPacket keyframes
      // whose positions are within 16 bits of the packet's time.
      const int64_t base = int64_t(it.f->position) + (k.empty() ? 0 : k[i].relative_position);
      if (base != time) {
        payload.clear();
        put32(&payload, uint32_t(base));
        packet(&o, kTiming, payload);
        time = base;
      }
      size_t j = i;
      while (j < k.size() && j - i < kMaxKeyframesPerPacket &&
             int64_t(it.f->position) + k[j].relative_position - base <= kMaxRelative)
        ++j;
      payload.clear();
      put16(&payload, it.p);
      put16(&payload, it.c);
      put16(&payload, it.b);
      put32(&payload, uint32_t(it.f->id));
      put32(&payload, uint32_t(it.f->position));
      put16(&payload, uint32_t(j - i));
      for (size_t q = i; q < j; ++q) {
        put16(&payload, uint32_t(int64_t(it.f->position) + k[q].relative_position - base));
        payload.push_back(char(quantize(k[q].amplitude)));
      }
      packet(&o, kData, payload);
      i = j;
    } while (i < k.size());
  }
  payload.clear();
  put32(&payload, crc32(reinterpret_cast<const uint8_t *>(o.data()), o.size()));
  packet(&o, kCrc32, payload);
  *bytes = std::move(o);
  return true;
}

bool read_hmpg(const std::string &bytes, Experience *out, std::string *error) {
  auto fail = [&](size_t n, size_t at, const std::string &what) {
    if (error)
      *error = "packet " + std::to_string(n) + " (byte " + std::to_string(at) + "): " + what;
    return false;
  };
  if (bytes.size() > kMaxBytes) return fail(0, 0, "the file is larger than 1 GiB");
  Cursor cur{reinterpret_cast<const uint8_t *>(bytes.data()), bytes.size()};
  Experience e;
  bool have_meta = false, have_crc = false;
  int64_t time = -1;
  for (size_t n = 0; cur.i < cur.n; ++n) {
    const size_t at = cur.i;
    if (have_crc) return fail(n, at, "data after the CRC-32 packet (it must be last)");
    if (!cur.has(kHeaderBytes)) return fail(n, at, "truncated packet header");
    const uint32_t type = cur.u8(), flags = cur.u8(), len = cur.u32();
    if (flags != 0) return fail(n, at, "reserved flags are not 0");
    if (!cur.has(len))
      return fail(n, at, "payload of " + std::to_string(len) + " bytes runs past the end");
    Cursor pl{cur.p + cur.i, len};
    cur.i += len;
    if (!have_meta && type != kMetadata)
      return fail(n, at, "the first packet must be the metadata");
    switch (type) {
      case kMetadata: {
        if (have_meta) return fail(n, at, "a second metadata packet");
        std::string err;
        if (!read_hjif(std::string(reinterpret_cast<const char *>(pl.p), len), &e, &err))
          return fail(n, at, "metadata: " + err);
        for (const Perception &p : e.perceptions)
          for (const Channel &c : p.channels)
            for (const Band &b : c.bands)
              if (!b.effects.empty())
                return fail(n, at, "metadata: effects belong in data packets");
        have_meta = true;
        break;
      }
      case kTiming:
        if (len != 4) return fail(n, at, "timing payload must be 4 bytes");
        time = pl.u32();
        if (time > std::numeric_limits<int32_t>::max())
          return fail(n, at, "timing beyond 2^31-1 ticks");
        break;
      case kData: {
        if (time < 0) return fail(n, at, "data before any timing packet");
        if (!pl.has(16)) return fail(n, at, "data header truncated");
        const uint32_t pi = pl.u16(), ci = pl.u16(), bi = pl.u16(), id = pl.u32(), pos = pl.u32(),
                       count = pl.u16();
        if (pi >= e.perceptions.size())
          return fail(n, at, "/perceptions/" + std::to_string(pi) + ": no such perception");
        Perception &p = e.perceptions[pi];
        const std::string cp =
            "/perceptions/" + std::to_string(pi) + "/channels/" + std::to_string(ci);
        if (ci >= p.channels.size()) return fail(n, at, cp + ": no such channel");
        if (bi >= p.channels[ci].bands.size())
          return fail(n, at, cp + "/bands/" + std::to_string(bi) + ": no such band");
        if (id > uint32_t(std::numeric_limits<int32_t>::max()) || pos > uint32_t(time))
          return fail(n, at, "effect id or position out of range");
        if (len != 16 + 3 * count)
          return fail(n, at,
                      "data payload is " + std::to_string(len) + " bytes, " +
                          std::to_string(count) + " keyframes need " +
                          std::to_string(16 + 3 * count));
        std::vector<Effect> &effs = p.channels[ci].bands[bi].effects;
        if (effs.empty() || effs.back().id != int32_t(id) || effs.back().position != int32_t(pos)) {
          effs.emplace_back();
          effs.back().id = int32_t(id);
          effs.back().position = int32_t(pos);
        }
        Effect &f = effs.back();
        for (uint32_t q = 0; q < count; ++q) {
          const int64_t rel = time + pl.u16() - int64_t(pos);
          const int8_t code = int8_t(uint8_t(pl.u8()));
          if (code == -128) return fail(n, at, "amplitude code -128 is out of range [-127, 127]");
          if (rel > std::numeric_limits<int32_t>::max())
            return fail(n, at, "keyframe beyond 2^31-1 ticks");
          if (!f.keyframes.empty() && rel <= f.keyframes.back().relative_position)
            return fail(n, at, cp + ": keyframes must be strictly increasing");
          f.keyframes.push_back({int32_t(rel), code / 127.0});
        }
        break;
      }
      case kCrc32: {
        if (len != 4) return fail(n, at, "CRC-32 payload must be 4 bytes");
        const uint32_t want = pl.u32();
        if (crc32(cur.p, at) != want) return fail(n, at, "CRC-32 mismatch (the file is damaged)");
        have_crc = true;
        break;
      }
      default:
        return fail(n, at, "unknown packet type " + std::to_string(type));
    }
  }
  if (!have_meta) return fail(0, 0, "empty file (no metadata packet)");
  if (!have_crc) return fail(0, bytes.size(), "no CRC-32 packet at the end (truncated file)");
  const std::string err = validate(e);
  if (!err.empty()) {
    if (error) *error = err;
    return false;
  }
  *out = std::move(e);
  return true;
}

}  // namespace haptic::hjif
