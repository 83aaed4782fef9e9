// The model file reader: what hapticgen writes reads back; every malformed
// file is an error that names the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "cube_points.h"
#include "pose/pose_estimator.h"

using namespace haptic::pose;

namespace {

std::string write_file(const std::string &name, const std::string &text) {
  const std::string path = ::testing::TempDir() + "pose_model_" + name;
  std::ofstream(path) << text;
  return path;
}

// Reads `text` as a model file; returns the error ("" when it was accepted).
std::string error_of(const std::string &name, const std::string &text) {
  ModelFile f;
  std::string error;
  const bool ok = read_model_file(write_file(name, text), &f, &error);
  EXPECT_EQ(ok, error.empty());
  return ok ? std::string() : error;
}

const char *kModel4 =
    "model_points: [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]\n"
    "image_points: [[320, 240], [380, 240], [320, 300], [330, 250]]\n";

}  // namespace

TEST(ModelFile, WhatTheCubeGeneratorWritesReadsBack) {
  const pose_test::Cube cube;
  // (.xml too would be nice, but synth writes a comment with "--", which XML forbids.)
  for (const char *ext : {".yml", ".json"}) {
    const std::string path = ::testing::TempDir() + "pose_cube_model" + ext;
    haptic::synth::write_model_file(path, cube.file);
    ModelFile f;
    std::string error;
    ASSERT_TRUE(read_model_file(path, &f, &error)) << error;
    ASSERT_EQ(f.model_points_m.size(), cube.file.model_points_m.size());
    for (size_t i = 0; i < f.model_points_m.size(); ++i) {
      EXPECT_LT(cv::norm(f.model_points_m[i] - cube.file.model_points_m[i]), 1e-12);
      EXPECT_LT(cv::norm(f.image_points_px[i] - cube.file.image_points_px[i]), 1e-9);
    }
    ASSERT_TRUE(f.focal_length_px.has_value());
    EXPECT_DOUBLE_EQ((*f.focal_length_px)[0], cube.file.focal_length_px);
    EXPECT_DOUBLE_EQ((*f.focal_length_px)[1], cube.file.focal_length_px);
    ASSERT_TRUE(f.principal_point_px.has_value());
    EXPECT_LT(cv::norm(*f.principal_point_px - cube.file.principal_point_px), 1e-12);
    ASSERT_TRUE(f.image_size_px.has_value());
    EXPECT_EQ(*f.image_size_px, cube.file.image_size_px);
  }
}

TEST(ModelFile, PlainSequencesWithoutHeaderAndJson) {
  EXPECT_EQ(error_of("plain.yml", std::string("%YAML:1.0\n") + kModel4), "");
  EXPECT_EQ(error_of("noheader.yml", kModel4), "");
  EXPECT_EQ(error_of("seq.json",
                     "{\"model_points\": [[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,0.1]],"
                     " \"image_points\": [[320,240],[380,240],[320,300],[330,250]],"
                     " \"focal_length\": [500, 510], \"principal_point\": [319.5, 239.5]}"),
            "");
  ModelFile f;
  std::string error;
  ASSERT_TRUE(read_model_file(::testing::TempDir() + "pose_model_seq.json", &f, &error));
  EXPECT_EQ((*f.focal_length_px)[1], 510.0);
  EXPECT_EQ(f.principal_point_px->x, 319.5);
  EXPECT_FALSE(f.image_size_px.has_value());
}

TEST(ModelFile, MalformedFilesNameTheField) {
  const auto has = [](const std::string &error, const std::string &field) {
    return error.find(field) != std::string::npos;
  };
  std::string e;
  ModelFile f;
  EXPECT_FALSE(read_model_file("/nonexistent/dir/model.yml", &f, &e));
  EXPECT_TRUE(has(e, "cannot be opened")) << e;

  e = error_of("garbage.yml", "%YAML:1.0\nmodel_points: [[0, 0\n  image: {{{\n");
  EXPECT_FALSE(e.empty());
  EXPECT_TRUE(has(e, "is not valid YAML (line 3")) << e;  // the header keeps line numbers

  e = error_of("nomodel.yml", "image_points: [[1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: missing")) << e;

  e = error_of("noimage.yml", "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n");
  EXPECT_TRUE(has(e, "image_points: missing")) << e;

  e = error_of("twocols.yml",
               "model_points: [[0, 0], [1, 0], [0, 1], [0, 0]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: row 0 has 2 values, expected 3")) << e;
  e = error_of("row2.yml",
               "model_points: [[0, 0, 0], [1, 0, 0], [0, 1], [0, 0, 1]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e,
                  "pose_model_row2.yml: model_points: row 2 has 2 values, expected 3 (x, y, z "
                  "in metres)"))
      << e;

  e = error_of("text.yml",
               "model_points: [[0, 0, a], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: row 0 holds a value that is not a number")) << e;

  e = error_of("three.yml",
               "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: has 3 points; pose needs at least 4")) << e;

  e = error_of("mismatch.yml",
               "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2], [3, 4]]\n");
  EXPECT_TRUE(has(e, "image_points: has 5 rows, model_points 4")) << e;

  e = error_of("nan.yml",
               "model_points: [[0, 0, 0], [1, 0, .nan], [0, 1, 0], [0, 0, 1]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: row 1 is not finite")) << e;

  e = error_of("naninf.yml",
               "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [.inf, 2]]\n");
  EXPECT_TRUE(has(e, "image_points: row 3 is not finite")) << e;

  e = error_of("matrixshape.yml",
               "%YAML:1.0\nmodel_points: !!opencv-matrix\n  rows: 3\n  cols: 4\n  dt: d\n"
               "  data: [0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: is 3×4, expected N×3")) << e;

  e = error_of("scalar.yml", "model_points: 3\nimage_points: [[1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: is neither a matrix nor a sequence")) << e;

  e = error_of("line.yml",
               "model_points: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: the points lie on one line")) << e;

  e = error_of("same.yml",
               "model_points: [[1, 1, 1], [1, 1, 1], [1, 1, 1], [1, 1, 1]]\n"
               "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n");
  EXPECT_TRUE(has(e, "model_points: all points coincide")) << e;

  const std::string m4(kModel4);
  e = error_of("f0.yml", m4 + "focal_length: 0\n");
  EXPECT_TRUE(has(e, "focal_length: must be finite and > 0")) << e;
  e = error_of("f3.yml", m4 + "focal_length: [1, 2, 3]\n");
  EXPECT_TRUE(has(e, "focal_length: expected a sequence of 2 numbers")) << e;
  e = error_of("fnan.yml", m4 + "focal_length: .nan\n");
  EXPECT_TRUE(has(e, "focal_length: must be finite")) << e;
  e = error_of("c1.yml", m4 + "principal_point: 320\n");
  EXPECT_TRUE(has(e, "principal_point: is one number, expected 2")) << e;
  e = error_of("cs.yml", m4 + "principal_point: [320, x]\n");
  EXPECT_TRUE(has(e, "principal_point: holds a value that is not a number")) << e;
  e = error_of("s.yml", m4 + "image_size: [640.5, 480]\n");
  EXPECT_TRUE(has(e, "image_size: must be [width, height]")) << e;
  e = error_of("s0.yml", m4 + "image_size: [0, 480]\n");
  EXPECT_TRUE(has(e, "image_size")) << e;
  // The file name is in the message too.
  EXPECT_TRUE(has(e, "pose_model_s0.yml")) << e;
}

TEST(ModelFile, IntrinsicsDefaultsAndScaling) {
  ModelFile f;
  const CameraIntrinsics d = intrinsics_for_stream(f, cv::Size(640, 480));
  EXPECT_EQ(d.fx_px, 640.0);
  EXPECT_EQ(d.fy_px, 640.0);
  EXPECT_EQ(d.principal_point_px, cv::Point2d(319.5, 239.5));

  f.focal_length_px = cv::Vec2d(576, 576);
  f.principal_point_px = cv::Point2d(319.5, 239.5);
  const CameraIntrinsics same = intrinsics_for_stream(f, cv::Size(640, 480));
  EXPECT_EQ(same.fx_px, 576.0);
  EXPECT_EQ(same.principal_point_px, cv::Point2d(319.5, 239.5));
  // Without image_size the file's values are taken as they are.
  EXPECT_EQ(intrinsics_for_stream(f, cv::Size(320, 240)).fx_px, 576.0);
  // With it, a stream scaled to half size gets half the focal length, and the
  // image centre stays the image centre.
  f.image_size_px = cv::Size(640, 480);
  const CameraIntrinsics half = intrinsics_for_stream(f, cv::Size(320, 240));
  EXPECT_DOUBLE_EQ(half.fx_px, 288.0);
  EXPECT_DOUBLE_EQ(half.fy_px, 288.0);
  EXPECT_DOUBLE_EQ(half.principal_point_px.x, 159.5);
  EXPECT_DOUBLE_EQ(half.principal_point_px.y, 119.5);
  const cv::Matx33d k = half.matrix();
  EXPECT_EQ(k(0, 0), 288.0);
  EXPECT_EQ(k(1, 2), 119.5);
  EXPECT_EQ(k(2, 2), 1.0);
}

namespace {

std::string slurp(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

// What cv::FileStorage writes and users write by hand, in its several forms.
TEST(ModelFile, OpenCvMatricesInYamlAndJsonRead) {
  const std::string image = "image_points: [[320, 240], [380, 240], [320, 300], [330, 250]]\n";
  // As cv::FileStorage writes it: header, "---", tag, dt, data over lines, "576.".
  EXPECT_EQ(error_of("cv.yml",
                     "%YAML:1.0\n---\n# a comment\nmodel_points: !!opencv-matrix\n   rows: 4\n"
                     "   cols: 3\n   dt: d\n   data: [ 0., 0., 0., 1.0000000000000001e-01, 0.,\n"
                     "       0., 0., 1.0e-01, 0., 0., 0., 1.e-01 ]\n" +
                         image + "focal_length: 576.\n"),
            "");
  ModelFile f;
  std::string error;
  ASSERT_TRUE(read_model_file(::testing::TempDir() + "pose_model_cv.yml", &f, &error)) << error;
  EXPECT_EQ(f.model_points_m[1], cv::Point3d(0.1, 0, 0));
  EXPECT_EQ((*f.focal_length_px)[0], 576.0);
  // The standard YAML directive, a byte-order mark, no tag (OpenCV needs none).
  EXPECT_EQ(error_of("std.yml",
                     "\xEF\xBB\xBF%YAML 1.1\n---\nmodel_points:\n  rows: 4\n  cols: 3\n  dt: d\n"
                     "  data: [0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1]\n" +
                         image),
            "");
  // N×1 with 3 channels (a vector of cv::Point3d) is N×3.
  EXPECT_EQ(error_of("3d.yml",
                     "model_points: !!opencv-matrix\n  rows: 4\n  cols: 1\n  dt: \"3d\"\n"
                     "  data: [0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1]\n" +
                         image),
            "");
  // Element types as OpenCV stores them: float rounds to float, int to whole.
  EXPECT_EQ(error_of("f.yml",
                     "model_points: !!opencv-matrix\n  rows: 4\n  cols: 3\n  dt: f\n"
                     "  data: [0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1]\n"
                     "image_points: !!opencv-matrix\n  rows: 4\n  cols: 2\n  dt: i\n"
                     "  data: [320.4, 240, 380, 240, 320, 300, 330, 249.6]\n"),
            "");
  ASSERT_TRUE(read_model_file(::testing::TempDir() + "pose_model_f.yml", &f, &error)) << error;
  EXPECT_EQ(f.model_points_m[1].x, double(0.1f));
  EXPECT_EQ(f.image_points_px[0].x, 320.0);
  EXPECT_EQ(f.image_points_px[3].y, 250.0);
  // OpenCV's JSON form, with the comment it writes.
  EXPECT_EQ(
      error_of("cv.json",
               "{\n    // a comment\n    \"model_points\": {\n"
               "        \"type_id\": \"opencv-matrix\", \"rows\": 4, \"cols\": 3,\n"
               "        \"dt\": \"d\", \"data\": [ 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1 ]\n"
               "    },\n    \"image_points\": [[320, 240], [380, 240], [320, 300], [330, "
               "250]],\n    \"image_size\": [ 640, 480 ]\n}\n"),
      "");
}

TEST(ModelFile, MalformedMatricesNameWhatIsWrong) {
  const auto has = [](const std::string &error, const std::string &field) {
    return error.find(field) != std::string::npos;
  };
  const std::string image = "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n";
  // Found by fuzzing: a huge declared shape is refused before anything is sized by it.
  std::string e = error_of("huge.yml",
                           "model_points: !!opencv-matrix\n  rows: 1000000000\n  cols: 3\n"
                           "  dt: d\n  data: [0]\n" +
                               image);
  EXPECT_TRUE(has(e, "model_points: an opencv-matrix needs whole rows (0..100000)")) << e;
  e = error_of("short.yml",
               "model_points: !!opencv-matrix\n  rows: 4\n  cols: 3\n  dt: d\n"
               "  data: [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]\n" +
                   image);
  EXPECT_TRUE(has(e,
                  "model_points: data holds 11 numbers, rows × cols × channels = 4 × 3 × 1 "
                  "needs 12"))
      << e;
  e = error_of(
      "dt.yml",
      "model_points: !!opencv-matrix\n  rows: 4\n  cols: 3\n  dt: q\n  data: []\n" + image);
  EXPECT_TRUE(has(e, "model_points: an opencv-matrix needs dt")) << e;
  e = error_of("datatext.yml",
               "model_points: !!opencv-matrix\n  rows: 4\n  cols: 3\n  dt: d\n"
               "  data: [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, \"1\"]\n" +
                   image);
  EXPECT_TRUE(has(e, "model_points: data value 11 is not a number: \"1\"")) << e;
  e = error_of("nd.yml", "model_points: !!opencv-nd-matrix\n  sizes: [4, 3]\n" + image);
  EXPECT_TRUE(has(e, "model_points: a map that is not an opencv-matrix")) << e;
  e = error_of("jsonmap.json",
               "{\"model_points\": {\"rows\": 4}, \"image_points\": [[1, 2], [1, 2], [1, 2], "
               "[1, 2]]}");
  EXPECT_TRUE(has(e, "model_points: an opencv-matrix needs whole rows")) << e;
}

TEST(ModelFile, DocumentsOutsideTheFormatAreRefusedWithASentence) {
  const auto has = [](const std::string &error, const std::string &field) {
    return error.find(field) != std::string::npos;
  };
  std::string e =
      error_of("m.xml", "<?xml version=\"1.0\"?>\n<opencv_storage>\n</opencv_storage>\n");
  EXPECT_TRUE(has(e, "looks like XML, which is not read: write the model file as YAML or JSON"))
      << e;
  e = error_of("bad.json", "{\"model_points\": [[0, 0, 0],\n [1, 0 0]]}");
  EXPECT_TRUE(has(e, "is not valid JSON (parse error at line 2")) << e;
  e = error_of("alias.yml", std::string(kModel4) + "focal_length: &f 500\nfx: *f\n");
  EXPECT_TRUE(has(e, "uses an alias (*f), which a model file cannot")) << e;
  e = error_of("twice.yml", std::string(kModel4) + "model_points: [[0, 0, 0]]\n");
  EXPECT_TRUE(has(e, "the key \"model_points\" appears twice in the top level (line 3)")) << e;
  e = error_of("twice.json", "{\"a\": {\"b\": 1, \"b\": 2}}");
  EXPECT_TRUE(has(e, "the key \"b\" appears twice in a")) << e;
  e = error_of("docs.yml", std::string("---\n") + kModel4 + "---\n" + kModel4);
  EXPECT_TRUE(has(e, "holds more than one YAML document (line 4)")) << e;
  e = error_of("seq.yml", "- 1\n- 2\n");
  EXPECT_TRUE(has(e, "must be a map with model_points and image_points at the top level")) << e;
  e = error_of("blank.yml", " \n\t\n");
  EXPECT_TRUE(has(e, "is empty")) << e;
  e = error_of("latin1.yml", std::string(kModel4) + "# Ma\xDF in m\n");
  EXPECT_TRUE(has(e, "is not valid YAML (byte ")) << e;
  EXPECT_TRUE(has(e, "a model file must be UTF-8 text")) << e;
  e = error_of("key.yml", std::string(kModel4) + "? [1, 2]\n: 3\n");
  EXPECT_TRUE(has(e, "has a map key that is not text (line 3)")) << e;
  // A refusal leaves nothing half-read behind.
  ModelFile f;
  ASSERT_FALSE(read_model_file(::testing::TempDir() + "pose_model_c1.yml", &f, &e));
  EXPECT_TRUE(f.model_points_m.empty());
  EXPECT_TRUE(f.image_points_px.empty());
}

// The inputs that made OpenCV 4.6's parser loop forever or crash, and
// adversarial ones for the tree: each gives a sentence at once.
TEST(ModelFile, AdversarialInputsEndWithAMessage) {
  const auto has = [](const std::string &error, const std::string &field) {
    return error.find(field) != std::string::npos;
  };
  const char *root = std::getenv("HAPTIC_SOURCE_ROOT");  // set by tests/meson.build
  ASSERT_NE(root, nullptr);
  const std::string corpus = std::string(root) + "/tests/fuzz/corpus/model_file/";
  for (const char *name :
       {"hang-opencv-yaml-parser.yml", "crash-52091b6646c558b7c0b74132e02ebc36fe23a6bb",
        "crash-c1bf396b7dd9f67d84670982b8abbf6e35ec0f50"}) {
    const std::string text = slurp(corpus + name);
    ASSERT_FALSE(text.empty()) << name;
    EXPECT_FALSE(error_of(name, text).empty()) << name;
  }
  std::string e = error_of("deep.yml", "model_points: " + std::string(100000, '['));
  EXPECT_TRUE(has(e, "nests maps and sequences deeper than 32 levels")) << e;
  e = error_of("deep.json", "{\"model_points\": " + std::string(100000, '[') + "}");
  EXPECT_TRUE(has(e, "nests maps and sequences deeper than 32 levels")) << e;
  std::string many = "model_points: [";
  for (int i = 0; i < (1 << 20); ++i) many += "0,";
  e = error_of("many.yml", many + "0]\n");
  EXPECT_TRUE(has(e, "holds more than 1048576 values")) << e;
  // A file that never ends is refused, not read forever.
  ModelFile f;
  EXPECT_FALSE(read_model_file("/dev/zero", &f, &e));
  EXPECT_TRUE(has(e, "/dev/zero: is larger than 16 MiB")) << e;
}

TEST(ModelFile, NumbersReadAsYamlAndOpenCvWriteThem) {
  const std::string image = "image_points: [[1, 2], [3, 4], [5, 6], [7, 8]]\n";
  EXPECT_EQ(error_of("numbers.yml",
                     "model_points: [[.5, 5., -.5e1], [+1, 1e-400, 0], [0, 1E2, 0], [0, 0, 1]]\n" +
                         image),
            "");
  ModelFile f;
  std::string e;
  ASSERT_TRUE(read_model_file(::testing::TempDir() + "pose_model_numbers.yml", &f, &e)) << e;
  EXPECT_EQ(f.model_points_m[0], cv::Point3d(0.5, 5.0, -5.0));
  EXPECT_EQ(f.model_points_m[1], cv::Point3d(1.0, 0.0, 0.0));
  EXPECT_EQ(f.model_points_m[2].y, 100.0);
  e = error_of("big.yml",
               "model_points: [[0, 0, 0], [1e400, 0, 0], [0, 1, 0], [0, 0, 1]]\n" + image);
  EXPECT_NE(e.find("model_points: row 1 is not finite"), std::string::npos) << e;
  for (const char *text : {"+-1", "0x10", "'1'", "\"1\"", "1_0", "1e", "inf", "nan"}) {
    e = error_of("nan.yml", std::string("model_points: [[0, 0, 0], [") + text +
                                ", 0, 0], [0, 1, 0], [0, 0, 1]]\n" + image);
    EXPECT_NE(e.find("model_points: row 1 holds a value that is not a number"), std::string::npos)
        << text << ": " << e;
  }
}

TEST(ModelFile, SeededPointsFromAnotherFileAreCountedAndTheWorstNamed) {
  ModelFile file;
  file.image_points_px = {{10, 10}, {20, 10}, {20, 20}, {10, 20}};
  // The same file's points, as a tracker stores them (float px): no difference.
  const std::vector<SeededPoint> same = {{0, {10.2, 9.9}}, {1, {20, 10}}, {3, {10, 20.4}}};
  const SeedComparison ok = compare_seeded_points(file, same);
  EXPECT_FALSE(ok.differ());
  EXPECT_EQ(ok.seeded, 3);
  EXPECT_EQ(ok.worst, -1);
  // One point 8 px off, one a little off, one NaN: the NaN and the 8 px one
  // count as moved, the 8 px one is the worst named.
  const std::vector<SeededPoint> moved = {{0, {18, 10}}, {1, {20.5, 10}}, {2, {std::nan(""), 20}}};
  const SeedComparison m = compare_seeded_points(file, moved);
  EXPECT_TRUE(m.differ());
  EXPECT_EQ(m.moved, 2);
  EXPECT_EQ(m.worst, 0);
  EXPECT_DOUBLE_EQ(m.worst_px, 8.0);
  // Ids the file has no row for.
  const std::vector<SeededPoint> beyond = {{0, {10, 10}}, {7, {1, 1}}};
  const SeedComparison b = compare_seeded_points(file, beyond);
  EXPECT_TRUE(b.differ());
  EXPECT_EQ(b.beyond_rows, 1);
  EXPECT_EQ(b.max_id, 7u);
}
