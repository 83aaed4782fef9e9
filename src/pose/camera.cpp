#include "pose/camera.h"

namespace haptic::pose {

cv::Matx33d CameraIntrinsics::matrix() const {
  return cv::Matx33d(fx_px, 0, principal_point_px.x, 0, fy_px, principal_point_px.y, 0, 0, 1);
}

CameraIntrinsics default_intrinsics(cv::Size size) {
  CameraIntrinsics k;
  k.fx_px = k.fy_px = double(size.width);
  k.principal_point_px = cv::Point2d((size.width - 1) / 2.0, (size.height - 1) / 2.0);
  return k;
}

CameraIntrinsics intrinsics_for_stream(const ModelFile &file, cv::Size size) {
  CameraIntrinsics k = default_intrinsics(size);
  double sx = 1.0, sy = 1.0;
  if (file.image_size_px && *file.image_size_px != size) {
    sx = double(size.width) / file.image_size_px->width;
    sy = double(size.height) / file.image_size_px->height;
  }
  if (file.focal_length_px) {
    k.fx_px = (*file.focal_length_px)[0] * sx;
    k.fy_px = (*file.focal_length_px)[1] * sy;
  }
  if (file.principal_point_px)  // pixel centres at integers: scale about (−½, −½)
    k.principal_point_px = cv::Point2d((file.principal_point_px->x + 0.5) * sx - 0.5,
                                       (file.principal_point_px->y + 0.5) * sy - 0.5);
  return k;
}

}  // namespace haptic::pose
