// src/hjif: the mapping, the .hjif and .hmpg readers and writers, and what
// the strict readers refuse.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hjif/hjif.h"

using namespace haptic::hjif;

namespace {

constexpr double kStep = 2.0 / 255.0;  // one 8-bit amplitude step of full scale

// A track like gaincontrol's: 25 fps, a force turning in the x-y plane with
// a z component, torque about z; full scale 4 N and 0.5 N·m.
std::vector<Sample> make_track(int64_t duration_ms, int64_t dt_ms = 40) {
  std::vector<Sample> s;
  for (int64_t t = 0; t <= duration_ms; t += dt_ms) {
    const double u = double(t) * 1e-3;
    Sample x;
    x.t_ms = t;
    x.force_n = {{3.9 * std::cos(u), 3.9 * std::sin(1.3 * u), -2.0 * std::sin(0.4 * u)}};
    x.torque_nm = {{0.0, 0.1, 0.45 * std::cos(2.0 * u)}};
    s.push_back(x);
  }
  return s;
}

TrackOptions options() {
  TrackOptions o;
  o.fmax_n = 4.0;
  o.tau_max_nm = 0.5;
  o.torque = true;
  return o;
}

void expect_same_force(const std::vector<Sample> &track, const Playback &pb, double tol_steps) {
  ASSERT_EQ(pb.times_ms.size(), track.size());
  for (const Sample &s : track) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(pb.force[size_t(a)].at(s.t_ms), s.force_n[size_t(a)], tol_steps * kStep * 4.0)
          << "force axis " << a << " at " << s.t_ms << " ms";
      EXPECT_NEAR(pb.torque[size_t(a)].at(s.t_ms), s.torque_nm[size_t(a)], tol_steps * kStep * 0.5)
          << "torque axis " << a << " at " << s.t_ms << " ms";
    }
  }
}

std::string expect_refused(const std::string &text) {
  Experience e;
  std::string err;
  EXPECT_FALSE(read_hjif(text, &e, &err)) << text.substr(0, 200);
  return err;
}

}  // namespace

TEST(Hjif, MappingHasTheFieldsTheReferenceSoftwareNeeds) {
  const Experience e = from_track(make_track(2000), options());
  const nlohmann::json j = nlohmann::json::parse(write_hjif(e));
  EXPECT_EQ(j["timescale"], 1000);
  EXPECT_TRUE(j["syncs"].is_array());
  EXPECT_TRUE(j["avatars"].is_array());
  ASSERT_EQ(j["perceptions"].size(), 2u);
  EXPECT_EQ(j["perceptions"][0]["perception_modality"], "Force");
  EXPECT_EQ(j["perceptions"][0]["description"], "force");
  EXPECT_EQ(j["perceptions"][1]["description"], "torque");
  EXPECT_DOUBLE_EQ(j["perceptions"][0]["reference_devices"][0]["maximum_amplitude"].get<double>(),
                   4.0);
  const auto &chans = j["perceptions"][0]["channels"];
  ASSERT_EQ(chans.size(), 3u);
  const char *axes[3] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(chans[a]["body_part_mask"].is_number_unsigned());
    for (int k = 0; k < 3; ++k) EXPECT_EQ(chans[a]["direction"][axes[k]], a == k ? 127 : 0);
    const auto &band = chans[a]["bands"][0];
    EXPECT_EQ(band["band_type"], "Curve");
    EXPECT_TRUE(band["lower_frequency_limit"].is_number_integer());
    EXPECT_TRUE(band["upper_frequency_limit"].is_number_integer());
    EXPECT_EQ(band["upper_frequency_limit"], 12);  // Nyquist of 25 fps, whole Hz
    const auto &kf = band["effects"][0]["keyframes"];
    ASSERT_EQ(kf.size(), 51u);
    for (size_t i = 0; i < kf.size(); ++i) {
      EXPECT_EQ(kf[i]["relative_position"], int(i) * 40);
      EXPECT_LE(std::abs(kf[i]["amplitude_modulation"].get<double>()), 1.0);
    }
  }
}

TEST(Hjif, JsonRoundTripKeepsTheForce) {
  const std::vector<Sample> track = make_track(10000);
  const Experience e = from_track(track, options());
  Experience back;
  std::string err;
  ASSERT_TRUE(read_hjif(write_hjif(e), &back, &err)) << err;
  Playback pb;
  ASSERT_TRUE(to_playback(back, &pb, &err)) << err;
  EXPECT_TRUE(pb.has_torque);
  EXPECT_DOUBLE_EQ(pb.fmax_n, 4.0);
  EXPECT_DOUBLE_EQ(pb.tau_max_nm, 0.5);
  expect_same_force(track, pb, 0.01);  // JSON keeps 7 digits: far inside a step
}

TEST(Hjif, BinaryRoundTripWithinOneStep) {
  const std::vector<Sample> track = make_track(10000);
  const Experience e = from_track(track, options());
  std::string bytes, err;
  ASSERT_TRUE(write_hmpg(e, &bytes, &err)) << err;
  Experience back;
  ASSERT_TRUE(read_hmpg(bytes, &back, &err)) << err;
  Playback pb;
  ASSERT_TRUE(to_playback(back, &pb, &err)) << err;
  expect_same_force(track, pb, 0.51);  // nearest code: half a step (+ the 32-bit gain's 2e-6)
  // Positions are exact.
  const auto &a = e.perceptions[0].channels[1].bands[0].effects;
  const auto &b = back.perceptions[0].channels[1].bands[0].effects;
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position);
    ASSERT_EQ(a[i].keyframes.size(), b[i].keyframes.size());
    for (size_t k = 0; k < a[i].keyframes.size(); ++k)
      EXPECT_EQ(a[i].keyframes[k].relative_position, b[i].keyframes[k].relative_position);
  }
}

// Reads big-endian bit fields, most significant bit first (the MIHS stream).
struct BitCursor {
  const std::string &s;
  size_t bit = 0;
  uint64_t u(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i, ++bit)
      v = (v << 1) | ((uint8_t(s.at(bit / 8)) >> (7 - bit % 8)) & 1u);
    return v;
  }
};

TEST(Hjif, BinaryUnitsAndPacketsAreWhatTheReadmeSays) {
  std::vector<Sample> track = make_track(200);  // 6 samples, 0..200 ms
  TrackOptions o = options();
  o.torque = false;
  const Experience e = from_track(track, o);
  std::string bytes, err;
  ASSERT_TRUE(write_hmpg(e, &bytes, &err)) << err;
  BitCursor c{bytes};
  // Unit 0: initialization (type 0, sync 0, layer 0, duration 0), its length.
  EXPECT_EQ(c.u(6), 0u);
  EXPECT_EQ(c.u(2), 0u);
  EXPECT_EQ(c.u(4), 0u);
  EXPECT_EQ(c.u(24), 0u);
  const size_t init_len = c.u(32);
  c.u(4);
  const size_t init_end = 9 + init_len;
  // Its packets: initialization timing (11), haptics (1), perception (2),
  // three channels (3), three bands (4).
  std::vector<uint64_t> types;
  while (c.bit / 8 < init_end) {
    const size_t start = c.bit / 8;
    types.push_back(c.u(6));
    const size_t len = c.u(17);
    c.u(1);
    if (types.size() == 1) {
      EXPECT_EQ(len, 15u);
      EXPECT_EQ(c.u(32), 0u);     // time
      EXPECT_EQ(c.u(32), 1000u);  // timescale
      EXPECT_EQ(c.u(24), 128u);   // nominal packet duration
    }
    c.bit = (start + 3 + len) * 8;
  }
  EXPECT_EQ(types, (std::vector<uint64_t>{11, 1, 2, 3, 3, 3, 4, 4, 4}));
  ASSERT_EQ(c.bit / 8, init_end);
  // Then two temporal units (type 1) of 128 ms: keyframes 0, 40, 80, 120 ms
  // and 160, 200 ms, one data packet (5) per axis each.
  for (int u = 0; u < 2; ++u) {
    EXPECT_EQ(c.u(6), 1u) << "unit " << u;
    EXPECT_EQ(c.u(2), u == 0 ? 0u : 1u);  // the second continues the effect (DAU)
    c.u(4);
    EXPECT_EQ(c.u(24), 128u);
    const size_t len = c.u(32);
    c.u(4);
    const size_t end = c.bit / 8 + len;
    for (int axis = 0; axis < 3; ++axis) {
      const size_t start = c.bit / 8;
      ASSERT_EQ(c.u(6), 5u) << "unit " << u << " axis " << axis;
      const size_t plen = c.u(17);
      c.u(1);
      EXPECT_EQ(c.u(1), u == 0 ? 0u : 1u);  // AU type
      EXPECT_EQ(c.u(8), 1u);                // perception id
      EXPECT_EQ(c.u(16), uint64_t(axis));   // channel id
      EXPECT_EQ(c.u(8), uint64_t(axis));    // band id
      EXPECT_EQ(c.u(16), 1u);               // effects
      c.u(16);                              // effect id
      EXPECT_EQ(c.u(2), 0u);                // Basis
      const uint64_t pos = c.u(25);         // effect position - unit time (signed)
      EXPECT_EQ(pos, u == 0 ? 0u : (uint64_t(1) << 25) - 128);
      EXPECT_EQ(c.u(1), 0u);  // no semantic
      const uint64_t n = c.u(16);
      EXPECT_EQ(n, u == 0 ? 4u : 2u);
      for (uint64_t k = 0; k < n; ++k) {
        const size_t i = size_t(u * 4) + size_t(k);
        const uint64_t code = c.u(8);
        EXPECT_EQ(code,
                  uint64_t(std::lround((track[i].force_n[size_t(axis)] / 4.0 + 1.0) * 127.5)));
        EXPECT_EQ(c.u(16), uint64_t(i * 40));  // relative to the effect
      }
      c.bit = (start + 3 + plen) * 8;
    }
    EXPECT_EQ(c.bit / 8, end);
  }
  EXPECT_EQ(c.bit / 8, bytes.size());
  // Truncated or with a unit length past the end: refused with the byte
  // offset, never a crash.
  Experience back;
  for (size_t n = 0; n < bytes.size(); n += 3)
    EXPECT_FALSE(read_hmpg(bytes.substr(0, n), &back, &err));
  std::string bad = bytes;
  bad[5] = char(0x7F);  // initialization unit length ~2^31
  EXPECT_FALSE(read_hmpg(bad, &back, &err));
  EXPECT_NE(err.find("byte 0: unit length"), std::string::npos) << err;
  bad = bytes;
  bad[9] = char(0xFC);  // first packet: type 63
  EXPECT_FALSE(read_hmpg(bad, &back, &err));
  EXPECT_NE(err.find("byte 9: packet type 63"), std::string::npos) << err;
}

TEST(Hjif, TrackLongerThan70sSplitsEffectsAndFitsSixteenBits) {
  const std::vector<Sample> track = make_track(150000);  // 2.5 min
  const Experience e = from_track(track, options());
  const auto &effs = e.perceptions[0].channels[0].bands[0].effects;
  ASSERT_GE(effs.size(), 3u);
  for (const Effect &f : effs) EXPECT_LE(f.keyframes.back().relative_position, 0xFFFF);
  std::string bytes, err;
  ASSERT_TRUE(write_hmpg(e, &bytes, &err)) << err;
  Experience back;
  ASSERT_TRUE(read_hmpg(bytes, &back, &err)) << err;
  Playback pb;
  ASSERT_TRUE(to_playback(back, &pb, &err)) << err;
  EXPECT_EQ(pb.duration_ms(), 150000);
  expect_same_force(track, pb, 1.0);
  // An effect written by hand with 150 s of relative positions does not fit
  // the 16-bit keyframe positions of the binary format: refused, naming it.
  Experience one = e;
  for (Perception &p : one.perceptions)
    for (Channel &c : p.channels) {
      Effect merged;
      for (const Effect &f : c.bands[0].effects)
        for (const Keyframe &k : f.keyframes)
          merged.keyframes.push_back({f.position + k.relative_position, k.amplitude});
      c.bands[0].effects = {merged};
    }
  EXPECT_FALSE(write_hmpg(one, &bytes, &err));
  EXPECT_NE(err.find("/effects/0/keyframes/"), std::string::npos) << err;
  EXPECT_NE(err.find("relative_position: beyond the 16 bits"), std::string::npos) << err;
}

TEST(Hjif, SameMillisecondKeepsTheLastAndStaysStrictlyIncreasing) {
  std::vector<Sample> s(3);
  s[0].t_ms = 0;
  s[1].t_ms = 5;
  s[1].force_n[0] = 1.0;
  s[2].t_ms = 5;
  s[2].force_n[0] = 2.0;
  const Experience e = from_track(s, TrackOptions{});
  const auto &k = e.perceptions[0].channels[0].bands[0].effects[0].keyframes;
  ASSERT_EQ(k.size(), 2u);
  EXPECT_DOUBLE_EQ(k[1].amplitude, 1.0);  // 2 N clamped to the 1 N full scale
  EXPECT_TRUE(validate(e).empty());
}

TEST(Hjif, InterpolationPerCurveType) {
  AxisCurve c;
  c.t_ms = {0, 100, 200};
  c.value = {0.0, 1.0, 0.0};
  c.curve = CurveType::Linear;
  EXPECT_DOUBLE_EQ(c.at(50), 0.5);
  EXPECT_DOUBLE_EQ(c.at(-10), 0.0);
  EXPECT_DOUBLE_EQ(c.at(300), 0.0);
  c.curve = CurveType::Unknown;
  EXPECT_DOUBLE_EQ(c.at(150), 1.0);
  c.curve = CurveType::Cubic;
  EXPECT_DOUBLE_EQ(c.at(100), 1.0);
  EXPECT_GT(c.at(50), 0.5);  // the cubic bulges toward the peak
  EXPECT_LT(c.at(50), 1.0);
}

TEST(Hjif, MalformedFilesNameTheFieldAndPath) {
  const std::string good = write_hjif(from_track(make_track(400), options()));
  nlohmann::json j = nlohmann::json::parse(good);
  auto with = [&](auto edit) {
    nlohmann::json k = j;
    edit(k);
    return expect_refused(k.dump());
  };
  std::string err = with([](nlohmann::json &k) { k.erase("timescale"); });
  EXPECT_EQ(err, "/timescale: missing (required)");
  err = with([](nlohmann::json &k) { k["timescale"] = 0; });
  EXPECT_NE(err.find("/timescale: 0 is out of range"), std::string::npos) << err;
  err = with([](nlohmann::json &k) { k.erase("syncs"); });
  EXPECT_EQ(err, "/syncs: missing (required)");
  err = with([](nlohmann::json &k) { k["perceptions"][0]["channels"][1].erase("body_part_mask"); });
  EXPECT_EQ(err, "/perceptions/0/channels/1/body_part_mask: missing (required)");
  err = with([](nlohmann::json &k) {
    k["perceptions"][0]["channels"][2]["bands"][0]["effects"][0]["keyframes"][3]
     ["amplitude_modulation"] = 1.5;
  });
  EXPECT_EQ(err,
            "/perceptions/0/channels/2/bands/0/effects/0/keyframes/3/amplitude_modulation: is out "
            "of range [-1, 1]");
  err = with([](nlohmann::json &k) {
    k["perceptions"][1]["channels"][0]["bands"][0]["effects"][0]["keyframes"][2]
     ["relative_position"] = 40;
  });
  EXPECT_NE(err.find("/perceptions/1/channels/0/bands/0/effects/0/keyframes/2/relative_position: "
                     "keyframes must be strictly increasing"),
            std::string::npos)
      << err;
  err = with([](nlohmann::json &k) {
    k["perceptions"][0]["channels"][0]["bands"][0]["upper_frequency_limit"] = 12.5;
  });
  EXPECT_NE(err.find("/perceptions/0/channels/0/bands/0/upper_frequency_limit: must be an integer"),
            std::string::npos)
      << err;
  err = with([](nlohmann::json &k) { k["perceptions"][0]["channels"][0]["direction"]["X"] = 300; });
  EXPECT_NE(err.find("/perceptions/0/channels/0/direction/X: 300 is out of range [-128, 127]"),
            std::string::npos)
      << err;
  err = with([](nlohmann::json &k) {
    k["perceptions"][0]["channels"][0]["bands"][0]["curve_type"] = "Wobbly";
  });
  EXPECT_NE(err.find("/perceptions/0/channels/0/bands/0/curve_type"), std::string::npos) << err;
  err = with([](nlohmann::json &k) { k["perceptions"][0]["channels"][1]["direction"]["Y"] = 1; });
  EXPECT_NE(err.find("/perceptions/0/channels/1/direction: must be a unit vector"),
            std::string::npos)
      << err;
  err = with([](nlohmann::json &k) { k["perceptions"] = 3; });
  EXPECT_EQ(err, "/perceptions: must be an array");
  err = with(
      [](nlohmann::json &k) { k["perceptions"][0]["channels"][0]["reference_device_id"] = 7; });
  EXPECT_NE(err.find("/perceptions/0/channels/0/reference_device_id: no reference device 7"),
            std::string::npos)
      << err;
  err = with([](nlohmann::json &k) {
    k["perceptions"][0]["channels"][1]["bands"][0]["effects"][0]["keyframes"][4].erase(
        "amplitude_modulation");
  });
  EXPECT_EQ(err,
            "/perceptions/0/channels/1/bands/0/effects/0/keyframes/4/amplitude_modulation: "
            "missing (required)");
  err = with([](nlohmann::json &k) {
    k["perceptions"][0]["channels"][0]["bands"][0]["effects"][0]["keyframes"][2]
     ["relative_position"] = 80.5;
  });
  EXPECT_EQ(err,
            "/perceptions/0/channels/0/bands/0/effects/0/keyframes/2/relative_position: must be "
            "an integer in [0, 2147483647]");
  err = with([](nlohmann::json &k) {
    k["perceptions"][1]["channels"][2]["bands"][0]["effects"][0]["keyframes"][1] = 7;
  });
  EXPECT_EQ(err, "/perceptions/1/channels/2/bands/0/effects/0/keyframes/1: must be an object");
  err = with([](nlohmann::json &k) {
    k["perceptions"][0]["channels"][0]["bands"][0]["effects"][0]["keyframes"][0]
     ["amplitude_modulation"] = "loud";
  });
  EXPECT_EQ(err,
            "/perceptions/0/channels/0/bands/0/effects/0/keyframes/0/amplitude_modulation: must "
            "be a number in [-1, 1]");
  err = with([](nlohmann::json &k) { k["perceptions"][0]["channels"][0]["gain"] = "x"; });
  EXPECT_NE(err.find("/perceptions/0/channels/0/gain: must be a number"), std::string::npos) << err;
  EXPECT_EQ(expect_refused("{\"version\": "), "/: is not valid JSON");
  EXPECT_EQ(expect_refused("[1, 2]"), "/: must be an object");
  // Deep nesting is refused before parsing: no stack overflow, no hang.
  EXPECT_NE(
      expect_refused(std::string(100000, '[') + std::string(100000, ']')).find("deeper than 32"),
      std::string::npos);
}

TEST(Hjif, PlaybackRefusesWhatItCannotPlay) {
  Experience e = from_track(make_track(400), options());
  e.perceptions[0].channels[0].direction = {{90, 90, 0}};
  Playback pb;
  std::string err;
  EXPECT_FALSE(to_playback(e, &pb, &err));
  EXPECT_EQ(err, "/perceptions/0/channels/0/direction: must be along one device axis (X, Y or Z)");
  e.perceptions.clear();
  EXPECT_FALSE(to_playback(e, &pb, &err));
  EXPECT_NE(err.find("Force"), std::string::npos);
}

TEST(Hjif, FilesByExtension) {
  const std::vector<Sample> track = make_track(1000);
  const Experience e = from_track(track, options());
  const std::string dir = ::testing::TempDir();
  std::string err;
  for (const char *name : {"t.hjif", "t.HMPG"}) {
    const std::string path = dir + "/" + name;
    ASSERT_TRUE(write_file(path, e, &err)) << err;
    Experience back;
    ASSERT_TRUE(read_file(path, &back, &err)) << err;
    Playback pb;
    ASSERT_TRUE(to_playback(back, &pb, &err)) << err;
    expect_same_force(track, pb, 1.0);
    std::remove(path.c_str());
  }
  EXPECT_FALSE(write_file(dir + "/t.csv", e, &err));
  EXPECT_NE(err.find(".hjif"), std::string::npos);
  EXPECT_FALSE(write_file("/nonexistent-dir/t.hjif", e, &err));
  EXPECT_NE(err.find("cannot be written"), std::string::npos);
  Experience back;
  EXPECT_FALSE(read_file(dir + "/missing.hjif", &back, &err));
  EXPECT_NE(err.find("cannot be opened"), std::string::npos);
}
