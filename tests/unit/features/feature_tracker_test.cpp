// Shi-Tomasi + pyramidal LK on synthetic scenes with exact ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>

#include "features/feature_tracker.h"
#include "motion/flow_velocity.h"
#include "features/shi_tomasi.h"
#include "synth/scene.h"

using haptic::FeatureTracker;
using haptic::Track;
using haptic::TrackerParams;
using haptic::TrackStatus;
namespace synth = haptic::synth;

namespace {

std::vector<haptic::MotionSample> samples_of(const std::vector<Track> &tracks) {
  std::vector<haptic::MotionSample> s;
  for (const Track &t : tracks)
    if (t.status == TrackStatus::Tracked) s.push_back({t.prev_px, t.cur_px});
  return s;
}

}  // namespace

TEST(ShiTomasi, FindsCheckerCornersApartAndAwayFromKept) {
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < 240; y += 40)
    for (int x = 0; x < 320; x += 40)
      if (((x + y) / 40) % 2 == 0) img(cv::Rect(x, y, 40, 40)).setTo(255);
  haptic::ShiTomasiDetector det;
  haptic::ShiTomasiParams p;
  p.max_corners = 500;
  p.min_distance_px = 10;
  std::vector<cv::Point2f> out;
  const int n = det.detect(img, cv::Rect(0, 0, 320, 240), p, {}, out);
  // Interior X-corners: 7 × 5 at multiples of 40 px.
  EXPECT_GE(n, 30);
  for (const auto &q : out) {
    const float ex = std::abs(q.x - 40 * std::round(q.x / 40));
    const float ey = std::abs(q.y - 40 * std::round(q.y / 40));
    EXPECT_LE(std::max(ex, ey), 2.0f) << q;
  }
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t j = i + 1; j < out.size(); ++j) EXPECT_GE(cv::norm(out[i] - out[j]), 10.0);
  // A kept point at a corner blocks that corner.
  std::vector<cv::Point2f> out2;
  det.detect(img, cv::Rect(0, 0, 320, 240), p, {cv::Point2f(80, 80)}, out2);
  for (const auto &q : out2) EXPECT_GE(cv::norm(q - cv::Point2f(80, 80)), 10.0);
  EXPECT_EQ(out2.size() + 1, out.size());
  // Region: only corners inside it.
  std::vector<cv::Point2f> out3;
  det.detect(img, cv::Rect(60, 60, 100, 100), p, {}, out3);
  ASSERT_FALSE(out3.empty());
  for (const auto &q : out3) EXPECT_TRUE(cv::Rect(60, 60, 100, 100).contains(cv::Point(q)));
}

TEST(ShiTomasi, FlatImageHasNoCorners) {
  cv::Mat img(120, 160, CV_8UC1, cv::Scalar(128));
  haptic::ShiTomasiDetector det;
  std::vector<cv::Point2f> out;
  EXPECT_EQ(det.detect(img, cv::Rect(0, 0, 160, 120), {}, {}, out), 0);
}

TEST(FeatureTracker, PanVelocityMatchesTruth) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 640, 480);
  sp.pan_velocity_px_s = {120.0, -45.0};
  sp.n_frames = 30;
  synth::SceneRenderer scene(sp);
  FeatureTracker tracker;
  haptic::FlowVelocity fv;
  TrackerParams p;
  cv::Mat frame;
  std::map<uint32_t, int> first_seen;
  for (int i = 0; i < sp.n_frames; ++i) {
    scene.render_gray(i, frame);
    const auto &tracks = tracker.process(frame, cv::Rect(0, 0, 640, 480), p);
    for (const Track &t : tracks) {
      if (t.status == TrackStatus::New) first_seen[t.id] = i;
      EXPECT_TRUE(t.status != TrackStatus::New || !first_seen.count(t.id) || first_seen[t.id] == i)
          << "id reused";
    }
    if (i == 0) {
      EXPECT_GE(tracks.size(), 100u);
      continue;
    }
    const auto r = fv.estimate(samples_of(tracks), scene.pts_ns(i) - scene.pts_ns(i - 1), 0.25,
                               haptic::VelocityEstimator::Mean);
    ASSERT_TRUE(r.valid);
    ASSERT_GE(r.n_moved, 50);
    const cv::Vec2d truth = scene.truth(i).objects[0].velocity_px_s;
    EXPECT_LT(cv::norm(r.velocity_px_s - truth), 0.01 * cv::norm(truth)) << "frame " << i;
  }
  // Re-detection only when tracks run low: far fewer detections than frames.
  EXPECT_LE(tracker.detections(), 6u);
}

TEST(FeatureTracker, FixedRegionKeepsFeaturesInside) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 640, 480);
  sp.n_frames = 10;
  synth::SceneRenderer scene(sp);
  FeatureTracker tracker;
  TrackerParams p;
  const cv::Rect roi = haptic::square_roi({640, 480}, 0.25, 0.5, 0.4);
  EXPECT_EQ(roi, cv::Rect(64, 144, 192, 192));
  cv::Mat frame;
  for (int i = 0; i < sp.n_frames; ++i) {
    scene.render_gray(i, frame);
    const auto &tracks = tracker.process(frame, roi, p);
    ASSERT_FALSE(tracks.empty());
    for (const Track &t : tracks) {
      if (t.status == TrackStatus::New) {
        EXPECT_TRUE(cv::Rect2f(roi).contains(t.cur_px)) << t.cur_px;
      } else {
        EXPECT_TRUE(cv::Rect2f(roi).contains(t.prev_px)) << t.prev_px;
      }
    }
  }
}

TEST(FeatureTracker, TinyOrOutsideRegionsGiveNoTracksNoCrash) {
  cv::Mat frame(480, 640, CV_8UC1);
  cv::randu(frame, 0, 255);
  FeatureTracker tracker;
  TrackerParams p;
  EXPECT_TRUE(tracker.process(frame, cv::Rect(700, 500, 50, 50), p).empty());
  EXPECT_TRUE(tracker.process(frame, cv::Rect(10, 10, 1, 1), p).empty());
  cv::Mat tiny(2, 2, CV_8UC1, cv::Scalar(7));
  EXPECT_TRUE(tracker.process(tiny, cv::Rect(0, 0, 2, 2), p).empty());
  EXPECT_FALSE(tracker.process(frame, cv::Rect(0, 0, 640, 480), p).empty());
  EXPECT_TRUE(haptic::square_roi({640, 480}, 2.0, 2.0, 0.3).empty());
}

TEST(FeatureTracker, TexturelessHasNoTracks) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  sp.textureless = true;
  synth::SceneRenderer scene(sp);
  FeatureTracker tracker;
  cv::Mat frame;
  for (int i = 0; i < 5; ++i) {
    scene.render_gray(i, frame);
    EXPECT_TRUE(tracker.process(frame, cv::Rect(0, 0, 320, 240), {}).empty());
  }
}

TEST(FeatureTracker, ResetAndSizeChangeStartAnew) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  synth::SceneRenderer scene(sp);
  FeatureTracker tracker;
  cv::Mat frame;
  scene.render_gray(0, frame);
  tracker.process(frame, cv::Rect(0, 0, 320, 240), {});
  scene.render_gray(1, frame);
  const auto &t1 = tracker.process(frame, cv::Rect(0, 0, 320, 240), {});
  EXPECT_TRUE(std::any_of(t1.begin(), t1.end(),
                          [](const Track &t) { return t.status == TrackStatus::Tracked; }));
  tracker.reset();
  const auto &t2 = tracker.process(frame, cv::Rect(0, 0, 320, 240), {});
  EXPECT_TRUE(std::all_of(t2.begin(), t2.end(),
                          [](const Track &t) { return t.status == TrackStatus::New; }));
  cv::Mat bigger;
  cv::resize(frame, bigger, {640, 480});
  const auto &t3 = tracker.process(bigger, cv::Rect(0, 0, 640, 480), {});
  EXPECT_TRUE(std::all_of(t3.begin(), t3.end(),
                          [](const Track &t) { return t.status == TrackStatus::New; }));
}

TEST(FeatureTracker, ModelPointsAreFollowedByRowAndNeverAdded) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  sp.pan_velocity_px_s = {60, 30};
  synth::SceneRenderer scene(sp);
  FeatureTracker tracker;
  // Model points where the texture has corners (as a model file's would be).
  cv::Mat first;
  scene.render_gray(0, first);
  std::vector<cv::Point2f> model;
  haptic::ShiTomasiDetector det;
  haptic::ShiTomasiParams dp;
  dp.max_corners = 6;
  dp.min_distance_px = 40;
  det.detect(first, cv::Rect(40, 40, 200, 120), dp, {}, model);
  ASSERT_EQ(model.size(), 6u);
  tracker.set_model_points(model);
  ASSERT_TRUE(tracker.model_mode());
  cv::Mat frame;
  for (int i = 0; i < 10; ++i) {
    scene.render_gray(i, frame);
    const auto &tracks = tracker.process(frame, cv::Rect(0, 0, 320, 240), {});
    ASSERT_EQ(tracks.size(), model.size()) << "frame " << i;
    for (size_t k = 0; k < tracks.size(); ++k) {
      EXPECT_EQ(tracks[k].id, k);
      if (i == 0) {
        EXPECT_EQ(tracks[k].status, TrackStatus::New);
        EXPECT_EQ(tracks[k].cur_px, model[k]);
      } else {
        ASSERT_EQ(tracks[k].status, TrackStatus::Tracked);
        EXPECT_NEAR(tracks[k].cur_px.x, model[k].x + 2.0f * i, 0.1f);  // 60 px/s at 30 fps
        EXPECT_NEAR(tracks[k].cur_px.y, model[k].y + 1.0f * i, 0.1f);
      }
    }
  }
  EXPECT_EQ(tracker.detections(), 0u);
  tracker.set_model_points({});
  EXPECT_FALSE(tracker.model_mode());
}

// Raising the window or the levels while tracking (win-size, pyramid-levels
// are changeable in PLAYING) must not meet the kept pyramid's smaller
// padding inside OpenCV: the tracks restart and go on at the true velocity.
TEST(FeatureTracker, ChangingWindowOrLevelsMidStreamRestartsCleanly) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  sp.pan_velocity_px_s = {90.0, 30.0};
  sp.n_frames = 40;
  synth::SceneRenderer scene(sp);
  FeatureTracker tracker;
  haptic::FlowVelocity fv;
  TrackerParams p;
  cv::Mat frame;
  // (window px, levels) per stretch of four frames: up, down, extremes.
  const std::pair<int, int> settings[] = {{21, 3}, {23, 3}, {101, 3}, {5, 0},
                                          {51, 8}, {21, 1}, {31, 5},  {7, 3}};
  int frame_i = 0;
  for (const auto &[win, levels] : settings) {
    p.win_size_px = win;
    p.pyramid_levels = levels;
    for (int k = 0; k < 4; ++k, ++frame_i) {
      scene.render_gray(frame_i, frame);
      const std::vector<Track> *tracks = nullptr;
      ASSERT_NO_THROW(tracks = &tracker.process(frame, cv::Rect(0, 0, 320, 240), p))
          << "window " << win << " levels " << levels;
      const bool restarted = k == 0 && frame_i > 0;
      if (restarted) {
        for (const Track &t : *tracks) {
          EXPECT_EQ(t.status, TrackStatus::New) << "tracks carried across a change";
        }
      }
      if (k == 0) continue;
      const auto r =
          fv.estimate(samples_of(*tracks), scene.pts_ns(frame_i) - scene.pts_ns(frame_i - 1), 0.25,
                      haptic::VelocityEstimator::Mean);
      ASSERT_TRUE(r.valid) << "window " << win << " levels " << levels;
      const cv::Vec2d truth = scene.truth(frame_i).objects[0].velocity_px_s;
      EXPECT_LT(cv::norm(r.velocity_px_s - truth), 0.05 * cv::norm(truth))
          << "window " << win << " levels " << levels;
    }
  }
}
