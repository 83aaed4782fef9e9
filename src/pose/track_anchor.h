// Re-anchoring tracked model points on their appearance in the seed frame
// (src/pose/README.md, "Anchoring"): tracks followed frame to frame by
// Lucas-Kanade accumulate error, all of them a little the same way, and the
// outlier gate cannot see a drift the whole set shares. The seed frame (the
// first of a stream, where every model row's image position is known) is
// kept; a row's position in a later frame is refined by matching a small
// template of the seed frame around the row, warped into the current view by
// the affine map the pose induces through the row's local plane, with the
// tracked position as the start.
//
// The match: inverse-compositional Lucas-Kanade (Baker & Matthews, IJCV
// 2004) on translation and a brightness offset, one level (the guess is
// within a few px), our own code on the kept buffers: no heap allocation per
// call. The local plane of a row: the least-variance direction of its
// nearest model points (a row whose neighbours are not planar, e.g. on an
// edge of a box, has none and is not anchored).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pose/camera.h"

namespace haptic::pose {

struct AnchorOptions {
  int half_window_px = 7;        // template (2·7+1)² = 15×15 px
  int max_iterations = 20;       // Gauss-Newton steps
  double max_shift_px = 3.0;     // a match further from the guess is refused
  double max_mean_error = 20.0;  // grey levels, mean |I − T − b|: occluded, refused
  double max_area_change = 4.0;  // the warp scales the area by at most this (or 1/this)
  double min_facing_cos = 0.17;  // the plane at least 10° from edge-on in both views
};

enum class AnchorResult {
  Anchored,  // *out_px is the matched position
  NoPlane,   // the row has no local plane (neighbours not coplanar)
  Unseen,    // edge-on, behind the camera, or the template leaves an image
  Flat,      // no texture to match
  Diverged,  // no convergence, too far from the guess, or too large an error
};

class TrackAnchor {
 public:
  // model_m: the model points (m); each row's local plane is found here.
  explicit TrackAnchor(const std::vector<cv::Point3d> &model_m,
                       const AnchorOptions &options = AnchorOptions());

  void set_options(const AnchorOptions &o) { options_ = o; }
  const AnchorOptions &options() const { return options_; }
  size_t rows() const { return model_m_.size(); }
  bool has_plane(int row) const { return has_plane_[size_t(row)] != 0; }

  // The seed frame: its luma (CV_8UC1, copied into a kept buffer) and where
  // each row is in it; then the pose of that frame. seeded() once both are set.
  void set_seed_image(const cv::Mat &luma);
  void set_seed_position(int row, cv::Point2d px);
  void set_seed_pose(const cv::Matx33d &r, const cv::Vec3d &t_m);
  void reset();  // forgets the seed frame
  bool has_seed_image() const { return have_image_; }
  bool seeded() const { return have_image_ && have_pose_; }
  bool has_seed_position(int row) const { return seed_ok_[size_t(row)] != 0; }

  // Refines `guess_px` (row's tracked position in `luma`, this frame) with
  // the pose (r, t_m) of about this frame and the camera of both frames.
  AnchorResult refine(int row, const cv::Mat &luma, const cv::Matx33d &r, const cv::Vec3d &t_m,
                      const CameraIntrinsics &camera, cv::Point2d guess_px, cv::Point2d *out_px);

 private:
  bool local_affine(int row, const cv::Matx33d &r, const cv::Vec3d &t_m,
                    const CameraIntrinsics &camera, cv::Matx22d *a) const;

  AnchorOptions options_;
  std::vector<cv::Point3d> model_m_;
  std::vector<cv::Vec3d> tangent_u_, tangent_v_, normal_;
  std::vector<unsigned char> has_plane_;
  std::vector<cv::Point2d> seed_px_;
  std::vector<unsigned char> seed_ok_;
  cv::Mat seed_;  // CV_8UC1
  bool have_image_ = false, have_pose_ = false;
  cv::Matx33d seed_r_ = cv::Matx33d::eye();
  cv::Vec3d seed_t_m_;
  // Scratch, sized once: the warped template with a 1 px border, its
  // gradients, the Jacobian rows.
  std::vector<float> template_, gx_, gy_;
};

}  // namespace haptic::pose
