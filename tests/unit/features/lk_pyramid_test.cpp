// LkPyramid (src/features/lk_pyramid.h) against OpenCV's full pyramid with
// derivatives: the same derivative values where LK reads them, and the same
// tracks to the bit, on a textured frame pair and points up to the borders.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>

#include "features/lk_pyramid.h"

namespace {

// A textured frame (blurred noise) and the same texture moved by (dx, dy)
// px with a small rotation: every window has gradient, LK converges.
void frame_pair(cv::Size size, cv::Mat &a, cv::Mat &b) {
  cv::Mat big(size.height + 80, size.width + 80, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(big, big, cv::Size(0, 0), 1.6);
  a = big(cv::Rect(40, 40, size.width, size.height)).clone();
  const cv::Mat m =
      cv::getRotationMatrix2D(cv::Point2f(size.width / 2.0f, size.height / 2.0f), 0.8, 1.0);
  cv::Mat moved, shift = m.clone();
  shift.at<double>(0, 2) += 40 + 4.3;
  shift.at<double>(1, 2) += 40 - 2.6;
  cv::warpAffine(big, moved, shift, big.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  b = moved(cv::Rect(80, 80, size.width, size.height)).clone();
}

// Points over the whole frame, with some on and just outside its edges.
std::vector<cv::Point2f> points(cv::Size size, int n) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<float> ux(0.0f, size.width - 1.0f), uy(0.0f, size.height - 1.0f);
  std::vector<cv::Point2f> p;
  for (int i = 0; i < n; ++i) p.emplace_back(ux(gen), uy(gen));
  const float w = size.width - 1.0f, h = size.height - 1.0f;
  for (cv::Point2f q :
       {cv::Point2f(0, 0), cv::Point2f(w, 0), cv::Point2f(0, h), cv::Point2f(w, h),
        cv::Point2f(0.4f, h / 2), cv::Point2f(w - 0.3f, h / 3), cv::Point2f(w / 2, 0.2f),
        cv::Point2f(-3.0f, 10.0f), cv::Point2f(w + 2.5f, h - 4.0f)})
    p.push_back(q);
  return p;
}

}  // namespace

TEST(LkPyramid, DerivativesEqualOpenCvsWhereLkReadsThem) {
  const cv::Size size(333, 211);  // odd sizes: levels of odd widths and heights
  cv::Mat a, b;
  frame_pair(size, a, b);
  for (int win : {5, 11, 21}) {
    std::vector<cv::Mat> full;
    const int levels = cv::buildOpticalFlowPyramid(
        a, full, cv::Size(win, win), 3, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
    haptic::LkPyramid pyr;
    ASSERT_EQ(pyr.build(a, win, 3), levels);
    const std::vector<cv::Point2f> pts = points(size, 40);
    pyr.add_derivatives(pts);
    const std::vector<cv::Mat> &ours = pyr.with_derivatives();
    ASSERT_EQ(ours.size(), full.size());
    long compared = 0;
    for (int level = 0; level <= levels; ++level) {
      const cv::Mat &d_ref = full[2 * level + 1], &d = ours[2 * level + 1];
      ASSERT_EQ(d.size(), d_ref.size());
      ASSERT_EQ(cv::norm(ours[2 * level], full[2 * level], cv::NORM_INF), 0.0);
      const float s = static_cast<float>(1.0 / (1 << level)), hw = (win - 1) * 0.5f;
      for (const cv::Point2f &p : pts) {
        const cv::Point2f q = p * s - cv::Point2f(hw, hw);
        const int ix = cvFloor(q.x), iy = cvFloor(q.y);
        // The window LK reads, border included (padding of one window).
        for (int y = std::max(iy, -win); y <= std::min(iy + win, d.rows + win - 1); ++y)
          for (int x = std::max(ix, -win); x <= std::min(ix + win, d.cols + win - 1); ++x) {
            const cv::Vec2s got = d.ptr<cv::Vec2s>(y)[x], want = d_ref.ptr<cv::Vec2s>(y)[x];
            ASSERT_EQ(got, want) << "win " << win << " level " << level << " at (" << x << ", " << y
                                 << ")";
            ++compared;
          }
      }
    }
    EXPECT_GT(compared, 40L * 4 * win * win);
  }
}

TEST(LkPyramid, TracksEqualTheFullPyramidsToTheBit) {
  const cv::Size size(640, 360);
  cv::Mat a, b;
  frame_pair(size, a, b);
  const int win = 11;
  std::vector<cv::Mat> full_a, full_b;
  cv::buildOpticalFlowPyramid(a, full_a, cv::Size(win, win), 3, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  cv::buildOpticalFlowPyramid(b, full_b, cv::Size(win, win), 3, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  haptic::LkPyramid pa, pb;
  const int levels = pa.build(a, win, 3);
  pb.build(b, win, 3);
  const std::vector<cv::Point2f> from = points(size, 300);
  pa.add_derivatives(from);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  std::vector<cv::Point2f> want = from, got = from;
  std::vector<uchar> st_want, st_got;
  std::vector<float> err_want, err_got;
  cv::calcOpticalFlowPyrLK(full_a, full_b, from, want, st_want, err_want, cv::Size(win, win),
                           levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW, 1e-4);
  cv::calcOpticalFlowPyrLK(pa.with_derivatives(), pb.images(), from, got, st_got, err_got,
                           cv::Size(win, win), levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW, 1e-4);
  int followed = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    ASSERT_EQ(st_got[i], st_want[i]) << i;
    if (!st_want[i]) continue;
    ++followed;
    EXPECT_EQ(got[i].x, want[i].x) << i;
    EXPECT_EQ(got[i].y, want[i].y) << i;
    EXPECT_EQ(err_got[i], err_want[i]) << i;
  }
  EXPECT_GT(followed, 250);
  // And backward, from b's pyramid with the derivatives at the results.
  pb.add_derivatives(want);
  std::vector<cv::Point2f> back_want = want, back_got = want;
  cv::calcOpticalFlowPyrLK(full_b, full_a, want, back_want, st_want, err_want, cv::Size(win, win),
                           levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW, 1e-4);
  cv::calcOpticalFlowPyrLK(pb.with_derivatives(), pa.images(), want, back_got, st_got, err_got,
                           cv::Size(win, win), levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW, 1e-4);
  for (size_t i = 0; i < from.size(); ++i) {
    ASSERT_EQ(st_got[i], st_want[i]) << i;
    if (!st_want[i]) continue;
    EXPECT_EQ(back_got[i].x, back_want[i].x) << i;
    EXPECT_EQ(back_got[i].y, back_want[i].y) << i;
  }
}

TEST(LkPyramid, ABuildAfterTheFirstOfASizeKeepsItsBuffers) {
  const cv::Size size(320, 240);
  cv::Mat a, b;
  frame_pair(size, a, b);
  haptic::LkPyramid pyr;
  pyr.build(a, 11, 3);
  pyr.add_derivatives(points(size, 50));
  std::vector<const uchar *> data;
  for (const cv::Mat &m : pyr.with_derivatives()) data.push_back(m.data);
  pyr.build(b, 11, 3);
  pyr.add_derivatives(points(size, 50));
  ASSERT_EQ(pyr.with_derivatives().size(), data.size());
  for (size_t i = 0; i < data.size(); ++i) EXPECT_EQ(pyr.with_derivatives()[i].data, data[i]) << i;
}
