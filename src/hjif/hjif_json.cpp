// .hjif: the JSON form of an MPEG-I Haptics experience, read strictly with
// nlohmann/json and written by hand (fixed field order, fast).
// src/hjif/README.md lists the fields and what is refused.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

#include "hjif/hjif.h"

namespace haptic::hjif {
namespace {

using Json = nlohmann::json;

// Nesting of [ and { outside strings, for the bound before parsing (the
// parser itself would accept any depth).
bool depth_ok(const std::string &t, size_t limit) {
  size_t depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return false;
    } else if (c == ']' || c == '}') {
      if (depth) --depth;
    }
  }
  return true;
}

// Builds the document from nlohmann's SAX events, as its DOM parser would,
// except for arrays under a key "keyframes": their objects go straight into
// a vector<Keyframe> (checked field by field here), and the document holds a
// binary value in their place whose subtype indexes that vector (JSON text
// cannot make a binary value). A long track is almost all keyframes; this
// skips a map per keyframe.
class Builder : public nlohmann::json_sax<Json> {
 public:
  std::vector<std::vector<Keyframe>> keyframes;
  std::string error;
  Json root;

  bool null() override { return scalar(Json()); }
  bool boolean(bool v) override { return scalar(Json(v)); }
  bool number_integer(number_integer_t v) override {
    return kf_ ? kf_int(int64_t(v), true) : scalar(Json(v));
  }
  bool number_unsigned(number_unsigned_t v) override {
    if (kf_)
      return kf_int(v > uint64_t(std::numeric_limits<int64_t>::max()) ? -1 : int64_t(v),
                    v <= uint64_t(std::numeric_limits<int64_t>::max()));
    return scalar(Json(v));
  }
  bool number_float(number_float_t v, const string_t &) override {
    return kf_ ? kf_float(v) : scalar(Json(v));
  }
  bool string(string_t &v) override { return scalar(Json(std::move(v))); }
  bool binary(binary_t &) override { return fail_here("holds binary data"); }
  bool start_object(std::size_t) override {
    if (kf_) {
      if (kf_in_object_) return kf_type_error();
      kf_in_object_ = true;
      cur_ = Keyframe();
      have_pos_ = have_amp_ = false;
      kf_key_.clear();
      return true;
    }
    return open(Json::object());
  }
  bool start_array(std::size_t) override {
    if (kf_) return kf_in_object_ ? kf_type_error() : fail_kf_index("must be an object");
    if (!stack_.empty() && stack_.back().node->is_object() && stack_.back().key == "keyframes") {
      kf_ = true;
      kf_in_object_ = false;
      keyframes.emplace_back();
      return true;
    }
    return open(Json::array());
  }
  bool end_object() override {
    if (kf_) {
      if (!have_pos_) return fail_kf_field("relative_position", "missing (required)");
      if (!have_amp_) return fail_kf_field("amplitude_modulation", "missing (required)");
      kf_in_object_ = false;
      keyframes.back().push_back(cur_);
      return true;
    }
    stack_.pop_back();
    return true;
  }
  bool end_array() override {
    if (kf_) {
      kf_ = false;
      Json b = Json::binary({}, std::uint64_t(keyframes.size() - 1));
      return place(std::move(b)) != nullptr;
    }
    stack_.pop_back();
    return true;
  }
  bool key(string_t &k) override {
    if (kf_) {
      kf_key_ = k;
      return true;
    }
    Frame &f = stack_.back();
    f.key = std::move(k);
    return true;
  }
  bool parse_error(std::size_t, const std::string &, const nlohmann::detail::exception &) override {
    if (error.empty()) error = "/: is not valid JSON";
    return false;
  }

 private:
  struct Frame {
    Json *node;
    std::string key;  // in an object: the key of the value to come
  };
  std::vector<Frame> stack_;
  bool kf_ = false, kf_in_object_ = false, have_pos_ = false, have_amp_ = false;
  Keyframe cur_;
  std::string kf_key_;

  std::string path() const {
    std::string p;
    // An array's index: the element open inside it, or (the innermost) the
    // element to come.
    for (size_t i = 0; i < stack_.size(); ++i) {
      const Frame &f = stack_[i];
      const size_t n = f.node->size();
      p += "/" +
           (f.node->is_array() ? std::to_string(i + 1 < stack_.size() && n ? n - 1 : n) : f.key);
    }
    return p;
  }
  bool fail_here(const std::string &what) {
    if (error.empty()) error = (stack_.empty() ? "/" : path()) + ": " + what;
    return false;
  }
  bool fail_kf_index(const std::string &what) {
    if (error.empty()) error = path() + "/" + std::to_string(keyframes.back().size()) + ": " + what;
    return false;
  }
  bool fail_kf_field(const std::string &field, const std::string &what) {
    return fail_kf_index_field(field, what);
  }
  bool fail_kf_index_field(const std::string &field, const std::string &what) {
    if (error.empty())
      error = path() + "/" + std::to_string(keyframes.back().size()) + "/" + field + ": " + what;
    return false;
  }
  bool kf_type_error() {
    if (kf_key_ == "amplitude_modulation")
      return fail_kf_index_field(kf_key_, "must be a number in [-1, 1]");
    if (kf_key_ == "relative_position")
      return fail_kf_index_field(kf_key_, "must be an integer in [0, 2147483647]");
    return fail_kf_index_field(kf_key_, "must be a number");
  }
  bool kf_int(int64_t v, bool fits) {
    if (!kf_in_object_) return fail_kf_index("must be an object");
    if (kf_key_ == "relative_position") {
      if (!fits || v < 0 || v > std::numeric_limits<int32_t>::max())
        return fail_kf_index_field(
            kf_key_, (fits ? std::to_string(v) + " is out of range" : std::string("out of range")) +
                         " [0, 2147483647]");
      cur_.relative_position = int32_t(v);
      have_pos_ = true;
      return true;
    }
    if (kf_key_ == "frequency_modulation") {
      if (!fits || v < 0 || v > std::numeric_limits<int32_t>::max())
        return fail_kf_index_field(kf_key_, "out of range [0, 2147483647]");
      return true;
    }
    return kf_float(double(v));
  }
  bool kf_float(double v) {
    if (!kf_in_object_) return fail_kf_index("must be an object");
    if (kf_key_ == "amplitude_modulation") {
      if (!std::isfinite(v) || v < -1.0 || v > 1.0)
        return fail_kf_index_field(kf_key_, "is out of range [-1, 1]");
      cur_.amplitude = v;
      have_amp_ = true;
      return true;
    }
    if (kf_key_ == "relative_position" || kf_key_ == "frequency_modulation")
      return fail_kf_index_field(kf_key_, "must be an integer in [0, 2147483647]");
    return true;  // another field: ignored
  }
  bool scalar(Json v) {
    if (kf_) {
      if (!kf_in_object_) return fail_kf_index("must be an object");
      if (kf_key_ == "relative_position" || kf_key_ == "amplitude_modulation" ||
          kf_key_ == "frequency_modulation")
        return kf_type_error();
      return true;
    }
    return place(std::move(v)) != nullptr;
  }
  Json *place(Json v) {
    if (stack_.empty()) {
      root = std::move(v);
      return &root;
    }
    Frame &f = stack_.back();
    if (f.node->is_array()) {
      f.node->push_back(std::move(v));
      return &f.node->back();
    }
    return &((*f.node)[f.key] = std::move(v));
  }
  bool open(Json v) {
    Json *n = place(std::move(v));
    stack_.push_back({n, std::string()});
    return true;
  }
};

struct Reader {
  std::string error;
  std::vector<std::vector<Keyframe>> *side = nullptr;

  bool fail(const std::string &path, const std::string &what) {
    if (error.empty()) error = (path.empty() ? "/" : path) + ": " + what;
    return false;
  }
  const Json *member(const Json &obj, const std::string &path, const char *key, bool required) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) fail(path + "/" + key, "missing (required)");
      return nullptr;
    }
    return &*it;
  }
  bool object(const Json &v, const std::string &path) {
    return v.is_object() || fail(path, "must be an object");
  }
  bool array(const Json *v, const std::string &path) {
    return (v && v->is_array()) || fail(path, "must be an array");
  }
  bool str(const Json &obj, const std::string &path, const char *key, std::string *out,
           bool required = true) {
    const Json *v = member(obj, path, key, required);
    if (!v) return !required;
    if (!v->is_string()) return fail(path + "/" + key, "must be a string");
    *out = v->get<std::string>();
    return true;
  }
  bool integer(const Json &obj, const std::string &path, const char *key, int64_t lo, int64_t hi,
               int64_t *out, bool required = true) {
    const Json *v = member(obj, path, key, required);
    if (!v) return !required;
    const std::string p = path + "/" + key;
    if (!v->is_number_integer())
      return fail(p,
                  "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    int64_t x;
    if (v->is_number_unsigned()) {
      const uint64_t u = v->get<uint64_t>();
      if (u > uint64_t(std::numeric_limits<int64_t>::max()))
        return fail(p, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      x = int64_t(u);
    } else {
      x = v->get<int64_t>();
    }
    if (x < lo || x > hi)
      return fail(p, std::to_string(x) + " is out of range [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
    *out = x;
    return true;
  }
  bool number(const Json &obj, const std::string &path, const char *key, double lo, double hi,
              double *out, bool required = true) {
    const Json *v = member(obj, path, key, required);
    if (!v) return !required;
    const std::string p = path + "/" + key;
    char range[96];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    if (!v->is_number()) return fail(p, std::string("must be a number in ") + range);
    const double x = v->get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      return fail(p, std::string("is out of range ") + range);
    *out = x;
    return true;
  }

  bool keyframe(const Json &v, const std::string &p, Keyframe *k) {
    if (!object(v, p)) return false;
    int64_t pos = 0;
    if (!integer(v, p, "relative_position", 0, std::numeric_limits<int32_t>::max(), &pos))
      return false;
    k->relative_position = int32_t(pos);
    if (!number(v, p, "amplitude_modulation", -1.0, 1.0, &k->amplitude)) return false;
    int64_t f = 0;
    return integer(v, p, "frequency_modulation", 0, std::numeric_limits<int32_t>::max(), &f, false);
  }
  bool effect(const Json &v, const std::string &p, Effect *e) {
    if (!object(v, p)) return false;
    std::string type;
    if (!str(v, p, "effect_type", &type)) return false;
    if (type != "Basis")
      return fail(p + "/effect_type", "\"" + type + "\" is not supported (Basis)");
    int64_t x = 0;
    // id: required for reference effects only (the reference loader's
    // rule); the reference Encoder writes basis effects without it.
    x = -1;
    if (!integer(v, p, "id", 0, std::numeric_limits<int32_t>::max(), &x, false)) return false;
    e->id = int32_t(x);
    if (!integer(v, p, "position", 0, std::numeric_limits<int32_t>::max(), &x)) return false;
    e->position = int32_t(x);
    std::string signal;
    if (!str(v, p, "base_signal", &signal, false)) return false;
    const Json *kfs = member(v, p, "keyframes", true);
    if (kfs && kfs->is_binary() && side && kfs->get_binary().subtype() < side->size()) {
      e->keyframes = std::move((*side)[size_t(kfs->get_binary().subtype())]);
      return true;
    }
    if (!array(kfs, p + "/keyframes")) return false;
    e->keyframes.resize(kfs->size());
    for (size_t i = 0; i < kfs->size(); ++i)
      if (!keyframe((*kfs)[i], p + "/keyframes/" + std::to_string(i), &e->keyframes[i]))
        return false;
    return true;
  }
  bool band(const Json &v, const std::string &p, Band *b) {
    if (!object(v, p)) return false;
    std::string type;
    if (!str(v, p, "band_type", &type)) return false;
    if (type != "Curve") return fail(p + "/band_type", "\"" + type + "\" is not supported (Curve)");
    std::string curve = "Linear";
    if (!str(v, p, "curve_type", &curve, false)) return false;
    if (curve == "Linear")
      b->curve = CurveType::Linear;
    else if (curve == "Cubic")
      b->curve = CurveType::Cubic;
    else if (curve == "Unknown")
      b->curve = CurveType::Unknown;
    else
      return fail(p + "/curve_type", "\"" + curve + "\" is not supported (Linear, Cubic, Unknown)");
    int64_t x = 0;
    if (!integer(v, p, "lower_frequency_limit", 0, 10000, &x)) return false;
    b->lower_frequency_limit_hz = int32_t(x);
    if (!integer(v, p, "upper_frequency_limit", 0, 10000, &x)) return false;
    b->upper_frequency_limit_hz = int32_t(x);
    const Json *effs = member(v, p, "effects", true);
    if (!array(effs, p + "/effects")) return false;
    b->effects.resize(effs->size());
    for (size_t i = 0; i < effs->size(); ++i)
      if (!effect((*effs)[i], p + "/effects/" + std::to_string(i), &b->effects[i]))
        return false;
      else if (b->effects[i].id < 0)
        b->effects[i].id = int32_t(i);  // no id given: its index
    return true;
  }
  bool channel(const Json &v, const std::string &p, Channel *c) {
    if (!object(v, p)) return false;
    int64_t x = 0;
    if (!integer(v, p, "id", 0, std::numeric_limits<int32_t>::max(), &x)) return false;
    c->id = int32_t(x);
    if (!str(v, p, "description", &c->description)) return false;
    if (!number(v, p, "gain", 0.0, 1e6, &c->gain)) return false;
    if (!number(v, p, "mixing_coefficient", 0.0, 1e6, &c->mixing_coefficient)) return false;
    if (!integer(v, p, "body_part_mask", 0, std::numeric_limits<uint32_t>::max(), &x)) return false;
    c->body_part_mask = uint32_t(x);
    if (!integer(v, p, "reference_device_id", 0, std::numeric_limits<int32_t>::max(), &x, false))
      return false;
    c->reference_device_id = member(v, p, "reference_device_id", false) ? int32_t(x) : -1;
    if (const Json *d = member(v, p, "direction", false)) {
      const std::string dp = p + "/direction";
      if (!object(*d, dp)) return false;
      const char *axes[3] = {"X", "Y", "Z"};
      for (int i = 0; i < 3; ++i) {
        if (!integer(*d, dp, axes[i], -128, 127, &x)) return false;
        c->direction[i] = int8_t(x);
      }
    }
    const Json *bands = member(v, p, "bands", true);
    if (!array(bands, p + "/bands")) return false;
    c->bands.resize(bands->size());
    for (size_t i = 0; i < bands->size(); ++i)
      if (!band((*bands)[i], p + "/bands/" + std::to_string(i), &c->bands[i])) return false;
    return true;
  }
  bool perception(const Json &v, const std::string &p, Perception *q) {
    if (!object(v, p)) return false;
    int64_t x = 0;
    if (!integer(v, p, "id", 0, std::numeric_limits<int32_t>::max(), &x)) return false;
    q->id = int32_t(x);
    if (!integer(v, p, "avatar_id", 0, std::numeric_limits<int32_t>::max(), &x)) return false;
    q->avatar_id = int32_t(x);
    if (!str(v, p, "description", &q->description)) return false;
    if (!str(v, p, "perception_modality", &q->modality)) return false;
    const Json *lib = member(v, p, "effect_library", true);
    if (!array(lib, p + "/effect_library")) return false;
    if (!lib->empty()) return fail(p + "/effect_library", "library effects are not supported");
    if (const Json *devs = member(v, p, "reference_devices", false)) {
      if (!array(devs, p + "/reference_devices")) return false;
      q->reference_devices.resize(devs->size());
      for (size_t i = 0; i < devs->size(); ++i) {
        const std::string dp = p + "/reference_devices/" + std::to_string(i);
        const Json &d = (*devs)[i];
        ReferenceDevice &r = q->reference_devices[i];
        if (!object(d, dp)) return false;
        if (!integer(d, dp, "id", 1, std::numeric_limits<int32_t>::max(), &x)) return false;
        r.id = int32_t(x);
        if (!str(d, dp, "name", &r.name)) return false;
        if (!number(d, dp, "maximum_amplitude", 0.0, 1e9, &r.maximum_amplitude, false))
          return false;
      }
    }
    const Json *chans = member(v, p, "channels", true);
    if (!array(chans, p + "/channels")) return false;
    q->channels.resize(chans->size());
    for (size_t i = 0; i < chans->size(); ++i)
      if (!channel((*chans)[i], p + "/channels/" + std::to_string(i), &q->channels[i]))
        return false;
    return true;
  }
  bool experience(const Json &v, Experience *e) {
    if (!object(v, "")) return false;
    if (!str(v, "", "version", &e->version)) return false;
    if (!str(v, "", "profile", &e->profile)) return false;
    int64_t x = 0;
    if (!integer(v, "", "level", 1, 2, &x)) return false;
    e->level = int32_t(x);
    if (!str(v, "", "date", &e->date)) return false;
    if (!str(v, "", "description", &e->description)) return false;
    if (!integer(v, "", "timescale", 1, std::numeric_limits<uint32_t>::max(), &x)) return false;
    e->timescale = uint32_t(x);
    const Json *avatars = member(v, "", "avatars", true);
    if (!array(avatars, "/avatars")) return false;
    const Json *syncs = member(v, "", "syncs", true);
    if (!array(syncs, "/syncs")) return false;
    e->syncs.resize(syncs->size());
    for (size_t i = 0; i < syncs->size(); ++i) {
      const std::string sp = "/syncs/" + std::to_string(i);
      if (!object((*syncs)[i], sp)) return false;
      if (!integer((*syncs)[i], sp, "timestamp", 0, std::numeric_limits<int32_t>::max(), &x))
        return false;
      e->syncs[i] = int32_t(x);
    }
    const Json *ps = member(v, "", "perceptions", true);
    if (!array(ps, "/perceptions")) return false;
    e->perceptions.resize(ps->size());
    for (size_t i = 0; i < ps->size(); ++i)
      if (!perception((*ps)[i], "/perceptions/" + std::to_string(i), &e->perceptions[i]))
        return false;
    return true;
  }
};

void append_string(std::string *o, const std::string &s) {
  *o += Json(s).dump();
}

void append_number(std::string *o, double v) {
  char buf[32];
  // 7 significant digits: an amplitude in [-1, 1] reads back within 5e-7 of
  // what was written. std::to_chars: no locale, faster than snprintf.
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 7);
  o->append(buf, size_t(r.ptr - buf));
}

void append_int(std::string *o, int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  o->append(buf, size_t(r.ptr - buf));
}

}  // namespace

const char *curve_name(CurveType c) {
  switch (c) {
    case CurveType::Linear:
      return "Linear";
    case CurveType::Cubic:
      return "Cubic";
    case CurveType::Unknown:
      break;
  }
  return "Unknown";
}

std::string validate(const Experience &e) {
  if (e.version.size() < 4 || e.version.compare(0, 4, "2023") < 0)
    return "/version: must name a year 2023 or later (\"2023\")";
  if (e.profile != "Main" && e.profile != "Simple Parametric")
    return "/profile: must be \"Main\" or \"Simple Parametric\"";
  if (e.timescale == 0) return "/timescale: must be at least 1";
  if (e.profile == "Simple Parametric" && e.timescale != 1000)
    return "/timescale: the Simple Parametric profile needs 1000";
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi) {
    const Perception &p = e.perceptions[pi];
    const std::string pp = "/perceptions/" + std::to_string(pi);
    for (size_t j = 0; j < pi; ++j)
      if (e.perceptions[j].id == p.id)
        return pp + "/id: " + std::to_string(p.id) + " is not unique";
    for (size_t ci = 0; ci < p.channels.size(); ++ci) {
      const Channel &c = p.channels[ci];
      const std::string cp = pp + "/channels/" + std::to_string(ci);
      if (c.reference_device_id >= 0) {
        bool found = false;
        for (const ReferenceDevice &r : p.reference_devices) found |= r.id == c.reference_device_id;
        if (!found)
          return cp + "/reference_device_id: no reference device " +
                 std::to_string(c.reference_device_id) + " in this perception";
      }
      {
        // The reference software's check: a direction is a unit vector with
        // components in 1/127 (norm within 1 %).
        const double nx = c.direction[0] / 127.0, ny = c.direction[1] / 127.0,
                     nz = c.direction[2] / 127.0;
        const double norm = std::sqrt(nx * nx + ny * ny + nz * nz);
        if (norm != 0.0 && (norm < 0.99 || norm > 1.01))
          return cp + "/direction: must be a unit vector, components in 1/127 (norm " +
                 std::to_string(norm) + ")";
      }
      for (size_t bi = 0; bi < c.bands.size(); ++bi) {
        const Band &b = c.bands[bi];
        const std::string bp = cp + "/bands/" + std::to_string(bi);
        if (b.upper_frequency_limit_hz < b.lower_frequency_limit_hz)
          return bp + "/upper_frequency_limit: below lower_frequency_limit";
        int64_t end_prev = -1;
        for (size_t ei = 0; ei < b.effects.size(); ++ei) {
          const Effect &f = b.effects[ei];
          const std::string ep = bp + "/effects/" + std::to_string(ei);
          if (f.position < 0) return ep + "/position: must be ≥ 0";
          if (int64_t(f.position) <= end_prev && !f.keyframes.empty())
            return ep + "/position: the effect starts before the previous one ends (" +
                   std::to_string(end_prev) + ")";
          int64_t prev = -1;
          for (size_t ki = 0; ki < f.keyframes.size(); ++ki) {
            const Keyframe &k = f.keyframes[ki];
            if (k.relative_position <= prev)
              return ep + "/keyframes/" + std::to_string(ki) +
                     "/relative_position: keyframes must be strictly increasing (" +
                     std::to_string(k.relative_position) + " after " + std::to_string(prev) + ")";
            if (!std::isfinite(k.amplitude) || k.amplitude < -1.0 || k.amplitude > 1.0)
              return ep + "/keyframes/" + std::to_string(ki) +
                     "/amplitude_modulation: is out of range [-1, 1]";
            prev = k.relative_position;
          }
          if (prev >= 0) {
            end_prev = int64_t(f.position) + prev;
            if (end_prev > std::numeric_limits<int32_t>::max())
              return ep + "/keyframes: ends beyond the 32-bit time line";
          }
        }
      }
    }
  }
  return {};
}

bool read_hjif(const std::string &text, Experience *out, std::string *error) {
  std::string err;
  if (text.size() > kMaxBytes) {
    err = "/: the document is larger than " + std::to_string(kMaxBytes >> 20) + " MiB";
  } else if (!depth_ok(text, kMaxDepth)) {
    err = "/: nests objects and arrays deeper than " + std::to_string(kMaxDepth) + " levels";
  } else {
    Builder b;
    if (!Json::sax_parse(text, &b, nlohmann::json::input_format_t::json, /*strict=*/true)) {
      err = b.error.empty() ? "/: is not valid JSON" : b.error;
    } else {
      const Json &doc = b.root;
      Reader r;
      r.side = &b.keyframes;
      Experience e;
      if (r.experience(doc, &e)) {
        err = validate(e);
        if (err.empty()) {
          *out = std::move(e);
          return true;
        }
      } else {
        err = r.error;
      }
    }
  }
  if (error) *error = err;
  return false;
}

std::string write_hjif(const Experience &e) {
  std::string o;
  size_t n_kf = 0;
  for (const Perception &p : e.perceptions)
    for (const Channel &c : p.channels)
      for (const Band &b : c.bands)
        for (const Effect &f : b.effects) n_kf += f.keyframes.size();
  o.reserve(4096 + n_kf * 72);
  o += "{\n  \"version\": ";
  append_string(&o, e.version);
  o += ",\n  \"profile\": ";
  append_string(&o, e.profile);
  o += ",\n  \"level\": ";
  append_int(&o, e.level);
  o += ",\n  \"date\": ";
  append_string(&o, e.date);
  o += ",\n  \"description\": ";
  append_string(&o, e.description);
  o += ",\n  \"timescale\": ";
  append_int(&o, e.timescale);
  o += ",\n  \"avatars\": [],\n  \"syncs\": [";
  for (size_t i = 0; i < e.syncs.size(); ++i) {
    o += i ? ", {\"timestamp\": " : "{\"timestamp\": ";
    append_int(&o, e.syncs[i]);
    o += "}";
  }
  o += "],\n  \"perceptions\": [";
  for (size_t pi = 0; pi < e.perceptions.size(); ++pi) {
    const Perception &p = e.perceptions[pi];
    o += pi ? ",\n    {\"id\": " : "\n    {\"id\": ";
    append_int(&o, p.id);
    o += ", \"avatar_id\": ";
    append_int(&o, p.avatar_id);
    o += ", \"description\": ";
    append_string(&o, p.description);
    o += ", \"perception_modality\": ";
    append_string(&o, p.modality);
    o += ", \"effect_library\": [], \"reference_devices\": [";
    for (size_t ri = 0; ri < p.reference_devices.size(); ++ri) {
      const ReferenceDevice &r = p.reference_devices[ri];
      o += ri ? ", {\"id\": " : "{\"id\": ";
      append_int(&o, r.id);
      o += ", \"name\": ";
      append_string(&o, r.name);
      o += ", \"maximum_amplitude\": ";
      append_number(&o, r.maximum_amplitude);
      o += "}";
    }
    o += "],\n     \"channels\": [";
    for (size_t ci = 0; ci < p.channels.size(); ++ci) {
      const Channel &c = p.channels[ci];
      o += ci ? ",\n      {\"id\": " : "\n      {\"id\": ";
      append_int(&o, c.id);
      o += ", \"description\": ";
      append_string(&o, c.description);
      o += ", \"gain\": ";
      append_number(&o, c.gain);
      o += ", \"mixing_coefficient\": ";
      append_number(&o, c.mixing_coefficient);
      o += ", \"body_part_mask\": ";
      append_int(&o, c.body_part_mask);
      if (c.reference_device_id >= 0) {
        o += ", \"reference_device_id\": ";
        append_int(&o, c.reference_device_id);
      }
      o += ", \"direction\": {\"X\": ";
      append_int(&o, c.direction[0]);
      o += ", \"Y\": ";
      append_int(&o, c.direction[1]);
      o += ", \"Z\": ";
      append_int(&o, c.direction[2]);
      o += "},\n       \"bands\": [";
      for (size_t bi = 0; bi < c.bands.size(); ++bi) {
        const Band &b = c.bands[bi];
        o += bi ? ", {\"band_type\": \"Curve\", \"curve_type\": "
                : "{\"band_type\": \"Curve\", \"curve_type\": ";
        append_string(&o, curve_name(b.curve));
        o += ", \"lower_frequency_limit\": ";
        append_int(&o, b.lower_frequency_limit_hz);
        o += ", \"upper_frequency_limit\": ";
        append_int(&o, b.upper_frequency_limit_hz);
        o += ", \"effects\": [";
        for (size_t ei = 0; ei < b.effects.size(); ++ei) {
          const Effect &f = b.effects[ei];
          o += ei ? ",\n         {\"id\": " : "\n         {\"id\": ";
          append_int(&o, f.id);
          o += ", \"position\": ";
          append_int(&o, f.position);
          o += ", \"effect_type\": \"Basis\", \"keyframes\": [";
          for (size_t ki = 0; ki < f.keyframes.size(); ++ki) {
            o += ki ? ", {\"relative_position\": " : "{\"relative_position\": ";
            append_int(&o, f.keyframes[ki].relative_position);
            o += ", \"amplitude_modulation\": ";
            append_number(&o, f.keyframes[ki].amplitude);
            o += "}";
          }
          o += "]}";
        }
        o += "]}";
      }
      o += "]}";
    }
    o += "]}";
  }
  o += "\n  ]\n}\n";
  return o;
}

}  // namespace haptic::hjif
