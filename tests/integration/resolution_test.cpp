// Resolution-independent feel: the same generated pan at 240, 480 and 960
// lines, and behind a videoscale on either side of the tracker, through the
// real pipeline from a WebM file to spidarsink device=record. gaincontrol
// feeds the laws px/s of its reference-height (480 lines), read from its caps.
//
// usage: integration-resolution HAPTICGEN   (meson passes the built tool)
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hapticgen_main.h"

namespace {

std::string g_hapticgen;
std::string g_dir;

// The pan of a frame h lines tall at (0.25·h, −h/12) px/s: the same scene
// motion at every size ((120, −40) px/s at 480 lines, hapticgen's default).
std::string generate_pan(int h) {
  const int w = h * 4 / 3;
  const std::string path = g_dir + "/pan" + std::to_string(h) + ".webm";
  std::ostringstream cmd;
  cmd << g_hapticgen << " -q --scene pan --frames 30 --size " << w << "x" << h << " --velocity "
      << h / 4 << "," << -h / 12 << " -o " << path;
  EXPECT_EQ(std::system(cmd.str().c_str()), 0) << cmd.str();
  return path;
}

// Median |F| (N) over the frames after the first (which has no motion yet)
// of file ! decodebin ! videoconvert ! chain ! spidarsink device=record.
double median_force(const std::string &file, const std::string &chain) {
  static int n = 0;
  const std::string csv = g_dir + "/force" + std::to_string(n++) + ".csv";
  const std::string desc = "filesrc location=" + file + " ! decodebin ! videoconvert ! " + chain +
                           " ! spidarsink sync=false device=record location=" + csv;
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
  EXPECT_EQ(err, nullptr) << (err ? err->message : "") << "\n" << desc;
  if (err) g_error_free(err);
  if (!pipe) return NAN;
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(
      bus, 120 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  EXPECT_TRUE(msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS) << desc;
  if (msg) gst_message_unref(msg);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pipe);

  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm");
  std::getline(in, line);  // first frame: no motion yet
  std::vector<double> mags;
  while (std::getline(in, line)) {
    double pts, fx, fy;
    char c;
    std::stringstream ss(line);
    if (ss >> pts >> c >> fx >> c >> fy) mags.push_back(std::hypot(fx, fy));
  }
  EXPECT_GE(mags.size(), 25u) << desc;
  if (mags.empty()) return NAN;
  std::nth_element(mags.begin(), mags.begin() + mags.size() / 2, mags.end());
  return mags[mags.size() / 2];
}

double arctan_law(double v, double fmax, double alpha) {
  return 2.0 * fmax / M_PI * std::atan(alpha * v);  // eq. (7)
}

}  // namespace

TEST(Resolution, SamePanFeelsTheSameAt240_480And960Lines) {
  const double truth = arctan_law(std::hypot(120.0, 40.0), 2.0, 0.01);
  const double f480 = median_force(generate_pan(480), "featuretrack ! flowvelocity ! gaincontrol");
  EXPECT_NEAR(f480, truth, 0.01 * truth);  // at 480 lines the factor is 1
  for (int h : {240, 960}) {
    const double f = median_force(generate_pan(h), "featuretrack ! flowvelocity ! gaincontrol");
    EXPECT_NEAR(f, f480, 0.01 * f480) << h << " lines";
  }
}

TEST(Resolution, ReferenceHeightZeroFeelsTheFrameAtHand) {
  // The old behaviour: the law on raw px/s, so the 960-line copy is stronger.
  const char *chain = "featuretrack ! flowvelocity ! gaincontrol reference-height=0";
  const double f240 = median_force(generate_pan(240), chain);
  const double f960 = median_force(generate_pan(960), chain);
  EXPECT_NEAR(f240, arctan_law(std::hypot(60.0, 20.0), 2.0, 0.01), 0.01 * f240);
  EXPECT_NEAR(f960, arctan_law(std::hypot(240.0, 80.0), 2.0, 0.01), 0.01 * f960);
  EXPECT_GT(f960, 1.4 * f240);
}

TEST(Resolution, VideoscaleOnEitherSideOfTheTrackerKeepsTheFeel) {
  const std::string pan = generate_pan(480);
  const double direct = median_force(pan, "featuretrack ! flowvelocity ! gaincontrol");
  // Scaled up before the tracker: the motion is in px/s of 960 lines.
  const double up = median_force(pan,
                                 "videoscale ! video/x-raw,width=1280,height=960 ! featuretrack ! "
                                 "flowvelocity ! gaincontrol");
  EXPECT_NEAR(up, direct, 0.01 * direct);
  // Scaled down between tracker and gaincontrol: videoscale rescales the
  // tracks, and gaincontrol's caps (240 lines) say so.
  const double down = median_force(pan,
                                   "featuretrack ! videoscale ! video/x-raw,width=320,height=240 ! "
                                   "flowvelocity ! gaincontrol");
  EXPECT_NEAR(down, direct, 0.01 * direct);
}

int main(int argc, char **argv) {
  return haptic_test::hapticgen_test_main(argc, argv, "resolution", &g_hapticgen, &g_dir);
}
