// Levenberg-Marquardt on the reprojection error from a pose close to the
// optimum (src/pose/README.md, "Cost"): what cv::solvePnP's iterative method
// does from an extrinsic guess, our own code on the caller's arrays, with no
// heap allocation (cv::solvePnP's allocates ~180 times a call). The outlier
// gate re-solves with it on the points it kept, from the pose it just had.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pose/camera.h"

namespace haptic::pose {

struct PnpRefineResult {
  bool ok = false;  // a finite pose with every point in front of the camera
  int iterations = 0;
  double rms_px = 0.0;  // reprojection error RMS at the end
};

// Refines (*r, *t_m) (X_cam = R·X + T) on the correspondences model_m ↔
// image_px; R stays a rotation (updated as exp([δω]×)·R). Stops after
// max_iterations or when a step changes the cost by less than 1e-12 of it.
// Unchanged pose when !ok.
PnpRefineResult refine_pnp_lm(const std::vector<cv::Point3d> &model_m,
                              const std::vector<cv::Point2d> &image_px,
                              const CameraIntrinsics &camera, cv::Matx33d *r, cv::Vec3d *t_m,
                              int max_iterations = 20);

}  // namespace haptic::pose
