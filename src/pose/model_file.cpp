#include "pose/model_file.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/calib3d.hpp>

#include "pose/posit.h"

namespace haptic::pose {

namespace {

bool is_number(const cv::FileNode &n) {
  return n.isInt() || n.isReal();
}

// An opencv-matrix map node into *m. The declared shape is checked before
// OpenCV allocates it: found by fuzzing, "rows: 1000000000" would otherwise
// ask for gigabytes.
bool read_matrix_node(const cv::FileNode &node, cv::Mat *m, std::string *why) {
  constexpr int kMaxRows = 100000;
  const cv::FileNode rows_node = node["rows"], cols_node = node["cols"];
  if (!rows_node.isInt() || !cols_node.isInt() || int(rows_node) < 0 || int(rows_node) > kMaxRows ||
      int(cols_node) < 1 || int(cols_node) > 16) {
    *why =
        "an opencv-matrix needs whole rows (0.." + std::to_string(kMaxRows) + ") and cols (1..16)";
    return false;
  }
  try {
    node >> *m;
  } catch (const cv::Exception &e) {
    *why = "not a readable matrix (" + e.err + ")";
    return false;
  }
  return true;
}

// Reads `name` as an N×cols matrix of numbers, from an opencv-matrix or a
// sequence of rows. On failure *why says what is wrong (without the name).
bool read_rows(const cv::FileNode &node, int cols, cv::Mat *out, std::string *why) {
  cv::Mat m;
  if (node.isMap()) {
    if (!read_matrix_node(node, &m, why)) return false;
    if (m.empty()) {
      *why = "a map that is not an opencv-matrix";
      return false;
    }
    if (m.channels() == cols && m.cols == 1) m = m.reshape(1);
    if (m.channels() != 1 || m.cols != cols) {
      std::ostringstream s;
      s << "is " << m.rows << "×" << m.cols;
      if (m.channels() != 1) s << " with " << m.channels() << " channels";
      s << ", expected N×" << cols;
      *why = s.str();
      return false;
    }
    m.convertTo(*out, CV_64F);
    return true;
  }
  if (!node.isSeq()) {
    *why = "is neither a matrix nor a sequence of rows";
    return false;
  }
  m.create(int(node.size()), cols, CV_64F);
  int r = 0;
  for (auto it = node.begin(); it != node.end(); ++it, ++r) {
    const cv::FileNode row = *it;
    if (!row.isSeq() || int(row.size()) != cols) {
      std::ostringstream s;
      s << "row " << r << " has " << (row.isSeq() ? row.size() : 1) << " value"
        << (row.isSeq() && row.size() == 1 ? "" : "s") << ", expected " << cols;
      *why = s.str();
      return false;
    }
    int c = 0;
    for (auto jt = row.begin(); jt != row.end(); ++jt, ++c) {
      if (!is_number(*jt)) {
        *why = "row " + std::to_string(r) + " holds a value that is not a number";
        return false;
      }
      m.at<double>(r, c) = double(*jt);
    }
  }
  *out = m;
  return true;
}

// A node holding `count` numbers: a sequence, an opencv-matrix, or (count 1
// or `scalar_ok`) a single number. Returns false with *why.
bool read_numbers(const cv::FileNode &node, int count, bool scalar_ok, std::vector<double> *out,
                  std::string *why) {
  out->clear();
  if (is_number(node)) {
    if (!scalar_ok) {
      *why = "is one number, expected " + std::to_string(count);
      return false;
    }
    out->push_back(double(node));
    return true;
  }
  cv::Mat m;
  if (node.isMap()) {
    if (!read_matrix_node(node, &m, why)) return false;
    if (int(m.total() * m.channels()) != count) {
      *why = "holds " + std::to_string(m.total() * m.channels()) + " numbers, expected " +
             std::to_string(count);
      return false;
    }
    m = m.reshape(1, 1);
    m.convertTo(m, CV_64F);
    for (int i = 0; i < count; ++i) out->push_back(m.at<double>(0, i));
    return true;
  }
  if (!node.isSeq() || int(node.size()) != count) {
    *why = "expected a sequence of " + std::to_string(count) + " numbers";
    return false;
  }
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!is_number(*it)) {
      *why = "holds a value that is not a number";
      return false;
    }
    out->push_back(double(*it));
  }
  return true;
}

bool all_finite(const std::vector<double> &v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

namespace {
bool read_model_fields(const cv::FileStorage &fs, const std::string &path, ModelFile *out,
                       std::string *error);
}  // namespace

bool read_model_file(const std::string &path, ModelFile *out, std::string *error) {
  auto fail = [&](const std::string &field, const std::string &what) {
    *error = path + ": " + (field.empty() ? "" : field + ": ") + what;
    return false;
  };
  *out = ModelFile();
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return fail("", "cannot be opened for reading");
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  // OpenCV wants YAML to start with "%YAML:1.0"; a hand-written file often
  // does not, so supply the header when the text is neither XML nor JSON.
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return fail("", "is empty");
  if (text[first] != '%' && text[first] != '<' && text[first] != '{') text = "%YAML:1.0\n" + text;
  // OpenCV 4.6's YAML parser loops forever on some malformed input (found by
  // fuzzing: tests/fuzz/corpus/model_file/hang-*). Parse on a worker thread
  // and give up after a deadline: a bad file must stop the pipeline with a
  // message, never hang it. (A parse that hangs keeps its thread; it is
  // detached and owns its own state.)
  struct Parse {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false;
    bool opened = false;
    std::string error;
    cv::FileStorage fs;
  };
  auto parse = std::make_shared<Parse>();
  std::thread([parse, text = std::move(text)] {
    bool opened = false;
    std::string err;
    try {
      opened = parse->fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    } catch (const cv::Exception &e) {
      err = e.err;
    } catch (const std::exception &e) {
      err = e.what();  // found by fuzzing: the parser can throw std::length_error
    }
    std::lock_guard<std::mutex> g(parse->mutex);
    parse->opened = opened;
    parse->error = err;
    parse->done = true;
    parse->done_cv.notify_all();
  }).detach();
  {
    std::unique_lock<std::mutex> g(parse->mutex);
    if (!parse->done_cv.wait_for(g, std::chrono::seconds(2), [&] { return parse->done; }))
      return fail("", "could not be parsed (OpenCV's parser did not finish within 2 s)");
  }
  if (!parse->opened)
    return fail("", "is not a valid OpenCV YAML/JSON/XML file" +
                        (parse->error.empty() ? std::string() : " (" + parse->error + ")"));
  const cv::FileStorage &fs = parse->fs;
  // Found by fuzzing (tests/fuzz): a top level that is not a map makes
  // FileStorage::operator[] throw; so can odd node types further down.
  if (!fs.root().isMap())
    return fail("", "must be a map with model_points and image_points at the top level");
  try {
    return read_model_fields(fs, path, out, error);
  } catch (const cv::Exception &e) {
    *out = ModelFile();
    return fail("", "could not be read (" + e.err + ")");
  } catch (const std::exception &e) {
    *out = ModelFile();
    return fail("", std::string("could not be read (") + e.what() + ")");
  }
}

namespace {

bool read_model_fields(const cv::FileStorage &fs, const std::string &path, ModelFile *out,
                       std::string *error) {
  auto fail = [&](const std::string &field, const std::string &what) {
    *error = path + ": " + (field.empty() ? "" : field + ": ") + what;
    return false;
  };
  cv::Mat model, image;
  std::string why;
  const cv::FileNode model_node = fs["model_points"];
  if (model_node.empty() || model_node.isNone())
    return fail("model_points", "missing (N×3 model points in metres)");
  if (!read_rows(model_node, 3, &model, &why)) return fail("model_points", why);
  const cv::FileNode image_node = fs["image_points"];
  if (image_node.empty() || image_node.isNone())
    return fail("image_points", "missing (N×2 image points in px, first frame)");
  if (!read_rows(image_node, 2, &image, &why)) return fail("image_points", why);

  if (model.rows < 4)
    return fail("model_points", "has " + std::to_string(model.rows) +
                                    " points; pose needs at least 4 (not coplanar for posit)");
  if (image.rows != model.rows)
    return fail("image_points", "has " + std::to_string(image.rows) + " rows, model_points " +
                                    std::to_string(model.rows) + ": row i must match row i");
  for (int r = 0; r < model.rows; ++r) {
    const double *m = model.ptr<double>(r), *p = image.ptr<double>(r);
    if (!std::isfinite(m[0]) || !std::isfinite(m[1]) || !std::isfinite(m[2]))
      return fail("model_points", "row " + std::to_string(r) + " is not finite (NaN or inf)");
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
      return fail("image_points", "row " + std::to_string(r) + " is not finite (NaN or inf)");
    out->model_points_m.emplace_back(m[0], m[1], m[2]);
    out->image_points_px.emplace_back(p[0], p[1]);
  }
  switch (classify_point_geometry(out->model_points_m)) {
    case PointGeometry::Coincident:
      return fail("model_points", "all points coincide: no pose can be found from them");
    case PointGeometry::Collinear:
      return fail("model_points",
                  "the points lie on one line: the rotation about it cannot be found");
    default:
      break;
  }

  std::vector<double> v;
  const cv::FileNode f = fs["focal_length"];
  if (!f.empty() && !f.isNone()) {
    if (!read_numbers(f, 2, true, &v, &why)) return fail("focal_length", why);
    if (v.size() == 1) v.push_back(v[0]);
    if (!all_finite(v) || !(v[0] > 0.0) || !(v[1] > 0.0))
      return fail("focal_length", "must be finite and > 0 (px)");
    out->focal_length_px = cv::Vec2d(v[0], v[1]);
  }
  const cv::FileNode c = fs["principal_point"];
  if (!c.empty() && !c.isNone()) {
    if (!read_numbers(c, 2, false, &v, &why)) return fail("principal_point", why);
    if (!all_finite(v)) return fail("principal_point", "must be finite (px)");
    out->principal_point_px = cv::Point2d(v[0], v[1]);
  }
  const cv::FileNode s = fs["image_size"];
  if (!s.empty() && !s.isNone()) {
    if (!read_numbers(s, 2, false, &v, &why)) return fail("image_size", why);
    if (!all_finite(v) || !(v[0] >= 1.0) || !(v[1] >= 1.0) || v[0] > 1e6 || v[1] > 1e6 ||
        v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
      return fail("image_size", "must be [width, height], whole numbers of px ≥ 1");
    out->image_size_px = cv::Size(int(v[0]), int(v[1]));
  }
  return true;
}

}  // namespace

}  // namespace haptic::pose
