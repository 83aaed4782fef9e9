#include "pose/pose_estimator.h"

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

#include "pose/euler.h"

namespace haptic::pose {

// --- the model file --------------------------------------------------------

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

// --- the camera ------------------------------------------------------------------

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

// --- the estimator ---------------------------------------------------------------

const char *pose_method_name(PoseMethod m) {
  switch (m) {
    case PoseMethod::Posit:
      return "posit";
    case PoseMethod::Epnp:
      return "epnp";
    case PoseMethod::Sqpnp:
      return "sqpnp";
    case PoseMethod::Iterative:
      return "iterative";
    case PoseMethod::Ippe:
      return "ippe";
  }
  return "?";
}

const char *pose_status_name(PoseStatus s) {
  switch (s) {
    case PoseStatus::Ok:
      return "ok";
    case PoseStatus::TooFewPoints:
      return "fewer than 4 tracked model points";
    case PoseStatus::Coincident:
      return "the tracked model points coincide";
    case PoseStatus::Collinear:
      return "the tracked model points are collinear";
    case PoseStatus::BehindCamera:
      return "the pose puts a model point behind the camera";
    case PoseStatus::SolverFailed:
      return "the solver found no pose";
  }
  return "?";
}

PoseEstimator::PoseEstimator(const std::vector<cv::Point3d> &model_m,
                             const CameraIntrinsics &camera, const PoseEstimatorOptions &options)
    : model_m_(model_m),
      camera_(camera),
      camera_matrix_(camera.matrix()),
      options_(options),
      used_(model_m.size(), 0) {
  frame_model_m_.reserve(model_m.size());
  frame_image_px_.reserve(model_m.size());
  frame_image_normalized_.reserve(model_m.size());
}

void PoseEstimator::reset() {
  have_previous_ = false;
  estimate_ = PoseEstimate();
}

void PoseEstimator::begin_frame() {
  std::fill(used_.begin(), used_.end(), 0);
  frame_model_m_.clear();
  frame_image_px_.clear();
  frame_image_normalized_.clear();
}

bool PoseEstimator::add_point(int row, cv::Point2d p) {
  if (row < 0 || size_t(row) >= model_m_.size() || used_[row] || !std::isfinite(p.x) ||
      !std::isfinite(p.y))
    return false;
  used_[row] = 1;
  frame_model_m_.push_back(model_m_[row]);
  frame_image_px_.push_back(p);
  frame_image_normalized_.emplace_back((p.x - camera_.principal_point_px.x) / camera_.fx_px,
                                       (p.y - camera_.principal_point_px.y) / camera_.fy_px);
  return true;
}

bool PoseEstimator::solve_pnp(PoseMethod method) {
  int flags = cv::SOLVEPNP_SQPNP;
  bool guess = false;
  switch (method) {
    case PoseMethod::Epnp:
      flags = cv::SOLVEPNP_EPNP;
      break;
    case PoseMethod::Sqpnp:
      flags = cv::SOLVEPNP_SQPNP;
      break;
    case PoseMethod::Iterative:
      flags = cv::SOLVEPNP_ITERATIVE;
      guess = have_previous_;  // start from the last frame's pose
      break;
    case PoseMethod::Ippe:
      flags = cv::SOLVEPNP_IPPE;
      break;
    case PoseMethod::Posit:
      return false;
  }
  cv::Vec3d rvec, tvec;
  if (guess) {
    cv::Rodrigues(previous_rotation_, rvec);
    tvec = previous_tvec_m_;
  }
  bool ok = false;
  try {
    ok = cv::solvePnP(frame_model_m_, frame_image_px_, camera_matrix_, cv::noArray(), rvec, tvec,
                      guess, flags);
  } catch (const cv::Exception &) {
    ok = false;  // e.g. IPPE on points that are not planar enough for its own test
  }
  if (!ok) return false;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(rvec[i]) || !std::isfinite(tvec[i])) return false;
  cv::Rodrigues(rvec, estimate_.rotation);
  estimate_.translation_m = tvec;
  estimate_.method_used = method;
  return true;
}

// Which solvers to try, in order, for a method and the points' geometry. The
// first that yields a finite pose with every used point in front of the
// camera wins. Measured with OpenCV 4.6 on the cube's faces (tests/pose):
// SQPnP and EPnP return wrong poses (10°-140° off, px of reprojection error)
// for exactly coplanar points where IPPE and the iterative solver are exact,
// so coplanar points go to IPPE whatever the method but iterative. SQPnP
// fails outright on a cube a couple of px wide (30 m away): the iterative
// solver is the last resort.
int PoseEstimator::solver_chain(PoseMethod method, bool coplanar, PoseMethod chain[3]) {
  int n = 0;
  if (coplanar) {
    if (method == PoseMethod::Iterative) {
      chain[n++] = PoseMethod::Iterative;
      chain[n++] = PoseMethod::Ippe;
    } else {
      chain[n++] = PoseMethod::Ippe;
      chain[n++] = PoseMethod::Iterative;
    }
    return n;
  }
  switch (method) {
    case PoseMethod::Posit:
      chain[n++] = PoseMethod::Posit;
      chain[n++] = PoseMethod::Sqpnp;
      chain[n++] = PoseMethod::Iterative;
      break;
    case PoseMethod::Iterative:
      chain[n++] = PoseMethod::Iterative;
      chain[n++] = PoseMethod::Sqpnp;
      break;
    case PoseMethod::Ippe:  // for planar points only
      chain[n++] = PoseMethod::Sqpnp;
      chain[n++] = PoseMethod::Iterative;
      break;
    case PoseMethod::Epnp:
    case PoseMethod::Sqpnp:
      chain[n++] = method;
      chain[n++] = PoseMethod::Iterative;
      break;
  }
  return n;
}

bool PoseEstimator::attempt(PoseMethod method) {
  PoseEstimate &e = estimate_;
  e.method_used = method;
  e.refined = false;
  bool solved = false;
  if (method == PoseMethod::Posit) {
    e.posit_status = posit(frame_model_m_, frame_image_normalized_, options_.posit, &posit_result_,
                           &posit_workspace_);
    if (e.posit_status == PositStatus::Ok) {
      e.rotation = posit_result_.rotation;
      e.translation_m = posit_result_.translation_m;
      solved = true;
    }
  } else {
    solved = solve_pnp(method);
  }
  if (!solved) {
    e.status = PoseStatus::SolverFailed;
    return false;
  }
  if (options_.refine) {
    cv::Vec3d rvec, tvec = e.translation_m;
    cv::Rodrigues(e.rotation, rvec);
    try {
      cv::solvePnPRefineLM(frame_model_m_, frame_image_px_, camera_matrix_, cv::noArray(), rvec,
                           tvec);
      bool finite = true;
      for (int i = 0; i < 3; ++i)
        finite = finite && std::isfinite(rvec[i]) && std::isfinite(tvec[i]);
      if (finite) {
        cv::Rodrigues(rvec, e.rotation);
        e.translation_m = tvec;
        e.refined = true;
      }
    } catch (const cv::Exception &) {
      // keep the unrefined pose
    }
  }
  evaluate();
  return e.status == PoseStatus::Ok;
}

const PoseEstimate &PoseEstimator::estimate() {
  PoseEstimate &e = estimate_;
  e = PoseEstimate();
  e.n_points = int(frame_model_m_.size());
  e.method_used = options_.method;
  e.geometry = classify_point_geometry(frame_model_m_, options_.posit.planarity_ratio);
  switch (e.geometry) {
    case PointGeometry::TooFew:
      e.status = PoseStatus::TooFewPoints;
      return e;
    case PointGeometry::Coincident:
      e.status = PoseStatus::Coincident;
      return e;
    case PointGeometry::Collinear:
      e.status = PoseStatus::Collinear;
      return e;
    case PointGeometry::General:
    case PointGeometry::Coplanar:
      break;
  }
  if (options_.method == PoseMethod::Posit && e.geometry == PointGeometry::Coplanar)
    e.posit_status = PositStatus::Coplanar;

  PoseMethod chain[3];
  const int n = solver_chain(options_.method, e.geometry == PointGeometry::Coplanar, chain);
  PoseStatus worst = PoseStatus::SolverFailed;
  for (int i = 0; i < n; ++i) {
    if (attempt(chain[i])) break;
    if (e.status == PoseStatus::BehindCamera) worst = PoseStatus::BehindCamera;
  }
  e.fallback = e.method_used != options_.method;
  if (e.status != PoseStatus::Ok) {
    e.status = worst;  // a pose behind the camera says more than "no pose"
    e.rotation = cv::Matx33d::eye();
    e.translation_m = cv::Vec3d(0, 0, 0);
    e.reprojection_error_px = 0.0;
    e.method_used = options_.method;
    e.fallback = false;
  }
  return e;
}

// Depth of every used point, reprojection error, finiteness; remembers a good pose.
void PoseEstimator::evaluate() {
  PoseEstimate &e = estimate_;
  const cv::Matx33d &r = e.rotation;
  const cv::Vec3d &t = e.translation_m;
  double min_z = 1e300, sum_sq = 0.0;
  for (size_t i = 0; i < frame_model_m_.size(); ++i) {
    const cv::Vec3d x = r * cv::Vec3d(frame_model_m_[i]) + t;
    min_z = std::min(min_z, x[2]);
    if (x[2] > 0.0) {
      const double u = camera_.fx_px * x[0] / x[2] + camera_.principal_point_px.x;
      const double v = camera_.fy_px * x[1] / x[2] + camera_.principal_point_px.y;
      sum_sq += (u - frame_image_px_[i].x) * (u - frame_image_px_[i].x) +
                (v - frame_image_px_[i].y) * (v - frame_image_px_[i].y);
    }
  }
  const double rms = std::sqrt(sum_sq / double(frame_model_m_.size()));
  bool finite = std::isfinite(rms) && std::isfinite(min_z);
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(r.val[i]);
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(t[i]);
  if (!finite) {
    e.status = PoseStatus::SolverFailed;
    e.min_depth_m = 0.0;
    return;
  }
  e.min_depth_m = min_z;
  if (!(min_z > 0.0)) {
    e.status = PoseStatus::BehindCamera;
    return;
  }
  e.status = PoseStatus::Ok;
  e.reprojection_error_px = rms;
  previous_rotation_ = r;  // the iterative method's start (as rvec only when used)
  previous_tvec_m_ = t;
  have_previous_ = true;
}

}  // namespace haptic::pose
