// The real 2DOF pipeline, from a generated WebM file to spidarsink
// device=record, checked against the generator's ground truth.
//
// usage: integration-pipeline HAPTICGEN   (meson passes the built tool)
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hapticgen_main.h"
#include "truth_csv.h"

namespace {

std::string g_hapticgen;
std::string g_dir;

struct Row {
  double pts_ns, f[6];
};

std::vector<Row> read_force_csv(const std::string &path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    Row r;
    char c;
    std::stringstream ss(line);
    ss >> r.pts_ns;
    for (double &v : r.f) ss >> c >> v;
    rows.push_back(r);
  }
  return rows;
}

std::string generate(const std::string &name, const std::string &args) {
  const std::string path = g_dir + "/" + name + ".webm";
  const std::string cmd = g_hapticgen + " -q " + args + " -o " + path;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return path;
}

struct RunResult {
  std::vector<Row> rows;
  std::vector<cv::Vec2d> velocities_px_s;  // motion meta seen at the sink, per frame
  bool eos = false;
  std::string error;
};

GstPadProbeReturn grab_motion(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *out = static_cast<std::vector<cv::Vec2d> *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(buf);
  if (m && (m->valid & GST_HAPTIC_DOF_X)) out->push_back({m->linear[0], m->linear[1]});
  return GST_PAD_PROBE_OK;
}

RunResult run(const std::string &file, const std::string &chain, const std::string &csv) {
  RunResult r;
  const std::string desc = "filesrc location=" + file +
                           " ! decodebin ! tee name=t t. ! queue ! fakesink sync=false "
                           "t. ! queue ! " +
                           chain + " ! spidarsink name=s sync=false device=record location=" + csv;
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
  if (!pipe || err) {
    r.error = err ? err->message : "parse failed";
    return r;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, grab_motion, &r.velocities_px_s, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(
      bus, 60 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  if (msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS) r.eos = true;
  if (msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(msg, &e, nullptr);
    r.error = e->message;
    g_error_free(e);
  }
  if (msg) gst_message_unref(msg);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pad);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  r.rows = read_force_csv(csv);
  return r;
}

double arctan_law(double v, double fmax, double alpha) {
  return 2.0 * fmax / M_PI * std::atan(alpha * v);  // eq. (7)
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

TEST(Pipeline2Dof, PanForceMatchesTruthArctanAndLinear) {
  const cv::Vec2d v_truth(-140.0, 60.0);  // px/s, image frame
  const std::string file =
      generate("pan", "--scene pan --frames 60 --size 640x480 --velocity -140,60");
  const double speed = cv::norm(v_truth);
  for (const std::string law : {"arctan", "linear"}) {
    const std::string csv = g_dir + "/pan-" + law + ".csv";
    const RunResult r =
        run(file, "featuretrack ! flowvelocity ! gaincontrol fmax=1.5 method=" + law, csv);
    ASSERT_TRUE(r.eos) << r.error;
    ASSERT_EQ(r.rows.size(), 60u);
    EXPECT_EQ(r.rows[0].f[0], 0.0);  // first frame: nothing to compare with yet
    // Device frame: x right, y up: image (−140, +60) is felt left and down.
    const double mag = law == "arctan" ? arctan_law(speed, 1.5, 0.01) : 1.5;
    std::vector<double> err;
    for (size_t i = 1; i < r.rows.size(); ++i) {
      const double fx = r.rows[i].f[0], fy = r.rows[i].f[1];
      EXPECT_LT(fx, 0.0);
      EXPECT_LT(fy, 0.0);
      EXPECT_LE(std::hypot(fx, fy), 1.5 + 1e-5);  // CSV keeps 6 decimals
      EXPECT_EQ(r.rows[i].f[3], 0.0);             // 2DOF: no torque
      err.push_back(std::hypot(fx - mag * v_truth[0] / speed, fy + mag * v_truth[1] / speed) / mag);
    }
    const double median = percentile(err, 0.5), p95 = percentile(err, 0.95);
    std::printf("pan %s: force error median %.4f p95 %.4f (relative)\n", law.c_str(), median, p95);
    EXPECT_LT(median, 0.01);
    EXPECT_LT(p95, law == "linear" ? 0.03 : 0.02);

    std::vector<double> verr;
    for (size_t i = 1; i < r.velocities_px_s.size(); ++i)
      verr.push_back(cv::norm(r.velocities_px_s[i] - v_truth) / speed);
    ASSERT_GE(verr.size(), 55u);
    std::printf("pan velocity error: median %.4f p95 %.4f (relative to %.1f px/s)\n",
                percentile(verr, 0.5), percentile(verr, 0.95), speed);
    EXPECT_LT(percentile(verr, 0.5), 0.01);
  }
}

// videoscale between the tracker and the velocity: the tracks are rescaled,
// so the velocity is in px/s of the scaled image.
TEST(Pipeline2Dof, MetadataSurvivesVideoscaleInThePipeline) {
  const std::string file = generate("pan-small", "--scene pan --frames 20 --velocity 100,0");
  const RunResult r = run(file,
                          "featuretrack ! videoscale ! video/x-raw,width=320,height=240 ! "
                          "flowvelocity ! gaincontrol",
                          g_dir + "/scaled.csv");
  ASSERT_TRUE(r.eos) << r.error;
  ASSERT_GE(r.velocities_px_s.size(), 15u);
  EXPECT_NEAR(r.velocities_px_s.back()[0], 50.0, 1.0);
  // gaincontrol's caps say 240 lines: 50 px/s there is 100 px/s of its
  // 480-line reference height (the reference-height property).
  EXPECT_NEAR(r.rows.back().f[0], arctan_law(50.0 * 480 / 240, 2.0, 0.01), 0.02);
}

TEST(Pipeline2Dof, NoMotionGivesZeroForceNeverNaN) {
  const std::string file = generate("still", "--scene pan --frames 15 --velocity 0,0");
  for (const std::string law : {"linear", "arctan"}) {
    const RunResult r =
        run(file, "featuretrack ! flowvelocity ! gaincontrol method=" + law, g_dir + "/still.csv");
    ASSERT_TRUE(r.eos) << r.error;
    for (const Row &row : r.rows)
      for (double v : row.f) EXPECT_EQ(v, 0.0);
  }
}

TEST(Pipeline2Dof, TexturelessWarnsOnceAndGivesZeroForce) {
  const std::string file = generate("flat", "--scene pan --frames 20 --textureless");
  const std::string desc = "filesrc location=" + file +
                           " ! decodebin ! featuretrack ! flowvelocity ! gaincontrol ! spidarsink "
                           "sync=false device=record location=" +
                           g_dir + "/flat.csv";
  GstElement *pipe = gst_parse_launch(desc.c_str(), nullptr);
  ASSERT_NE(pipe, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  int warnings = 0;
  bool eos = false;
  while (
      GstMessage *msg = gst_bus_timed_pop_filtered(
          bus, 30 * GST_SECOND,
          static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING))) {
    const GstMessageType type = GST_MESSAGE_TYPE(msg);
    if (type == GST_MESSAGE_WARNING) {
      GError *w = nullptr;
      gst_message_parse_warning(msg, &w, nullptr);
      EXPECT_NE(std::string(w->message).find("textureless"), std::string::npos) << w->message;
      g_error_free(w);
      ++warnings;
    }
    eos = type == GST_MESSAGE_EOS;
    gst_message_unref(msg);
    if (type != GST_MESSAGE_WARNING) break;
  }
  EXPECT_TRUE(eos);
  EXPECT_EQ(warnings, 1);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pipe);
  for (const Row &row : read_force_csv(g_dir + "/flat.csv"))
    for (double v : row.f) EXPECT_EQ(v, 0.0);
}

// 6DOF: translation felt as force, rotation as torque, in the device frame
// (camera (x, y, z) → device (x, −y, −z)), against the cube's truth.
TEST(Pipeline6Dof, CubeForceAndTorqueFollowTheTruePose) {
  const std::string model = g_dir + "/cube.yml";
  const std::string file = generate("cube", "--scene cube --frames 45 --model " + model);
  // Generator defaults: v = (0.03, −0.015, 0.02) m/s, ω = (0.1, 0.2, 0.1) rad/s, camera frame.
  const cv::Vec3d v_dev(0.03, 0.015, -0.02), w_dev(0.1, -0.2, -0.1);
  for (const std::string method : {"posit", "sqpnp"}) {
    const RunResult r =
        run(file,
            "featuretrack model-file=" + model + " ! posit-pose model-file=" + model +
                " method=" + method + " ! gaincontrol",
            g_dir + "/cube-" + method + ".csv");
    ASSERT_TRUE(r.eos) << r.error;
    ASSERT_EQ(r.rows.size(), 45u);
    std::vector<double> force_deg, torque_deg;
    for (size_t i = 2; i < r.rows.size(); ++i) {
      const cv::Vec3d f(r.rows[i].f[0], r.rows[i].f[1], r.rows[i].f[2]);
      const cv::Vec3d t(r.rows[i].f[3], r.rows[i].f[4], r.rows[i].f[5]);
      ASSERT_GT(cv::norm(f), 0.0) << "frame " << i;
      EXPECT_LE(cv::norm(f), 2.0 + 1e-5);
      EXPECT_LE(cv::norm(t), 0.05 + 1e-5);
      force_deg.push_back(
          std::acos(std::clamp(f.dot(v_dev) / cv::norm(f) / cv::norm(v_dev), -1.0, 1.0)) * 180 /
          M_PI);
      if (cv::norm(t) > 0)
        torque_deg.push_back(
            std::acos(std::clamp(t.dot(w_dev) / cv::norm(t) / cv::norm(w_dev), -1.0, 1.0)) * 180 /
            M_PI);
    }
    std::printf(
        "cube %s: force direction error median %.1f° p95 %.1f°, torque median %.1f° "
        "p95 %.1f°\n",
        method.c_str(), percentile(force_deg, 0.5), percentile(force_deg, 0.95),
        percentile(torque_deg, 0.5), percentile(torque_deg, 0.95));
    EXPECT_LT(percentile(force_deg, 0.5), 5.0);
    EXPECT_LT(percentile(torque_deg, 0.5), 8.0);
  }
}

// The columns `names` of a hapticgen truth CSV, one vector per row.
std::vector<std::vector<double>> read_truth_columns(const std::string &path,
                                                    const std::vector<std::string> &names) {
  std::vector<std::string> missing;
  auto rows = haptic_test::read_truth_columns(path, names, &missing);
  for (const std::string &n : missing) ADD_FAILURE() << path << " has no column " << n;
  return rows;
}

// hapticgen --scene box: a box textured like a real object, swaying like a
// hand-held one, its model file taken from frame 0 as a user makes one. The
// 6DOF chain with posit-pose's defaults (outlier gate, re-anchoring, the velocity fit) turns
// it: the torque's direction follows the true angular velocity (camera
// (x, y, z) → device (x, −y, −z)) frame by frame.
TEST(Pipeline6Dof, TexturedBoxTorqueFollowsTheTrueRotation) {
  const std::string model = g_dir + "/box.yml";
  const std::string truth = g_dir + "/box-truth.csv";
  const std::string file =
      generate("box", "--scene box --frames 75 --fps 25 --model " + model + " --truth " + truth);
  const RunResult r = run(
      file,
      "featuretrack model-file=" + model + " ! posit-pose model-file=" + model + " ! gaincontrol",
      g_dir + "/box.csv");
  ASSERT_TRUE(r.eos) << r.error;
  ASSERT_EQ(r.rows.size(), 75u);
  const auto w = read_truth_columns(truth, {"wx_rad_s", "wy_rad_s", "wz_rad_s"});
  ASSERT_EQ(w.size(), 75u);
  std::vector<double> torque_deg;
  for (size_t i = 5; i < r.rows.size(); ++i) {
    const cv::Vec3d t(r.rows[i].f[3], r.rows[i].f[4], r.rows[i].f[5]);
    const cv::Vec3d w_dev(w[i][0], -w[i][1], -w[i][2]);
    ASSERT_GT(cv::norm(t), 0.0) << "frame " << i;
    torque_deg.push_back(
        std::acos(std::clamp(t.dot(w_dev) / cv::norm(t) / cv::norm(w_dev), -1.0, 1.0)) * 180 /
        M_PI);
  }
  std::printf("textured box: torque direction error median %.1f° p95 %.1f°\n",
              percentile(torque_deg, 0.5), percentile(torque_deg, 0.95));
  EXPECT_LT(percentile(torque_deg, 0.5), 12.0);   // measured 4.0°
  EXPECT_LT(percentile(torque_deg, 0.95), 45.0);  // measured 17.5°
}

int main(int argc, char **argv) {
  return haptic_test::hapticgen_test_main(argc, argv, "integration", &g_hapticgen, &g_dir);
}
