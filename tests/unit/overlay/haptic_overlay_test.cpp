// src/overlay without GStreamer: what is drawn where, on each plane layout,
// and nothing outside the frame whatever the input.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <limits>

#include "overlay/haptic_overlay.h"

using haptic::OverlayContent;
using haptic::OverlayStyle;
using haptic::OverlayTrack;
using haptic::OverlayTrackStatus;

namespace {

constexpr int kW = 320, kH = 240;

OverlayContent track_and_roi() {
  OverlayContent c;
  c.tracks.push_back({{40, 40}, {100, 40}, OverlayTrackStatus::Tracked});
  c.tracks.push_back({{200, 60}, {200, 60}, OverlayTrackStatus::New});
  c.tracks.push_back({{280, 220}, {300, 220}, OverlayTrackStatus::Lost});
  c.has_roi = true;
  c.roi_px = cv::Rect2f(150, 100, 100, 80);
  return c;
}

bool changed_near(const cv::Mat &m, int x, int y, int r, uchar bg) {
  for (int yy = std::max(0, y - r); yy <= std::min(m.rows - 1, y + r); ++yy)
    for (int xx = std::max(0, x - r); xx <= std::min(m.cols - 1, x + r); ++xx)
      if (m.at<uchar>(yy, xx) != bg) return true;
  return false;
}

// The frame as a view inside a larger canvas: what lies outside the view
// must never be touched.
struct Canvas {
  cv::Mat big;
  cv::Mat view;
  Canvas(cv::Size size, int type, cv::Scalar bg) {
    big.create(size.height + 20, size.width + 20, type);
    big.setTo(cv::Scalar::all(7));
    view = big(cv::Rect(10, 10, size.width, size.height));
    view.setTo(bg);
  }
  bool border_untouched() const {
    cv::Mat mask(big.size(), CV_8UC1, cv::Scalar(255));
    mask(cv::Rect(10, 10, view.cols, view.rows)).setTo(0);
    int touched = 0;
    for (int y = 0; y < big.rows; ++y)
      for (int x = 0; x < big.cols; ++x)
        if (mask.at<uchar>(y, x))
          for (int c = 0; c < big.channels(); ++c)
            touched += big.ptr<uchar>(y)[x * big.channels() + c] != 7;
    return touched == 0;
  }
};

}  // namespace

TEST(OverlayDraw, GrayTrackRegionAndNothingElse) {
  cv::Mat luma(kH, kW, CV_8UC1, cv::Scalar(100));
  OverlayStyle s;
  s.draw_force = false;
  const OverlayContent c = track_and_roi();
  ASSERT_TRUE(haptic::overlay_draws_anything(c, s, luma.size()));
  haptic::draw_overlay(haptic::overlay_target_gray(luma), c, s);
  for (int x : {45, 70, 98}) EXPECT_TRUE(changed_near(luma, x, 40, 1, 100));
  EXPECT_TRUE(changed_near(luma, 200, 60, 1, 100));
  EXPECT_TRUE(changed_near(luma, 200, 100, 1, 100));
  EXPECT_TRUE(changed_near(luma, 249, 140, 1, 100));
  EXPECT_FALSE(changed_near(luma, 200, 140, 2, 100));
  EXPECT_FALSE(changed_near(luma, 290, 220, 2, 100)) << "lost track drawn";
  EXPECT_FALSE(changed_near(luma, 110, 40, 2, 100));
  // Luma only: white lines on a black outline, no greys in between.
  EXPECT_EQ(luma.at<uchar>(40, 70), 255);
}

TEST(OverlayDraw, TrackScaleKeepsTheHeadOnTheFeature) {
  cv::Mat luma(kH, kW, CV_8UC1, cv::Scalar(100));
  OverlayContent c;
  c.tracks.push_back({{100, 100}, {104, 100}, OverlayTrackStatus::Tracked});
  OverlayStyle s;
  s.track_scale = 10;
  haptic::draw_overlay(haptic::overlay_target_gray(luma), c, s);
  EXPECT_TRUE(changed_near(luma, 70, 100, 1, 100));    // tail at 104 − 40
  EXPECT_FALSE(changed_near(luma, 112, 100, 2, 100));  // nothing past the head
}

TEST(OverlayDraw, DrawsAnythingOnlyForWhatIsSelected) {
  const cv::Size f(kW, kH);
  OverlayStyle s;
  OverlayContent c;
  EXPECT_FALSE(haptic::overlay_draws_anything(c, s, f));
  c.tracks.push_back({{1, 1}, {2, 2}, OverlayTrackStatus::Lost});
  EXPECT_FALSE(haptic::overlay_draws_anything(c, s, f)) << "only lost tracks";
  c.has_roi = true;
  c.roi_px = cv::Rect2f(0, 0, kW, kH);
  EXPECT_FALSE(haptic::overlay_draws_anything(c, s, f)) << "whole-frame region";
  c.roi_px = cv::Rect2f(-500, -500, 10, 10);
  EXPECT_FALSE(haptic::overlay_draws_anything(c, s, f)) << "region outside";
  c.roi_px = cv::Rect2f(-5, -5, 10, 10);
  EXPECT_TRUE(haptic::overlay_draws_anything(c, s, f)) << "region partly inside";
  s.draw_roi = false;
  EXPECT_FALSE(haptic::overlay_draws_anything(c, s, f));
  c.has_force = true;
  EXPECT_TRUE(haptic::overlay_draws_anything(c, s, f));
  s.draw_force = false;
  EXPECT_FALSE(haptic::overlay_draws_anything(c, s, f));
  EXPECT_FALSE(haptic::overlay_draws_anything(c, OverlayStyle(), cv::Size(0, 0)));
}

TEST(OverlayDraw, ForceUpIsScreenUpAndLengthIsScaled) {
  cv::Mat luma(kH, kW, CV_8UC1, cv::Scalar(100));
  OverlayContent c;
  c.has_force = true;
  c.force_n = cv::Vec3d(0, 1.0, 0);
  c.force_valid = {true, true, false};
  OverlayStyle s;
  s.force_scale_px_per_n = 50;
  haptic::draw_overlay(haptic::overlay_target_gray(luma), c, s);
  EXPECT_TRUE(changed_near(luma, 160, 120 - 25, 1, 100));
  EXPECT_TRUE(changed_near(luma, 160, 120 - 48, 1, 100));
  EXPECT_FALSE(changed_near(luma, 160, 120 - 58, 2, 100));
  EXPECT_FALSE(changed_near(luma, 160, 120 + 25, 2, 100));
}

// An invalid component is not drawn: x invalid, only y shows.
TEST(OverlayDraw, InvalidForceComponentsIgnored) {
  cv::Mat luma(kH, kW, CV_8UC1, cv::Scalar(100));
  OverlayContent c;
  c.has_force = true;
  c.force_n = cv::Vec3d(1.0, 0, 0);
  c.force_valid = {false, true, false};
  OverlayStyle s;
  s.force_scale_px_per_n = 50;
  haptic::draw_overlay(haptic::overlay_target_gray(luma), c, s);
  EXPECT_FALSE(changed_near(luma, 160 + 30, 120, 2, 100));
}

// 4:2:0 chroma drawn at half resolution in the colour of the region.
TEST(OverlayDraw, I420ChromaAtHalfResolution) {
  cv::Mat y(kH, kW, CV_8UC1, cv::Scalar(100)), u(kH / 2, kW / 2, CV_8UC1, cv::Scalar(128)),
      v(kH / 2, kW / 2, CV_8UC1, cv::Scalar(128));
  OverlayContent c = track_and_roi();
  c.tracks.clear();
  haptic::draw_overlay(haptic::overlay_target_i420(y, u, v, false), c, OverlayStyle());
  // The region's top side at y = 100 is chroma row 50.
  double u_min = 255, v_max = 0;
  for (int r = 48; r <= 51; ++r) {
    u_min = std::min<double>(u_min, u.at<uchar>(r, 100));
    v_max = std::max<double>(v_max, v.at<uchar>(r, 100));
  }
  EXPECT_LT(u_min, 100);
  EXPECT_GT(v_max, 135);
  EXPECT_EQ(u.at<uchar>(70, 100), 128);
  // Studio range: nothing below 16 on luma.
  double lo, hi;
  cv::minMaxLoc(y, &lo, &hi);
  EXPECT_GE(lo, 16);
  EXPECT_LE(hi, 235);
}

// NV12's interleaved chroma (2 channels, drawn aliased) and packed colour
// both stay inside their views, whatever comes in.
TEST(OverlayDraw, ExtremeInputStaysInsideTheFrame) {
  OverlayContent c;
  const float inf = std::numeric_limits<float>::infinity();
  c.tracks.push_back({{-1e30f, 0}, {1e30f, 0}, OverlayTrackStatus::Tracked});
  c.tracks.push_back({{NAN, NAN}, {NAN, NAN}, OverlayTrackStatus::New});
  c.tracks.push_back({{0, 0}, {inf, -inf}, OverlayTrackStatus::Tracked});
  c.tracks.push_back({{5, 5}, {kW + 3, kH + 3}, OverlayTrackStatus::Tracked});
  c.has_roi = true;
  c.roi_px = cv::Rect2f(-50, -50, 1e9f, 80);
  c.has_force = true;
  c.force_n = cv::Vec3d(1e300, -1e300, -50);
  c.force_valid = {true, true, true};
  c.has_torque = true;
  c.torque_nm = cv::Vec3d(NAN, 0, 0);
  OverlayStyle s;
  s.line_width_px = 32;
  s.track_scale = 100;

  Canvas luma(cv::Size(kW, kH), CV_8UC1, cv::Scalar(100));
  Canvas uv(cv::Size(kW / 2, kH / 2), CV_8UC2, cv::Scalar(128, 128));
  haptic::OverlayTarget nv12 = haptic::overlay_target_gray(luma.view);
  haptic::OverlayPlane p;
  p.view = uv.view;
  p.channels = {haptic::OverlayChannel::U, haptic::OverlayChannel::V,
                haptic::OverlayChannel::Opaque, haptic::OverlayChannel::Opaque};
  p.scale = cv::Vec2d(0.5, 0.5);
  nv12.add_plane(p);
  EXPECT_NO_THROW(haptic::draw_overlay(nv12, c, s));
  EXPECT_TRUE(luma.border_untouched());
  EXPECT_TRUE(uv.border_untouched());

  Canvas bgrx(cv::Size(kW, kH), CV_8UC4, cv::Scalar(100, 100, 100, 0));
  EXPECT_NO_THROW(haptic::draw_overlay(haptic::overlay_target_packed(bgrx.view, 2, 1, 0), c, s));
  EXPECT_TRUE(bgrx.border_untouched());

  // The smallest frame.
  Canvas tiny(cv::Size(1, 1), CV_8UC3, cv::Scalar(100, 100, 100));
  EXPECT_NO_THROW(haptic::draw_overlay(haptic::overlay_target_packed(tiny.view, 0, 1, 2), c, s));
  EXPECT_TRUE(tiny.border_untouched());
}

TEST(OverlayDraw, PackedChannelOrder) {
  OverlayContent c = track_and_roi();
  c.tracks.clear();
  cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat rgb = bgr.clone();
  haptic::draw_overlay(haptic::overlay_target_packed(bgr, 2, 1, 0), c, OverlayStyle());
  haptic::draw_overlay(haptic::overlay_target_packed(rgb, 0, 1, 2), c, OverlayStyle());
  const cv::Vec3b b = bgr.at<cv::Vec3b>(100, 200), r = rgb.at<cv::Vec3b>(100, 200);
  EXPECT_GT(b[2], 200);  // red in the third byte of BGR
  EXPECT_LT(b[0], 60);
  EXPECT_GT(r[0], 200);  // and in the first of RGB
  EXPECT_LT(r[2], 60);
}
