// The mapping of a force track to an MPEG-I Haptics experience and back
// (src/hjif/README.md, "The mapping"), and the file helpers.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "hjif/hjif.h"

namespace haptic::hjif {
namespace {

constexpr const char *kAxisName[3] = {"x (right)", "y (up)", "z (toward the user)"};

double clamp_unit(double v) {
  if (!std::isfinite(v)) return 0.0;
  return std::max(-1.0, std::min(1.0, v));
}

Perception make_perception(int32_t id, const char *what, double full_scale,
                           const std::vector<Sample> &samples, const TrackOptions &o, bool torque) {
  Perception p;
  p.id = id;
  p.avatar_id = 0;
  p.description = what;
  p.modality = "Force";
  ReferenceDevice dev;
  dev.id = 1;  // the schema's minimum
  dev.name =
      torque ? "gst-haptic device, torque full scale N·m" : "gst-haptic device, force full scale N";
  dev.maximum_amplitude = full_scale;
  p.reference_devices.push_back(dev);

  // The Nyquist frequency of the shortest step between samples, as an
  // integer (the reference software reads the limits as integers).
  int64_t min_dt_ms = 0;
  for (size_t i = 1; i < samples.size(); ++i) {
    const int64_t d = samples[i].t_ms - samples[i - 1].t_ms;
    if (d > 0 && (min_dt_ms == 0 || d < min_dt_ms)) min_dt_ms = d;
  }
  const int32_t upper_hz = min_dt_ms > 0 ? int32_t(std::max<int64_t>(1, 500 / min_dt_ms)) : 1;

  for (int axis = 0; axis < 3; ++axis) {
    Channel c;
    // Unique across the experience: the reference stream reader looks a
    // channel up by its id in every perception (src/hjif/README.md).
    c.id = axis + (torque ? 3 : 0);
    c.description = std::string(what) + " " + kAxisName[axis];
    c.reference_device_id = 1;
    c.body_part_mask = 0;
    c.direction[size_t(axis)] = 127;  // unit vector, components in 1/127
    Band b;
    b.curve = o.curve;
    b.lower_frequency_limit_hz = 0;
    b.upper_frequency_limit_hz = upper_hz;
    Effect *cur = nullptr;
    for (const Sample &s : samples) {
      const int64_t t = std::max<int64_t>(0, s.t_ms);
      const double v = (torque ? s.torque_nm : s.force_n)[size_t(axis)];
      const double a = clamp_unit(v / full_scale);
      if (!cur || t - cur->position > o.max_effect_ms) {
        if (cur && !cur->keyframes.empty() &&
            t <= int64_t(cur->position) + cur->keyframes.back().relative_position)
          continue;  // not after the last keyframe: dropped (kept strictly increasing)
        b.effects.emplace_back();
        cur = &b.effects.back();
        cur->id = int32_t(b.effects.size() - 1);
        cur->position = int32_t(t);
      }
      const int32_t rel = int32_t(t - cur->position);
      if (!cur->keyframes.empty() && rel <= cur->keyframes.back().relative_position) {
        if (rel == cur->keyframes.back().relative_position) cur->keyframes.back().amplitude = a;
        continue;  // the same ms: the last sample wins; earlier: out of order, dropped
      }
      cur->keyframes.push_back({rel, a});
    }
    c.bands.push_back(std::move(b));
    p.channels.push_back(std::move(c));
  }
  return p;
}

bool lower_ext(const std::string &path, const char *ext) {
  const std::string e(ext);
  if (path.size() < e.size()) return false;
  std::string tail = path.substr(path.size() - e.size());
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char ch) { return char(std::tolower(ch)); });
  return tail == e;
}

}  // namespace

Experience from_track(const std::vector<Sample> &samples, const TrackOptions &o) {
  Experience e;
  e.description = o.description;
  e.date = o.date;
  e.timescale = 1000;
  e.syncs.push_back(0);
  const double fmax = o.fmax_n > 0 && std::isfinite(o.fmax_n) ? o.fmax_n : 1.0;
  e.perceptions.push_back(make_perception(1, "force", fmax, samples, o, false));
  if (o.torque && o.tau_max_nm > 0 && std::isfinite(o.tau_max_nm))
    e.perceptions.push_back(make_perception(2, "torque", o.tau_max_nm, samples, o, true));
  return e;
}

double AxisCurve::at(int64_t q) const {
  if (t_ms.empty()) return 0.0;
  if (q <= t_ms.front()) return value.front();
  if (q >= t_ms.back()) return value.back();
  const size_t i1 = size_t(std::upper_bound(t_ms.begin(), t_ms.end(), q) - t_ms.begin());
  const size_t i0 = i1 - 1;
  const double t0 = double(t_ms[i0]), t1 = double(t_ms[i1]);
  const double v0 = value[i0], v1 = value[i1];
  const double h = t1 - t0, s = (double(q) - t0) / h;
  switch (curve) {
    case CurveType::Unknown:
      return v0;
    case CurveType::Linear:
      return v0 + (v1 - v0) * s;
    case CurveType::Cubic: {
      // Cubic Hermite with finite-difference tangents (Catmull-Rom on
      // uneven times): passes through every keyframe.
      auto slope = [&](size_t i) {
        const size_t a = i ? i - 1 : i, b = i + 1 < t_ms.size() ? i + 1 : i;
        return (value[b] - value[a]) / double(t_ms[b] - t_ms[a]);
      };
      const double m0 = slope(i0) * h, m1 = slope(i1) * h;
      const double s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * v0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * v1 +
             (s3 - s2) * m1;
    }
  }
  return v0;
}

bool to_playback(const Experience &e, Playback *out, std::string *error) {
  Playback pb;
  int force_i = -1, torque_i = -1;
  for (size_t i = 0; i < e.perceptions.size(); ++i) {
    const Perception &p = e.perceptions[i];
    if (p.modality != "Force") continue;
    if (p.description == "torque") {
      if (torque_i < 0) torque_i = int(i);
    } else if (force_i < 0 || p.id == 1) {
      force_i = int(i);
    }
  }
  if (force_i < 0) {
    if (error) *error = "/perceptions: no perception of modality \"Force\" to play";
    return false;
  }
  for (int which = 0; which < 2; ++which) {
    const int pi = which ? torque_i : force_i;
    if (pi < 0) continue;
    const Perception &p = e.perceptions[size_t(pi)];
    const std::string pp = "/perceptions/" + std::to_string(pi);
    std::array<AxisCurve, 3> &axes = which ? pb.torque : pb.force;
    double full_scale_seen = 0.0;
    for (size_t ci = 0; ci < p.channels.size(); ++ci) {
      const Channel &c = p.channels[ci];
      const std::string cp = pp + "/channels/" + std::to_string(ci);
      int axis = -1, sign = 1, nonzero = 0;
      for (int k = 0; k < 3; ++k)
        if (c.direction[size_t(k)] != 0) {
          ++nonzero;
          axis = k;
          sign = c.direction[size_t(k)] > 0 ? 1 : -1;
        }
      if (nonzero != 1) {
        if (error) *error = cp + "/direction: must be along one device axis (X, Y or Z)";
        return false;
      }
      if (!axes[size_t(axis)].t_ms.empty()) {
        if (error) *error = cp + "/direction: a second channel for the same axis";
        return false;
      }
      if (c.bands.size() > 1) {
        if (error) *error = cp + "/bands: more than one band per channel is not supported";
        return false;
      }
      double full_scale = 1.0;
      for (const ReferenceDevice &r : p.reference_devices)
        if (r.id == c.reference_device_id && r.maximum_amplitude > 0)
          full_scale = r.maximum_amplitude;
      full_scale_seen = std::max(full_scale_seen, full_scale);
      AxisCurve &ac = axes[size_t(axis)];
      if (c.bands.empty()) continue;
      ac.curve = c.bands[0].curve;
      for (size_t ei = 0; ei < c.bands[0].effects.size(); ++ei) {
        const Effect &f = c.bands[0].effects[ei];
        for (const Keyframe &k : f.keyframes) {
          const int64_t t = int64_t(f.position) + k.relative_position;
          if (!ac.t_ms.empty() && t <= ac.t_ms.back()) {
            if (error)
              *error = cp + "/bands/0/effects/" + std::to_string(ei) +
                       ": keyframes overlap the previous effect";
            return false;
          }
          ac.t_ms.push_back(t);
          ac.value.push_back(sign * k.amplitude * full_scale * c.gain);
        }
      }
    }
    if (which) {
      pb.has_torque = true;
      pb.tau_max_nm = full_scale_seen;
    } else {
      pb.fmax_n = full_scale_seen > 0 ? full_scale_seen : 1.0;
    }
  }
  std::vector<int64_t> all;
  for (const auto *set : {&pb.force, &pb.torque})
    for (const AxisCurve &a : *set) all.insert(all.end(), a.t_ms.begin(), a.t_ms.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  pb.times_ms = std::move(all);
  *out = std::move(pb);
  return true;
}

bool read_file(const std::string &path, Experience *out, std::string *error) {
  const bool hjif = lower_ext(path, ".hjif"), hmpg = lower_ext(path, ".hmpg");
  if (!hjif && !hmpg) {
    if (error) *error = path + ": the name must end in .hjif (JSON) or .hmpg (binary)";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = path + ": cannot be opened for reading";
    return false;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || uint64_t(size) > kMaxBytes) {
    if (error) *error = path + ": is not a regular file of at most 1 GiB";
    return false;
  }
  in.seekg(0);
  std::string bytes(size_t(size), '\0');
  if (size && !in.read(&bytes[0], size)) {
    if (error) *error = path + ": read failed";
    return false;
  }
  std::string err;
  const bool ok = hjif ? read_hjif(bytes, out, &err) : read_hmpg(bytes, out, &err);
  if (!ok && error) *error = path + ": " + err;
  return ok;
}

bool write_file(const std::string &path, const Experience &e, std::string *error) {
  const bool hjif = lower_ext(path, ".hjif"), hmpg = lower_ext(path, ".hmpg");
  if (!hjif && !hmpg) {
    if (error) *error = path + ": the name must end in .hjif (JSON) or .hmpg (binary)";
    return false;
  }
  std::string bytes, err = validate(e);
  if (err.empty()) {
    if (hjif)
      bytes = write_hjif(e);
    else if (!write_hmpg(e, &bytes, &err)) {
      if (error) *error = path + ": " + err;
      return false;
    }
  } else {
    if (error) *error = path + ": " + err;
    return false;
  }
  std::ofstream outf(path, std::ios::binary | std::ios::trunc);
  if (!outf || !outf.write(bytes.data(), std::streamsize(bytes.size())) || !outf.flush()) {
    if (error) *error = path + ": cannot be written";
    return false;
  }
  return true;
}

}  // namespace haptic::hjif
