// eq. (8a)/(8b) and the region's side from the pointer's depth (thesis 3.2.1).
#include "region/pointer_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using haptic::pointer_side_fraction;
using haptic::pointer_to_image;

namespace {
const cv::Vec3d kWorkspace_m(0.12, 0.152, 0.12);
const cv::Size kImage(640, 480);
}  // namespace

TEST(PointerToImage, CentreOfTheWorkspaceIsTheCentreOfTheImage) {
  const cv::Point2d p = pointer_to_image({0, 0, 0.05}, kWorkspace_m, kImage);
  EXPECT_DOUBLE_EQ(p.x, 320);
  EXPECT_DOUBLE_EQ(p.y, 240);
}

TEST(PointerToImage, RightAndUpOfTheCentreFollowEquation8) {
  // eq. (8a) w = W/2 + (W/X)·x, (8b) h = H/2 − (H/Y)·y: device y up is image y down.
  const cv::Point2d p = pointer_to_image({0.03, 0.038, 0}, kWorkspace_m, kImage);
  EXPECT_NEAR(p.x, 320 + 640 / 0.12 * 0.03, 1e-9);
  EXPECT_NEAR(p.y, 240 - 480 / 0.152 * 0.038, 1e-9);
  // The workspace's edges are the image's edges.
  const cv::Point2d corner = pointer_to_image({-0.06, -0.076, 0}, kWorkspace_m, kImage);
  EXPECT_NEAR(corner.x, 0, 1e-9);
  EXPECT_NEAR(corner.y, 480, 1e-9);
}

TEST(PointerToImage, AnUnknownWorkspaceNeverDividesByZero) {
  const cv::Point2d p = pointer_to_image({0.5, 0.25, 0}, {0, -1, 0}, kImage);
  EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
  EXPECT_NEAR(p.x, 320 + 640 * 0.5, 1e-9);  // taken as 1 m
}

TEST(PointerSideFraction, TowardTheUserWidensAwayNarrows) {
  EXPECT_DOUBLE_EQ(pointer_side_fraction(0.0, 0.12, 0.2), 0.2);
  EXPECT_NEAR(pointer_side_fraction(0.03, 0.12, 0.2), 0.2 * 1.5, 1e-12);
  EXPECT_NEAR(pointer_side_fraction(-0.03, 0.12, 0.2), 0.2 * 0.5, 1e-12);
  // The front face doubles the base, the back face takes it to the minimum.
  EXPECT_NEAR(pointer_side_fraction(0.06, 0.12, 0.2), 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(pointer_side_fraction(-0.06, 0.12, 0.2), 0.02);
}

TEST(PointerSideFraction, ClampedAndFiniteOnBadInput) {
  EXPECT_DOUBLE_EQ(pointer_side_fraction(1.0, 0.12, 0.6), 1.0);
  EXPECT_DOUBLE_EQ(pointer_side_fraction(0.0, 0.12, 0.0), 0.02);
  EXPECT_DOUBLE_EQ(pointer_side_fraction(std::numeric_limits<double>::quiet_NaN(), 0.12, 0.3), 0.3);
  EXPECT_DOUBLE_EQ(pointer_side_fraction(0.05, 0.0, 0.3), 0.3);  // no depth: the base
}
