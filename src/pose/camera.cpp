#include "pose/camera.h"

namespace haptic::pose {

cv::Matx33d CameraIntrinsics::matrix() const {
  return cv::Matx33d(fx_px, 0, principal_point_px.x, 0, fy_px, principal_point_px.y, 0, 0, 1);
}

CameraIntrinsics default_intrinsics(cv::Size image_size_px) {
  CameraIntrinsics k;
  k.fx_px = k.fy_px = double(image_size_px.width);
  k.principal_point_px =
      cv::Point2d((image_size_px.width - 1) / 2.0, (image_size_px.height - 1) / 2.0);
  return k;
}

CameraIntrinsics intrinsics_for_stream(const ModelFile &file, cv::Size image_size_px) {
  CameraIntrinsics k = default_intrinsics(image_size_px);
  double sx = 1.0, sy = 1.0;  // stream px per file px
  if (file.image_size_px && *file.image_size_px != image_size_px) {
    sx = double(image_size_px.width) / file.image_size_px->width;
    sy = double(image_size_px.height) / file.image_size_px->height;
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
