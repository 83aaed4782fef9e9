#include "synth/cube.h"

#include <stdexcept>

namespace haptic::synth {

CubeModel::CubeModel(const SceneParams &p) : p_(p) {
  throw std::invalid_argument("scene: the cube scene is not implemented yet");
}

cv::Matx33d CubeModel::camera_matrix() const {
  return cv::Matx33d::eye();
}
void CubeModel::pose_at(double, cv::Matx33d &r, cv::Vec3d &t) const {
  r = cv::Matx33d::eye();
  t = {};
}
PoseTruth CubeModel::pose(int) const {
  return {};
}
cv::Point2d CubeModel::project_px(const cv::Vec3d &, double) const {
  return {};
}
cv::Point2d CubeModel::project_centre_px(double) const {
  return {};
}
cv::Rect2d CubeModel::bounding_box_px(double) const {
  return {};
}
cv::Vec2d CubeModel::velocity_at(cv::Point2d, int) const {
  return {};
}
CubeModelFile CubeModel::model_file() const {
  return {};
}
void write_model_file(const std::string &, const CubeModelFile &) {}
void CubeModel::render(double, const PeriodicTexture &, cv::Mat &) const {}

}  // namespace haptic::synth
