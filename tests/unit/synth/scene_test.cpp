// Tests of the synthetic scene generator: the ground truth must be exact,
// because every accuracy figure of the project is measured against it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/video.hpp>

#include "synth/scene.h"
#include "synth/truth_csv.h"

using namespace haptic::synth;

namespace {

cv::Mat gray(const SceneRenderer &r, int index) {
  cv::Mat m;
  r.render_gray(index, m);
  return m;
}

// Sub-pixel shift d of b relative to a (b(x + d) ≈ a(x)), by ECC image
// alignment (cv::phaseCorrelate's sub-pixel peak is biased by up to 0.3 px on
// these textures, too coarse to check anything). ECC agrees with the truth to
// about 0.015 px here; its own interpolation is the limit.
cv::Point2d shift_between(const cv::Mat &a8, const cv::Mat &b8) {
  cv::Mat warp = cv::Mat::eye(2, 3, CV_32F);
  cv::findTransformECC(a8, b8, warp, cv::MOTION_TRANSLATION,
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6),
                       cv::noArray(), 5);
  return {warp.at<float>(0, 2), warp.at<float>(1, 2)};
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct LkError {
  int n = 0;
  double median_abs_px = 1e9;            // median |measured − true| displacement
  cv::Vec2d median_signed_px{1e9, 1e9};  // bias per axis
};

// Tracks Shi-Tomasi corners of frame i-1 into frame i with pyramidal LK and
// compares each measured displacement with the truth (velocity_at at the
// tracked position, over one frame).
LkError lk_error(const SceneRenderer &r, int i) {
  const cv::Mat a = gray(r, i - 1), b = gray(r, i);
  std::vector<cv::Point2f> p0, p1;
  cv::goodFeaturesToTrack(a, p0, 400, 0.01, 8);
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(
      a, b, p0, p1, status, err, cv::Size(21, 21), 3,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-4));
  const double fps = r.params().fps;
  std::vector<double> e, ex, ey;
  for (size_t k = 0; k < p0.size(); ++k) {
    if (!status[k]) continue;
    const cv::Point2d q(p1[k]);
    if (q.x < 12 || q.y < 12 || q.x > a.cols - 12 || q.y > a.rows - 12) continue;
    const cv::Vec2d v = r.velocity_at(q, i);
    const cv::Point2d d = q - cv::Point2d(p0[k]);
    e.push_back(std::hypot(d.x - v[0] / fps, d.y - v[1] / fps));
    ex.push_back(d.x - v[0] / fps);
    ey.push_back(d.y - v[1] / fps);
  }
  LkError out;
  out.n = static_cast<int>(e.size());
  if (!e.empty()) {
    out.median_abs_px = median(e);
    out.median_signed_px = {median(ex), median(ey)};
  }
  return out;
}

}  // namespace

TEST(SceneRenderer, SameParamsRenderSameFramesAndSeedChangesThem) {
  SceneParams p = default_objects_scene(320, 240);
  p.noise_sigma = 3.0;
  const SceneRenderer a(p), b(p);
  for (int i : {0, 5, 17}) {
    EXPECT_EQ(cv::norm(gray(a, i), gray(b, i), cv::NORM_INF), 0.0) << "frame " << i;
  }
  // Rendering out of order gives the same frame: no hidden state between frames.
  const cv::Mat f5 = gray(a, 5);
  (void)gray(a, 40);
  EXPECT_EQ(cv::norm(f5, gray(a, 5), cv::NORM_INF), 0.0);
  p.seed = 2;
  const SceneRenderer c(p);
  EXPECT_GT(cv::norm(gray(a, 3), gray(c, 3), cv::NORM_L1), 0.0);
}

TEST(SceneRenderer, OutputFormats) {
  const SceneRenderer r(default_scene(SceneKind::Pan, 200, 100));
  cv::Mat g, bgr;
  r.render_gray(0, g);
  r.render_bgr(0, bgr);
  EXPECT_EQ(g.type(), CV_8UC1);
  EXPECT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(g.size(), cv::Size(200, 100));
  EXPECT_EQ(bgr.size(), cv::Size(200, 100));
  // Reusing an output Mat of the right shape keeps its buffer.
  const uchar *data = g.data;
  r.render_gray(1, g);
  EXPECT_EQ(g.data, data);
}

TEST(SceneRenderer, PanFrameIsPreviousFrameShiftedByVelocityOverFps) {
  for (const cv::Vec2d &v :
       {cv::Vec2d(120.0, -40.0), cv::Vec2d(7.5, 3.0), cv::Vec2d(-333.0, 95.0)}) {
    SceneParams p = default_scene(SceneKind::Pan, 320, 240);
    p.pan_velocity_px_s = v;
    const SceneRenderer r(p);
    for (int i : {1, 10, 31}) {
      const cv::Point2d d = shift_between(gray(r, i - 1), gray(r, i));
      EXPECT_NEAR(d.x, v[0] / p.fps, 0.03) << "v=" << v << " frame " << i;
      EXPECT_NEAR(d.y, v[1] / p.fps, 0.03) << "v=" << v << " frame " << i;
      const FrameTruth t = r.truth(i);
      ASSERT_EQ(t.objects.size(), 1u);
      EXPECT_EQ(t.objects[0].id, 0);
      EXPECT_NEAR(t.objects[0].velocity_px_s[0], v[0], 1e-9);
      EXPECT_NEAR(t.objects[0].velocity_px_s[1], v[1], 1e-9);
    }
  }
}

TEST(SceneRenderer, ObjectsMoveByTheirVelocityOverStaticBackground) {
  const SceneParams p = default_objects_scene(640, 480);
  const SceneRenderer r(p);
  for (int i : {1, 30, 60}) {
    const FrameTruth t = r.truth(i), t_prev = r.truth(i - 1);
    ASSERT_EQ(t.objects.size(), 3u);
    EXPECT_EQ(cv::norm(t.objects[0].velocity_px_s), 0.0);
    const cv::Mat a = gray(r, i - 1), b = gray(r, i);
    for (int k = 1; k <= 2; ++k) {
      const ObjectTruth &o = t.objects[k];
      EXPECT_EQ(o.id, k);
      EXPECT_NEAR(o.velocity_px_s[0], p.objects[k - 1].velocity_px_s[0], 1e-6);
      EXPECT_NEAR(o.velocity_px_s[1], p.objects[k - 1].velocity_px_s[1], 1e-6);
      EXPECT_NEAR(o.box_px.x - t_prev.objects[k].box_px.x, o.velocity_px_s[0] / p.fps, 1e-9);
      // A window inside the object in both frames sees only the object.
      const cv::Rect2d inner = o.box_px & t_prev.objects[k].box_px;
      const cv::Rect win(cv::Point(int(inner.x) + 8, int(inner.y) + 8),
                         cv::Size(int(inner.width) - 16, int(inner.height) - 16));
      const cv::Point2d d = shift_between(a(win), b(win));
      EXPECT_NEAR(d.x, o.velocity_px_s[0] / p.fps, 0.03) << "object " << k << " frame " << i;
      EXPECT_NEAR(d.y, o.velocity_px_s[1] / p.fps, 0.03) << "object " << k << " frame " << i;
    }
    // Background away from both objects does not move.
    const cv::Rect bg(0, int(0.45 * 480), 60, 40);
    EXPECT_EQ(cv::norm(a(bg), b(bg), cv::NORM_INF), 0.0);
  }
}

TEST(SceneRenderer, ObjectsBounceOffTheFrameEdges) {
  SceneParams p;
  p.kind = SceneKind::Objects;
  p.width_px = 200;
  p.height_px = 100;
  p.objects.push_back({{150, 10}, {40, 30}, {300.0, 0.0}});  // reaches x = 160 within a frame
  const SceneRenderer r(p);
  for (int i = 0; i < 60; ++i) {
    const cv::Rect2d b = r.truth(i).objects[1].box_px;
    EXPECT_GE(b.x, 0.0);
    EXPECT_LE(b.br().x, 200.0 + 1e-9);
  }
  EXPECT_LT(r.truth(3).objects[1].velocity_px_s[0], 0.0);  // on its way back
}

TEST(SceneRenderer, TruthVelocityMatchesLucasKanadeOnEveryKind) {
  for (SceneKind kind : {SceneKind::Pan, SceneKind::Rotate, SceneKind::Zoom, SceneKind::Objects}) {
    const SceneRenderer r(default_scene(kind, 640, 480));
    for (int i : {5, 20}) {
      const LkError e = lk_error(r, i);
      EXPECT_GT(e.n, 300) << scene_kind_name(kind);
      // No bias: sub-pixel rendering moves the image by the nominal amount.
      EXPECT_LT(std::abs(e.median_signed_px[0]), 0.02) << scene_kind_name(kind);
      EXPECT_LT(std::abs(e.median_signed_px[1]), 0.02) << scene_kind_name(kind);
      // LK's translational window does not model rotation (0.017 rad a frame
      // here), hence the looser bound there.
      EXPECT_LT(e.median_abs_px, kind == SceneKind::Rotate ? 0.1 : 0.03) << scene_kind_name(kind);
    }
  }
}

TEST(SceneRenderer, TextureIsRichInShiTomasiCornersEverywhere) {
  const SceneRenderer r(default_scene(SceneKind::Pan, 640, 480));
  const cv::Mat f = gray(r, 0);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(f, corners, 500, 0.01, 7);
  EXPECT_GE(corners.size(), 450u);
  // Every cell of a 4×4 grid holds corners: no bald patches.
  int cells[4][4] = {};
  for (const auto &c : corners)
    ++cells[std::min(3, int(c.y * 4 / 480))][std::min(3, int(c.x * 4 / 640))];
  for (auto &row : cells)
    for (int n : row) EXPECT_GE(n, 8);
  // Also at a coarse scale (a small, blurred image).
  cv::Mat small;
  cv::resize(f, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  cv::goodFeaturesToTrack(small, corners, 100, 0.01, 5);
  EXPECT_GE(corners.size(), 60u);
}

TEST(SceneRenderer, TexturelessIsFlat) {
  for (SceneKind kind : {SceneKind::Pan, SceneKind::Objects}) {
    SceneParams p = default_scene(kind, 160, 120);
    p.textureless = true;
    const SceneRenderer r(p);
    double lo, hi;
    cv::minMaxLoc(gray(r, 7), &lo, &hi);
    EXPECT_EQ(lo, hi);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(gray(r, 7), corners, 100, 0.01, 5);
    EXPECT_TRUE(corners.empty());
  }
}

TEST(SceneRenderer, NoiseHasTheRequestedStandardDeviation) {
  for (double sigma : {1.0, 4.0, 8.0}) {
    SceneParams p = default_scene(SceneKind::Pan, 320, 240);
    p.textureless = true;
    p.noise_sigma = sigma;
    const SceneRenderer r(p);
    cv::Scalar m, sd;
    cv::meanStdDev(gray(r, 3), m, sd);
    EXPECT_NEAR(sd[0], sigma, 0.05 * sigma + 0.1) << sigma;  // +0.1: 8-bit rounding
    EXPECT_NEAR(m[0], 128.0, 0.2);
    // On a texture: noisy minus clean is the noise.
    p.textureless = false;
    SceneParams clean = p;
    clean.noise_sigma = 0.0;
    cv::Mat diff;
    cv::subtract(gray(SceneRenderer(p), 3), gray(SceneRenderer(clean), 3), diff, cv::noArray(),
                 CV_32F);
    cv::meanStdDev(diff, m, sd);
    EXPECT_NEAR(sd[0], sigma, 0.12 * sigma + 0.1) << sigma;  // saturation trims a little
  }
  // Fresh noise each frame.
  SceneParams p = default_scene(SceneKind::Pan, 64, 64);
  p.textureless = true;
  p.noise_sigma = 2.0;
  const SceneRenderer r(p);
  EXPECT_GT(cv::norm(gray(r, 1), gray(r, 2), cv::NORM_L1), 0.0);
}

TEST(SceneRenderer, BlurAndIlluminationDrift) {
  SceneParams p = default_scene(SceneKind::Pan, 320, 240);
  const cv::Mat sharp = gray(SceneRenderer(p), 0);
  p.blur_sigma_px = 2.0;
  const cv::Mat blurred = gray(SceneRenderer(p), 0);
  cv::Mat gs, gb;
  cv::Laplacian(sharp, gs, CV_32F);
  cv::Laplacian(blurred, gb, CV_32F);
  EXPECT_LT(cv::norm(gb), 0.3 * cv::norm(gs));

  SceneParams q = default_scene(SceneKind::Pan, 160, 120);
  q.textureless = true;
  q.illumination_per_s = 15.0;
  const SceneRenderer r(q);
  EXPECT_NEAR(cv::mean(gray(r, 60))[0], 128.0 + 15.0 * 60 / q.fps, 0.51);
}

TEST(SceneRenderer, RotationAndZoomTruth) {
  SceneParams p = default_scene(SceneKind::Rotate, 640, 480);
  const SceneRenderer r(p);
  const cv::Point2d c(319.5, 239.5);
  EXPECT_LT(cv::norm(r.velocity_at(c, 10)), 1e-9);
  // A point right of the centre moves down (positive angle turns +x to +y).
  const cv::Vec2d v = r.velocity_at(c + cv::Point2d(100, 0), 10);
  EXPECT_NEAR(v[1], 100 * p.rotation_rad_s, 0.5);
  EXPECT_NEAR(r.truth(10).objects[0].rotation_rad_s, p.rotation_rad_s, 1e-12);
  // Region mean over a centred box is zero; over a box to the right it points down.
  EXPECT_LT(cv::norm(r.region_velocity(cv::Rect2d(220, 140, 200, 200), 10)), 0.5);
  EXPECT_GT(r.region_velocity(cv::Rect2d(500, 200, 80, 80), 10)[1], 80.0);

  const SceneRenderer z(default_scene(SceneKind::Zoom, 640, 480));
  const cv::Vec2d vz = z.velocity_at(c + cv::Point2d(0, -100), 10);
  EXPECT_NEAR(vz[1], -100 * 0.2, 0.5);  // zooming in: points move away from the centre
  EXPECT_NEAR(vz[0], 0.0, 1e-9);
}

TEST(SceneRenderer, TimestampsFollowFps) {
  SceneParams p;
  p.fps = 30000.0 / 1001.0;
  const SceneRenderer r(p);
  EXPECT_EQ(r.pts_ns(0), 0);
  EXPECT_EQ(r.truth(1).pts_ns, 33366667);
  EXPECT_EQ(r.pts_ns(300), std::llround(300 * 1e9 / p.fps));
  EXPECT_EQ(r.frame_duration_ns(), 33366667);
}

TEST(SceneRenderer, RejectsBadParametersWithAReason) {
  SceneParams p;
  p.fps = 0;
  EXPECT_THROW(SceneRenderer{p}, std::invalid_argument);
  p = default_objects_scene(100, 100);
  p.objects[0].size_px = {200, 10};
  EXPECT_THROW(SceneRenderer{p}, std::invalid_argument);
  p = SceneParams();
  p.noise_sigma = -1;
  try {
    SceneRenderer r(p);
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("noise_sigma"), std::string::npos);
  }
}

TEST(SceneKindNames, ParseAndName) {
  SceneKind k = SceneKind::Pan;
  for (const char *n : {"pan", "objects", "rotate", "zoom", "cube"}) {
    ASSERT_TRUE(parse_scene_kind(n, &k)) << n;
    EXPECT_STREQ(scene_kind_name(k), n);
  }
  EXPECT_FALSE(parse_scene_kind("Pan ", &k));
  EXPECT_FALSE(parse_scene_kind("", &k));
}

TEST(TruthCsv, HeaderAndOneRowPerObject) {
  const SceneRenderer r(default_objects_scene(320, 240));
  std::ostringstream s;
  TruthCsvWriter w(s, SceneKind::Objects);
  w.write_header();
  w.write(r.truth(0));
  w.write(r.truth(1));
  std::istringstream in(s.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,pts_ns,object,vx_px_s,vy_px_s,x_px,y_px,w_px,h_px");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 6);
  EXPECT_NE(s.str().find("\n1,33333333,2,-44.800000,-2.400000,"), std::string::npos) << s.str();
  EXPECT_EQ(TruthCsvWriter::header(SceneKind::Rotate).rfind(",rotation_rad_s,zoom_per_s"),
            TruthCsvWriter::header(SceneKind::Rotate).size() - 26);
}
