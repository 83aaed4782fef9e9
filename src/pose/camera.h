// The pinhole camera of the 6DOF scene: from the model file when it gives
// one, else a default a webcam fits.
#pragma once

#include <opencv2/core.hpp>

#include "pose/model_file.h"

namespace haptic::pose {

struct CameraIntrinsics {
  double fx_px = 0.0, fy_px = 0.0;
  cv::Point2d principal_point_px;
  cv::Matx33d matrix() const;  // [fx 0 cx; 0 fy cy; 0 0 1]
};

// Defaults when the model file gives no camera: focal length = image width
// (a horizontal field of view of 2·atan(1/2) ≈ 53°, a common webcam) and the
// principal point at the image centre ((w − 1)/2, (h − 1)/2), pixel (x, y)
// having its centre at (x, y). Precondition: image_size_px positive.
CameraIntrinsics default_intrinsics(cv::Size image_size_px);

// The camera for a stream of image_size_px: the model file's focal length and
// principal point where given, else the defaults. When the file also gives
// image_size and the stream's differs (the video was scaled), its values are
// scaled by the width and height ratios, as its image points are by the
// tracks meta. Precondition: image_size_px positive.
CameraIntrinsics intrinsics_for_stream(const ModelFile &file, cv::Size image_size_px);

}  // namespace haptic::pose
