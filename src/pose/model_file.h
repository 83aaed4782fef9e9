// The model file of the 6DOF scene (thesis 3.3.1: POSIT needs a known model
// with its 2D-3D correspondences): the object's points and where they are
// in the first frame, and optionally the camera.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace haptic::pose {

// What the model file holds: row i of image_points is row i of model_points
// seen in the first frame; a featuretrack with this file tracks exactly those
// points, with track id = row.
struct ModelFile {
  std::vector<cv::Point3d> model_points_m;   // object frame, metres
  std::vector<cv::Point2d> image_points_px;  // first frame, px
  std::optional<cv::Vec2d> focal_length_px;  // (fx, fy)
  std::optional<cv::Point2d> principal_point_px;
  std::optional<cv::Size> image_size_px;  // the image the values above refer to
};

// Reads a model file, YAML or JSON (told apart by content: JSON starts with
// "{"), with the fields
//   model_points     N×3 matrix, metres: an opencv-matrix (rows, cols, dt,
//                    data) or a sequence of N rows [x, y, z]; N ≥ 4, finite;
//   image_points     N×2 matrix, px, the same N rows; all finite;
//   focal_length     optional, px: one number f (fx = fy = f) or [fx, fy], > 0;
//   principal_point  optional, px: [cx, cy];
//   image_size       optional, px: [width, height], whole numbers ≥ 1.
// YAML as cv::FileStorage writes it ("%YAML:1.0" first line, !!opencv-matrix)
// reads, as does plain YAML without the header; JSON may hold the comments
// cv::FileStorage writes. XML is refused with a sentence naming the formats.
// Returns false with *out empty and *error a sentence that names the file,
// the field and the place in it ("cube.yml: model_points: row 2 has 2 values,
// expected 3 (x, y, z in metres)").
// Also refused: model points that are all coincident or collinear (no pose
// can be found from them). Coplanar points are accepted (see the fallbacks
// in pose_estimator.h).
//
// Why this reader cannot hang: it parses on the calling thread with libyaml's
// event parser or nlohmann/json's SAX parser, each a single forward pass over
// the bytes that stops at the first error, and builds the document from their
// events with bounded nesting (32 levels), a bounded count of values and a
// bounded file size (read in chunks, so /dev/zero too is refused); the field
// reader then walks that finite tree once. tests/fuzz runs it under
// libFuzzer, where every input finishes in milliseconds.
bool read_model_file(const std::string &path, ModelFile *out, std::string *error);

// A point a tracker started from its own model file: id = row of that file,
// position in px in the first frame.
struct SeededPoint {
  uint32_t id = 0;
  cv::Point2d position_px;
};

// How the points a tracker seeded in its first frame compare with this
// file's image_points: two elements given different model files (featuretrack
// seeds its file's points with id = row; posit-pose reads its own file).
struct SeedComparison {
  int seeded = 0;         // points compared
  int beyond_rows = 0;    // ids the file has no row for
  uint32_t max_id = 0;    // largest id seeded
  int moved = 0;          // further than the tolerance from the file's point
  int worst = -1;         // index into the seeded points of the largest distance, or -1
  double worst_px = 0.0;  // that distance (px)
  bool differ() const { return beyond_rows > 0 || moved > 0; }
};

// tolerance_px: float px in a meta and a rounded file differ by less than 1 px.
SeedComparison compare_seeded_points(const ModelFile &file, const std::vector<SeededPoint> &seeded,
                                     double tolerance_px = 1.0);

}  // namespace haptic::pose
