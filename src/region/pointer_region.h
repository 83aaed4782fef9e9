// Where the haptic pointer points on the image and how large the region
// around it is, the active 3DOF mode of thesis 3.2.1. RegionSelector
// (region_selector.h) turns them into each frame's region.
#pragma once

#include <opencv2/core.hpp>

namespace haptic {

// eq. (8a)/(8b): w = W/2 + (W/X)·x, h = H/2 − (H/Y)·y, device position x, y
// (m, x right, y up, origin at the workspace centre) to image px (x right,
// y down), X × Y the workspace width and height (m), W × H the image (px).
cv::Point2d pointer_to_image(const cv::Vec3d &position_m, const cv::Vec3d &workspace_m,
                             cv::Size image_px);

// Side of the square region as a fraction of the image's smaller dimension,
// from the pointer's depth (3.2.1: toward −z the region shrinks, toward +z,
// the user, it grows): side = base · (1 + 2·z/Z), Z the workspace depth, so
// the front face of the workspace doubles the base and the back face takes
// it to the minimum; clamped to [min_fraction, 1].
double pointer_side_fraction(double z_m, double depth_m, double base_fraction,
                             double min_fraction = 0.02);

}  // namespace haptic
