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

namespace {

// A blurred random texture, px values 0..255: corners everywhere.
cv::Mat texture(cv::Size size, uint64_t seed) {
  cv::Mat t(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.5);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

cv::Mat shifted(const cv::Mat &img, double dx, double dy) {
  cv::Mat out;
  const cv::Matx23d m(1, 0, dx, 0, 1, dy);
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TrackerParams no_checks() {
  TrackerParams p;
  p.win_size_px = 21;  // the margins these tests keep from edges are one 21 px window
  p.max_error = 0;
  p.fb_threshold_px = 0;
  p.cut_histogram_distance = 0;
  p.cut_lost_fraction = 0;
  return p;
}

}  // namespace

// Frame 2 is frame 1 moved 3 px right, except a square where something else
// appeared (a new texture): LK converges somewhere for the tracks there,
// but tracking back does not return them home. The forward-backward check
// reports them lost; the rest are followed with the true motion.
TEST(FeatureTracker, ForwardBackwardRejectsTracksThatCannotBeFollowed) {
  const cv::Size size(320, 240);
  const cv::Mat a = texture(size, 1);
  cv::Mat b = shifted(a, 3, 0);
  const cv::Rect occluder(100, 60, 120, 120);
  texture(occluder.size(), 99).copyTo(b(occluder));
  const cv::Rect inner(occluder.x + 12, occluder.y + 12, occluder.width - 24, occluder.height - 24);
  auto run = [&](const TrackerParams &p, int *tracked_inside, int *lost_inside,
                 FeatureTracker &tr) {
    tr.process(a, cv::Rect(0, 0, size.width, size.height), p);
    const auto &tracks = tr.process(b, cv::Rect(0, 0, size.width, size.height), p);
    *tracked_inside = *lost_inside = 0;
    for (const Track &t : tracks) {
      const bool in = inner.contains(cv::Point(cvRound(t.prev_px.x), cvRound(t.prev_px.y)));
      if (t.status == TrackStatus::Tracked && in) ++*tracked_inside;
      if (t.status == TrackStatus::Lost && in) ++*lost_inside;
      // Away from the occluder by more than an LK window: the true motion.
      const cv::Rect near(occluder.x - 24, occluder.y - 24, occluder.width + 48,
                          occluder.height + 48);
      if (t.status == TrackStatus::Tracked &&
          !near.contains(cv::Point(cvRound(t.prev_px.x), cvRound(t.prev_px.y)))) {
        EXPECT_NEAR(t.cur_px.x - t.prev_px.x, 3.0, 0.3) << t.prev_px;
        EXPECT_NEAR(t.cur_px.y - t.prev_px.y, 0.0, 0.3) << t.prev_px;
      }
    }
  };
  TrackerParams fb_only = no_checks();
  fb_only.fb_threshold_px = 1.0;
  FeatureTracker with, without;
  int tracked_with = 0, lost_with = 0, tracked_without = 0, lost_without = 0;
  run(no_checks(), &tracked_without, &lost_without, without);
  run(fb_only, &tracked_with, &lost_with, with);
  std::printf(
      "inside the occluder: without the check %d tracked, %d lost; with it %d, %d (%d by "
      "forward-backward)\n",
      tracked_without, lost_without, tracked_with, lost_with, with.rejected_fb());
  EXPECT_GT(tracked_without, 5) << "LK alone claims to follow them";
  EXPECT_LE(tracked_with, tracked_without / 3) << "most of them are lost";
  EXPECT_GE(with.rejected_fb(), tracked_without - tracked_with);
  EXPECT_FALSE(with.cut_last_frame());
}

// LK's own error (mean |ΔI| over the window) above max-error: lost. A
// frame whose contrast halves keeps every track at fb but raises the
// error past a tight limit.
TEST(FeatureTracker, LkErrorAboveTheLimitIsLost) {
  const cv::Size size(320, 240);
  const cv::Mat a = texture(size, 5);
  cv::Mat b;
  shifted(a, 2, 1).convertTo(b, CV_8UC1, 0.5, 100);
  TrackerParams p = no_checks();
  FeatureTracker loose, tight;
  loose.process(a, cv::Rect(0, 0, 320, 240), p);
  size_t followed = 0;
  for (const Track &t : loose.process(b, cv::Rect(0, 0, 320, 240), p))
    followed += t.status == TrackStatus::Tracked;
  p.max_error = 5.0;
  tight.process(a, cv::Rect(0, 0, 320, 240), p);
  size_t followed_tight = 0;
  for (const Track &t : tight.process(b, cv::Rect(0, 0, 320, 240), p))
    followed_tight += t.status == TrackStatus::Tracked;
  EXPECT_GT(followed, 20u);
  EXPECT_LT(followed_tight, followed / 2);
  EXPECT_EQ(static_cast<size_t>(tight.rejected_error()), followed - followed_tight);
}

// Two different generated scenes back to back: a cut by the luma
// histogram. No track crosses it, the old ones are reported lost, the new
// shot is detected; along a pan no frame is a cut.
TEST(FeatureTracker, ShotCutByHistogramEndsEveryTrack) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  synth::SceneParams sq = synth::default_scene(synth::SceneKind::Rotate, 320, 240);
  sq.seed = sp.seed + 11;
  const synth::SceneRenderer pan(sp), other(sq);
  FeatureTracker tr;
  const TrackerParams p;
  cv::Mat f;
  size_t live = 0;
  for (int i = 0; i < 20; ++i) {
    pan.render_gray(i, f);
    const auto &tracks = tr.process(f, cv::Rect(0, 0, 320, 240), p);
    EXPECT_FALSE(tr.cut_last_frame())
        << "frame " << i << ", distance " << tr.last_histogram_distance();
    live = 0;
    for (const Track &t : tracks) live += t.status != TrackStatus::Lost;
  }
  // The other shot is lit otherwise (a dim interior after a street).
  auto other_shot = [&](int i) {
    other.render_gray(i, f);
    f.convertTo(f, CV_8UC1, 0.5, 20);
  };
  other_shot(0);
  const auto &tracks = tr.process(f, cv::Rect(0, 0, 320, 240), p);
  EXPECT_TRUE(tr.cut_last_frame()) << "distance " << tr.last_histogram_distance();
  size_t lost = 0, fresh = 0;
  for (const Track &t : tracks) {
    EXPECT_NE(t.status, TrackStatus::Tracked);
    lost += t.status == TrackStatus::Lost;
    fresh += t.status == TrackStatus::New;
  }
  EXPECT_EQ(lost, live);
  EXPECT_GT(fresh, 20u);
  EXPECT_TRUE(tr.detected_last_frame());
  other_shot(1);
  tr.process(f, cv::Rect(0, 0, 320, 240), p);
  EXPECT_FALSE(tr.cut_last_frame());
}

// The same histogram (the frame turned upside down) but nothing can be
// followed: a cut by the tracks lost at once; with that test off, none.
TEST(FeatureTracker, ShotCutByTracksLostAtOnce) {
  const cv::Mat a = texture(cv::Size(320, 240), 7);
  cv::Mat b;
  cv::flip(a, b, -1);
  TrackerParams p;
  p.cut_histogram_distance = 0;
  FeatureTracker tr, off;
  tr.process(a, cv::Rect(0, 0, 320, 240), p);
  tr.process(b, cv::Rect(0, 0, 320, 240), p);
  EXPECT_TRUE(tr.cut_last_frame());
  p.cut_lost_fraction = 0;
  off.process(a, cv::Rect(0, 0, 320, 240), p);
  off.process(b, cv::Rect(0, 0, 320, 240), p);
  EXPECT_FALSE(off.cut_last_frame());
}

// method=dis: the dense flow read at each feature gives the pan's motion,
// the same tracks as LK would (ids kept, Tracked), within half a percent.
TEST(FeatureTracker, DisFollowsThePan) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  sp.n_frames = 12;
  const synth::SceneRenderer scene(sp);
  FeatureTracker tr;
  TrackerParams p;
  p.method = haptic::TrackMethod::Dis;
  haptic::FlowVelocity fv;
  cv::Mat f;
  for (int i = 0; i < sp.n_frames; ++i) {
    scene.render_gray(i, f);
    const auto &tracks = tr.process(f, cv::Rect(0, 0, 320, 240), p);
    if (i == 0) continue;
    const auto s = samples_of(tracks);
    ASSERT_GT(s.size(), 50u) << "frame " << i;
    const auto r =
        fv.estimate(s, scene.pts_ns(i) - scene.pts_ns(i - 1), haptic::FlowVelocitySettings{});
    EXPECT_NEAR(r.velocity_px_s[0], sp.pan_velocity_px_s[0], 0.01 * cv::norm(sp.pan_velocity_px_s))
        << "frame " << i;
    EXPECT_NEAR(r.velocity_px_s[1], sp.pan_velocity_px_s[1], 0.01 * cv::norm(sp.pan_velocity_px_s))
        << "frame " << i;
  }
  EXPECT_EQ(tr.detections(), 1u) << "ids kept: no re-detection on a pan this short";
}
