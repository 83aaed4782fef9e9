// The region of interest of the active 3DOF mode (thesis 3.2.1): where the
// haptic pointer points on the image, how large the region around it is, and
// a region that stays locked on an object and follows it (thesis 5.2).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "features/feature_tracker.h"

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

// A region picked once and then moved with the object inside it: each frame
// its centre moves by the mean displacement of the tracks followed inside it
// (the object's own motion, not the pointer's). It lets go on release() or
// when no track has been followed inside it for `patience` frames.
class RegionLock {
 public:
  void engage(cv::Point2d centre_px) {
    centre_px_ = centre_px;
    engaged_ = true;
    frames_without_tracks_ = 0;
  }
  void release() { engaged_ = false; }
  bool engaged() const { return engaged_; }
  cv::Point2d centre_px() const { return centre_px_; }
  // Moves the centre with this frame's tracks inside `roi`; returns false
  // when the object was lost on this frame (the lock is then released).
  bool follow(const std::vector<Track> &tracks, const cv::Rect &roi, cv::Size image_px,
              int patience = 5);

 private:
  cv::Point2d centre_px_{0, 0};
  bool engaged_ = false;
  int frames_without_tracks_ = 0;
};

}  // namespace haptic
