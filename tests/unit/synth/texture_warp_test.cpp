// Tests of the photograph warper (src/synth/texture_warp.h): the frames must
// move exactly as the truth says, on a "photograph" made here with OpenCV's
// drawing functions (the tests may not depend on files outside the repository):
// a smooth gradient sky, flat walls, windows, discs, text and sensor-like
// grain, so that it has the flat areas and soft edges a real photograph has.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "synth/scene.h"
#include "synth/texture_warp.h"

using namespace haptic::synth;

namespace {

cv::Mat drawn_photo(cv::Size size = {480, 360}) {
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    img.row(y).setTo(cv::Scalar(200 - y / 4, 170 - y / 5, 120 + y / 6));
  cv::RNG rng(42);
  for (int i = 0; i < 14; ++i) {
    const cv::Point a(rng.uniform(0, size.width), rng.uniform(size.height / 3, size.height));
    const cv::Point b = a + cv::Point(rng.uniform(30, 120), rng.uniform(30, 140));
    const cv::Scalar wall(rng.uniform(40, 220), rng.uniform(40, 220), rng.uniform(40, 220));
    cv::rectangle(img, a, b, wall, cv::FILLED, cv::LINE_AA);
    for (int wy = a.y + 8; wy + 10 < b.y; wy += 22)
      for (int wx = a.x + 6; wx + 8 < b.x; wx += 18)
        cv::rectangle(img, {wx, wy}, {wx + 8, wy + 10}, wall * 0.4, cv::FILLED, cv::LINE_AA);
  }
  for (int i = 0; i < 10; ++i)
    cv::circle(img, {rng.uniform(0, size.width), rng.uniform(0, size.height)}, rng.uniform(6, 30),
               cv::Scalar::all(rng.uniform(0, 255)), cv::FILLED, cv::LINE_AA);
  cv::putText(img, "gst-haptic 2026", {20, size.height / 4}, cv::FONT_HERSHEY_SIMPLEX, 1.3,
              cv::Scalar(20, 20, 20), 3, cv::LINE_AA);
  cv::GaussianBlur(img, img, cv::Size(), 1.2);  // a lens
  cv::Mat grain(img.size(), CV_8UC3);
  rng.fill(grain, cv::RNG::NORMAL, 0, 3);
  img += grain;
  return img;
}

TextureWarpParams warp(SceneKind kind, int w = 320, int h = 240) {
  TextureWarpParams p;
  p.scene = default_scene(kind, w, h);
  return p;
}

cv::Mat gray(const TextureWarpRenderer &r, int i) {
  cv::Mat m;
  r.render_gray(i, m);
  return m;
}

// Sub-pixel shift of b relative to a by ECC alignment (as scene_test does),
// started from phase correlation's estimate: ECC alone does not converge over
// 10 px on a photograph's flat areas.
cv::Point2d shift_between(const cv::Mat &a8, const cv::Mat &b8) {
  cv::Mat a32, b32;
  a8.convertTo(a32, CV_32F);
  b8.convertTo(b32, CV_32F);
  const cv::Point2d guess = cv::phaseCorrelate(a32, b32);
  cv::Mat warp = cv::Mat::eye(2, 3, CV_32F);
  warp.at<float>(0, 2) = static_cast<float>(guess.x);
  warp.at<float>(1, 2) = static_cast<float>(guess.y);
  cv::findTransformECC(a8, b8, warp, cv::MOTION_TRANSLATION,
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6),
                       cv::noArray(), 5);
  return {warp.at<float>(0, 2), warp.at<float>(1, 2)};
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Median |LK displacement − truth| over Shi-Tomasi corners of frame i-1.
double lk_median_error_px(const TextureWarpRenderer &r, int i, int *n_out) {
  const cv::Mat a = gray(r, i - 1), b = gray(r, i);
  std::vector<cv::Point2f> p0, p1;
  cv::goodFeaturesToTrack(a, p0, 300, 0.01, 8);
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(
      a, b, p0, p1, status, err, cv::Size(21, 21), 3,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-4));
  const double fps = r.params().scene.fps;
  std::vector<double> e;
  for (size_t k = 0; k < p0.size(); ++k) {
    if (!status[k]) continue;
    const cv::Point2d q(p1[k]);
    if (q.x < 12 || q.y < 12 || q.x > a.cols - 12 || q.y > a.rows - 12) continue;
    const cv::Vec2d v = r.velocity_at(q, i);
    const cv::Point2d d = q - cv::Point2d(p0[k]);
    e.push_back(std::hypot(d.x - v[0] / fps, d.y - v[1] / fps));
  }
  *n_out = static_cast<int>(e.size());
  return e.empty() ? 1e9 : median(e);
}

// Mean squared horizontal gradient: how sharp a frame is.
double sharpness(const cv::Mat &g8) {
  cv::Mat dx;
  cv::Sobel(g8, dx, CV_32F, 1, 0);
  return cv::mean(dx.mul(dx))[0];
}

}  // namespace

TEST(TextureWarp, PanMovesThePhotographByVelocityOverFps) {
  for (const cv::Vec2d &v : {cv::Vec2d(120.0, -40.0), cv::Vec2d(-333.0, 95.0)}) {
    TextureWarpParams p = warp(SceneKind::Pan);
    p.scene.pan_velocity_px_s = v;
    const TextureWarpRenderer r(drawn_photo(), p);
    // Frame 60 at 333 px/s is 666 px from the start: the frame is past the
    // photograph's edge, in its mirror image, which moves with it.
    for (int i : {1, 30, 60}) {
      const cv::Point2d d = shift_between(gray(r, i - 1), gray(r, i));
      EXPECT_NEAR(d.x, v[0] / p.scene.fps, 0.03) << "v=" << v << " frame " << i;
      EXPECT_NEAR(d.y, v[1] / p.scene.fps, 0.03) << "v=" << v << " frame " << i;
    }
  }
}

TEST(TextureWarp, FirstFrameIsThePhotographCentred) {
  // Frame 0 of a pan is the photograph's grey centre crop, band-limited.
  const cv::Mat photo = drawn_photo();
  const TextureWarpRenderer r(photo, warp(SceneKind::Pan));
  cv::Mat g;
  cv::cvtColor(photo, g, cv::COLOR_BGR2GRAY);
  const cv::Rect crop((480 - 320) / 2, (360 - 240) / 2, 320, 240);
  cv::Mat expect;
  cv::GaussianBlur(g(crop), expect, cv::Size(), 0.8);
  cv::Mat diff;
  cv::absdiff(gray(r, 0)(cv::Rect(8, 8, 304, 224)), expect(cv::Rect(8, 8, 304, 224)), diff);
  EXPECT_LT(cv::mean(diff)[0], 1.5);
}

TEST(TextureWarp, TruthMatchesLucasKanadeOnRotateAndZoom) {
  for (SceneKind kind : {SceneKind::Pan, SceneKind::Rotate, SceneKind::Zoom}) {
    const TextureWarpRenderer r(drawn_photo(), warp(kind, 640, 480));
    for (int i : {5, 20}) {
      int n = 0;
      const double e = lk_median_error_px(r, i, &n);
      EXPECT_GT(n, 60) << scene_kind_name(kind);
      // LK's translational window does not model the rotation (0.017 rad a
      // frame): the looser bound there, as in scene_test.
      EXPECT_LT(e, kind == SceneKind::Rotate ? 0.12 : 0.04) << scene_kind_name(kind) << " " << i;
    }
  }
}

TEST(TextureWarp, TruthIsTheGeneratedScenesTruth) {
  for (SceneKind kind : {SceneKind::Pan, SceneKind::Rotate, SceneKind::Zoom}) {
    const TextureWarpParams p = warp(kind);
    const TextureWarpRenderer r(drawn_photo(), p);
    const SceneRenderer s(p.scene);
    for (int i : {0, 1, 17}) {
      const FrameTruth a = r.truth(i), b = s.truth(i);
      ASSERT_EQ(a.objects.size(), b.objects.size());
      EXPECT_EQ(a.pts_ns, b.pts_ns);
      EXPECT_EQ(a.objects[0].velocity_px_s, b.objects[0].velocity_px_s);
      EXPECT_EQ(a.objects[0].rotation_rad_s, b.objects[0].rotation_rad_s);
      EXPECT_EQ(a.objects[0].zoom_per_s, b.objects[0].zoom_per_s);
    }
  }
}

TEST(TextureWarp, MotionBlurSoftensButKeepsTheDisplacement) {
  TextureWarpParams p = warp(SceneKind::Pan);
  p.scene.pan_velocity_px_s = {300.0, 0.0};  // 10 px a frame
  const TextureWarpRenderer sharp(drawn_photo(), p);
  p.shutter = 0.5;  // 5 px of blur along x
  const TextureWarpRenderer blurred(drawn_photo(), p);
  EXPECT_EQ(sharp.exposure_samples(), 1);
  EXPECT_GE(blurred.exposure_samples(), 11);
  EXPECT_LT(sharpness(gray(blurred, 10)), 0.7 * sharpness(gray(sharp, 10)));
  const cv::Point2d d = shift_between(gray(blurred, 9), gray(blurred, 10));
  EXPECT_NEAR(d.x, 10.0, 0.05);
  EXPECT_NEAR(d.y, 0.0, 0.05);
}

TEST(TextureWarp, ShotNoiseGrowsWithBrightness) {
  // A still photograph of two flat halves, grey 40 and 200; noise var = k·I + σ².
  cv::Mat photo(240, 320, CV_8UC1, cv::Scalar(40));
  photo(cv::Rect(160, 0, 160, 240)).setTo(200);
  TextureWarpParams p = warp(SceneKind::Pan);
  p.scene.pan_velocity_px_s = {0.0, 0.0};
  p.scene.noise_sigma = 1.0;
  p.shot_noise = 0.5;
  const TextureWarpRenderer r(photo, p);
  const cv::Mat a = gray(r, 3), b = gray(r, 4);
  cv::Mat d;
  cv::subtract(a, b, d, cv::noArray(), CV_32F);  // two independent draws: variance doubles
  cv::Scalar m, sd_dark, sd_bright;
  cv::meanStdDev(d(cv::Rect(10, 10, 130, 220)), m, sd_dark);
  cv::meanStdDev(d(cv::Rect(180, 10, 130, 220)), m, sd_bright);
  EXPECT_NEAR(sd_dark[0] * sd_dark[0] / 2.0, 0.5 * 40 + 1.0, 2.5);
  EXPECT_NEAR(sd_bright[0] * sd_bright[0] / 2.0, 0.5 * 200 + 1.0, 10.0);
  // Same index, same frame: reproducible.
  EXPECT_EQ(cv::norm(a, gray(r, 3), cv::NORM_INF), 0.0);
}

TEST(TextureWarp, SmallPhotographIsScaledToCoverTheFrame) {
  const TextureWarpRenderer r(drawn_photo({100, 80}), warp(SceneKind::Pan, 640, 480));
  EXPECT_GE(r.tile_px().width, 2 * 640);
  EXPECT_GE(r.tile_px().height, 2 * 480);
  cv::Mat bgr;
  r.render_bgr(2, bgr);
  EXPECT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.size(), cv::Size(640, 480));
}

TEST(TextureWarp, RejectsBadInputWithAReason) {
  const cv::Mat photo = drawn_photo();
  auto message = [&](const cv::Mat &ph, const TextureWarpParams &p) -> std::string {
    try {
      TextureWarpRenderer r(ph, p);
    } catch (const std::invalid_argument &e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(cv::Mat(), warp(SceneKind::Pan)).find("photograph"), std::string::npos);
  EXPECT_NE(message(cv::Mat(8, 8, CV_8UC1), warp(SceneKind::Pan)).find("16x16"), std::string::npos);
  EXPECT_NE(message(photo, warp(SceneKind::Cube)).find("pan, rotate or zoom"), std::string::npos);
  TextureWarpParams p = warp(SceneKind::Pan);
  p.shutter = 1.5;
  EXPECT_NE(message(photo, p).find("shutter"), std::string::npos);
  p = warp(SceneKind::Pan);
  p.scene.fps = 0.0;
  EXPECT_NE(message(photo, p).find("fps"), std::string::npos);
}
