// MPEG-I Haptics (ISO/IEC 23090-31) experiences for gst-haptic's force
// tracks: the model, the mapping from a force track to it and back, and
// strict readers and writers of `.hjif` (JSON) and `.hmpg` (packetised
// binary). src/hjif/README.md states the mapping and the formats.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace haptic::hjif {

// --- the experience (the part of the standard's data model we use) --------

enum class CurveType { Unknown, Linear, Cubic };  // "Unknown": step (hold)

struct Keyframe {
  int32_t relative_position = 0;  // timescale ticks from the effect's position
  double amplitude = 0.0;         // amplitude_modulation, [-1, 1]
};

struct Effect {
  int32_t id = 0;
  int32_t position = 0;             // timescale ticks from the stream start
  std::vector<Keyframe> keyframes;  // relative positions strictly increasing
};

struct Band {
  CurveType curve = CurveType::Linear;
  int32_t lower_frequency_limit_hz = 0;
  int32_t upper_frequency_limit_hz = 0;
  std::vector<Effect> effects;  // positions strictly increasing, not overlapping
};

struct Channel {
  int32_t id = 0;
  std::string description;
  double gain = 1.0;
  double mixing_coefficient = 1.0;
  uint32_t body_part_mask = 0;
  int32_t reference_device_id = -1;            // -1: none
  std::array<int8_t, 3> direction{{0, 0, 0}};  // device frame, X right, Y up, Z toward the user
  std::vector<Band> bands;
};

struct ReferenceDevice {
  int32_t id = 0;
  std::string name;
  double maximum_amplitude = 0.0;  // full scale: N for force, N·m for torque
};

struct Perception {
  int32_t id = 0;
  int32_t avatar_id = 0;
  std::string description;  // "force" or "torque" (what this mapping writes)
  std::string modality = "Force";
  std::vector<ReferenceDevice> reference_devices;
  std::vector<Channel> channels;
};

struct Experience {
  std::string version = "2023";
  std::string profile = "Simple Parametric";
  int32_t level = 1;
  std::string date = "2026-01-01";
  std::string description;
  uint32_t timescale = 1000;   // ticks per second
  std::vector<int32_t> syncs;  // sync timestamps (ticks)
  std::vector<Perception> perceptions;
};

// --- the force track (what the sink records and the source plays) -----

struct Sample {
  int64_t t_ms = 0;                          // from the stream start
  std::array<double, 3> force_n{{0, 0, 0}};  // device frame
  std::array<double, 3> torque_nm{{0, 0, 0}};
};

struct TrackOptions {
  double fmax_n = 1.0;      // full scale of the force amplitudes (> 0)
  double tau_max_nm = 0.0;  // full scale of the torque; 0: no torque perception
  bool torque = false;      // write the torque perception
  CurveType curve = CurveType::Linear;
  int32_t max_effect_ms = 60000;  // an effect spans at most this (fits 16-bit positions)
  std::string description = "gst-haptic force track";
  std::string date = "2026-01-01";
};

// The mapping of src/hjif/README.md: perception 1 "force" (and 2 "torque"),
// one channel per axis x, y, z with its direction, one Curve band, effects
// of at most max_effect_ms, keyframes at the samples' times (several
// samples in one ms: the last one wins), amplitude = value / full scale
// clamped to [-1, 1]. Samples must be in time order (t_ms ≥ 0).
Experience from_track(const std::vector<Sample> &samples, const TrackOptions &options);

// A force track read back: for one perception the full scale (its
// reference device's maximum_amplitude, else 1), the curve per axis.
struct AxisCurve {
  CurveType curve = CurveType::Linear;
  std::vector<int64_t> t_ms;  // absolute, strictly increasing
  std::vector<double> value;  // N or N·m (amplitude × full scale × gain)
  // The value at t_ms (interpolated per the curve; held before the first
  // and after the last keyframe).
  double at(int64_t t_ms_query) const;
};

struct Playback {
  std::array<AxisCurve, 3> force;  // x, y, z; an axis without a channel is empty (0)
  std::array<AxisCurve, 3> torque;
  bool has_torque = false;
  double fmax_n = 1.0, tau_max_nm = 0.0;
  std::vector<int64_t> times_ms;  // the union of all keyframe times, increasing
  int64_t duration_ms() const { return times_ms.empty() ? 0 : times_ms.back(); }
};

// Finds the "force" (and "torque") perceptions of e (perception 1, else the
// first of modality Force, is the force) and maps each channel by its
// direction to an axis. False with *error naming the path when e has no
// Force perception or a channel whose direction is no unit axis.
bool to_playback(const Experience &e, Playback *out, std::string *error);

// --- the formats ---------------------------------------------------------

// Strict readers: false with *error "<what> at <JSON path>" (e.g.
// "/perceptions/0/channels/1/bands/0/effects/0/keyframes/3/amplitude_modulation:
// must be a number in [-1, 1]") and *out untouched. Bounded: nesting
// (kMaxDepth), size, counts. Never a crash or a hang on any bytes.
constexpr size_t kMaxDepth = 32;
constexpr size_t kMaxBytes = size_t(1) << 30;
bool read_hjif(const std::string &text, Experience *out, std::string *error);
std::string write_hjif(const Experience &e);

// The binary format: the MIHS bit stream of the standard as the reference
// software writes and reads it (src/hjif/README.md, ".hmpg"). The writer
// refuses (false, *error naming the JSON path) what the stream cannot carry,
// e.g. a keyframe relative position beyond 16 bits; the reader's errors are
// "byte <offset>: <field>: <what>".
bool read_hmpg(const std::string &bytes, Experience *out, std::string *error);
bool write_hmpg(const Experience &e, std::string *bytes, std::string *error);
// How the 8-bit amplitudes and 32-bit real fields are quantised: Nearest
// (the default: at most half a step of 2/255 off) or Truncate (toward 0 of
// the code, as the reference software's writer does: its output byte for
// byte, at most one step off).
enum class Quantisation { Nearest, Truncate };
bool write_hmpg(const Experience &e, std::string *bytes, std::string *error, Quantisation q);

// Checks what read_hjif checks on a model built in code (the writer's
// preconditions): empty string when valid, else "<path>: <what>".
std::string validate(const Experience &e);

// Files: the format from the extension (.hjif or .hmpg, case-insensitive).
bool read_file(const std::string &path, Experience *out, std::string *error);
bool write_file(const std::string &path, const Experience &e, std::string *error);

const char *curve_name(CurveType c);

}  // namespace haptic::hjif
