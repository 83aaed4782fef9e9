#include "pose/model_file.h"

#include <locale.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <string_view>

#include <nlohmann/json.hpp>
#include <yaml.h>

#include "pose/posit.h"

namespace haptic::pose {

namespace {

using Json = nlohmann::json;

// Bounds on the document, far above any model file (hapticgen's cube writes
// about 2 KB of 60 values) and low enough that adversarial input cannot
// exhaust the stack or the memory.
constexpr size_t kMaxFileBytes = size_t(16) << 20;
constexpr size_t kMaxDepth = 32;                // a model file nests 3 levels
constexpr size_t kMaxValues = size_t(1) << 20;  // 100000 rows of both take 700000

// --- the document: YAML or JSON text into one JSON tree ----------------------

// At most 24 bytes of s for a message, cut at a UTF-8 character boundary.
std::string excerpt(const std::string &s) {
  if (s.size() <= 24) return s;
  size_t n = 21;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n) + "...";
}

// Builds the tree from the SAX events nlohmann/json's parser calls (its
// json_sax interface); the YAML reader below calls the same ones from
// libyaml's events, so both formats give the same tree under the same bounds.
class DocumentBuilder : public nlohmann::json_sax<Json> {
 public:
  bool null() override { return add(Json()); }
  bool boolean(bool v) override { return add(Json(v)); }
  bool number_integer(number_integer_t v) override { return add(Json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return add(Json(v)); }
  bool number_float(number_float_t v, const string_t &) override { return add(Json(v)); }
  bool string(string_t &v) override { return add(Json(std::move(v))); }
  bool binary(binary_t &) override { return refuse("holds binary data"); }
  bool start_object(std::size_t) override { return open(Json::object()); }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t &k) override {
    Frame &f = stack_.back();
    if (f.node->contains(k))
      return refuse("the key \"" + excerpt(k) + "\" appears twice in " + where());
    f.key = std::move(k);
    f.has_key = true;
    return true;
  }
  bool parse_error(std::size_t, const std::string &,
                   const nlohmann::detail::exception &e) override {
    // what() is "[json.exception.parse_error.101] parse error at line 1, ...".
    std::string what = e.what();
    const size_t end_of_id = what.find("] ");
    if (end_of_id != std::string::npos) what.erase(0, end_of_id + 2);
    error_ = "is not valid JSON (" + what + ")";
    return false;
  }

  // For the YAML reader: whether the next scalar is a map key, and the line
  // (from 1) of the event being fed, for messages.
  bool wants_key() const {
    return !stack_.empty() && stack_.back().node->is_object() && !stack_.back().has_key;
  }
  void at_line(size_t line) { line_ = line; }
  bool refuse(const std::string &why) {
    error_ = why + (line_ ? " (line " + std::to_string(line_) + ")" : std::string());
    return false;
  }

  Json &root() { return root_; }
  const std::string &error() const { return error_; }

 private:
  struct Frame {
    Json *node;         // the open map or sequence; its parent is not changed while it is open
    std::string label;  // where it is: "model_points", "model_points row 2"
    std::string key;    // in a map: the key of the value to come
    bool has_key = false;
  };

  std::string where() const {
    return stack_.back().label.empty() ? "the top level" : stack_.back().label;
  }

  // Places v at the current position: the root, the next element of the
  // open sequence, or the value of the open map's pending key.
  Json *place(Json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame &f = stack_.back();
    if (f.node->is_array()) {
      f.node->push_back(std::move(v));
      return &f.node->back();
    }
    f.has_key = false;
    return &((*f.node)[f.key] = std::move(v));
  }
  bool count_value() {
    if (++values_ <= kMaxValues) return true;
    return refuse("holds more than " + std::to_string(kMaxValues) + " values");
  }
  bool add(Json v) {
    if (!count_value()) return false;
    place(std::move(v));
    return true;
  }
  bool open(Json v) {
    if (stack_.size() >= kMaxDepth)
      return refuse("nests maps and sequences deeper than " + std::to_string(kMaxDepth) +
                    " levels");
    if (!count_value()) return false;
    // The label, made once per map or sequence (not per value) from short
    // excerpts of the keys, so it stays small whatever the keys are.
    std::string label;
    if (!stack_.empty()) {
      const Frame &f = stack_.back();
      label = (f.label.empty() ? "" : f.label + " ") +
              (f.node->is_array() ? "row " + std::to_string(f.node->size()) : excerpt(f.key));
    }
    Json *node = place(std::move(v));
    stack_.push_back(Frame{node, std::move(label), std::string(), false});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  Json root_;
  std::vector<Frame> stack_;
  size_t values_ = 0;
  size_t line_ = 0;
  std::string error_;
};

// A plain YAML scalar as a number when it is one, as YAML 1.1 and OpenCV's
// FileStorage write them ("576.", "-5.0e-02", ".Nan", "-.inf").
bool yaml_number(const std::string &s, Json *out) {
  std::string lower(s.size() <= 5 ? s : std::string());
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (lower == ".nan") {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (lower == ".inf" || lower == "+.inf" || lower == "-.inf") {
    *out = (s[0] == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
    return true;
  }
  // std::from_chars: locale-independent, and it takes no leading "+".
  const char *begin = s.data(), *end = s.data() + s.size();
  const bool plus = begin != end && *begin == '+';
  if (plus) ++begin;
  if (begin == end ||
      !(std::isdigit((unsigned char)*begin) || *begin == '.' || (*begin == '-' && !plus)))
    return false;
  const std::string_view allowed = "0123456789+-.eE";
  if (std::any_of(begin, end, [&](char c) { return allowed.find(c) == allowed.npos; }) ||
      std::none_of(begin, end, [](unsigned char c) { return std::isdigit(c); }))
    return false;
  if (std::all_of(*begin == '-' ? begin + 1 : begin, end,
                  [](unsigned char c) { return std::isdigit(c); })) {
    std::int64_t i = 0;
    const auto r = std::from_chars(begin, end, i);
    if (r.ec == std::errc() && r.ptr == end) {
      *out = i;
      return true;
    }
  }
  double d = 0.0;
  const auto r = std::from_chars(begin, end, d);
  if (r.ptr != end) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // from_chars leaves d unset; strtod gives ±inf or the underflow, and in
    // the "C" locale reads "." as the decimal point whatever the process's.
    static const locale_t c_locale = newlocale(LC_ALL_MASK, "C", locale_t(0));
    d = strtod_l(std::string(begin, end).c_str(), nullptr, c_locale);
  } else if (r.ec != std::errc()) {
    return false;
  }
  *out = d;
  return true;
}

// A scalar event into the builder: a map key, or a value (null, a number or
// text: quoted scalars and !!str are text, as in OpenCV's reader).
bool yaml_scalar(const yaml_event_t &e, DocumentBuilder *b) {
  std::string s(reinterpret_cast<const char *>(e.data.scalar.value), e.data.scalar.length);
  if (b->wants_key()) return b->key(s);
  const char *tag = reinterpret_cast<const char *>(e.data.scalar.tag);
  const bool plain = e.data.scalar.style == YAML_PLAIN_SCALAR_STYLE &&
                     !(tag && std::strcmp(tag, YAML_STR_TAG) == 0);
  if (!plain) return b->string(s);
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return b->null();
  Json number;
  if (yaml_number(s, &number))
    return number.is_number_float() ? b->number_float(number.get<double>(), s)
                                    : b->number_integer(number.get<std::int64_t>());
  return b->string(s);
}

// YAML text into the builder through libyaml's event parser. OpenCV's
// FileStorage writes "%YAML:1.0" as the first line, a directive libyaml
// refuses (it knows "%YAML 1.1" and "1.2", libyaml's parser.c), and OpenCV's
// reader takes the directive with or without a "---" after it; so a first
// line that is a %YAML directive is made a comment ("#YAML:1.0"), which keeps
// the line numbers in messages right.
bool parse_yaml(std::string text, DocumentBuilder *b) {
  const size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // UTF-8 BOM
  if (text.compare(start, 5, "%YAML") == 0 && text.size() > start + 5 &&
      (text[start + 5] == ':' || text[start + 5] == ' ' || text[start + 5] == '\t'))
    text[start] = '#';

  struct Parser {
    yaml_parser_t p;
    Parser() { std::memset(&p, 0, sizeof p); }
    ~Parser() { yaml_parser_delete(&p); }
  } parser;
  if (!yaml_parser_initialize(&parser.p)) return b->refuse("could not be parsed (out of memory)");
  yaml_parser_set_input_string(&parser.p, reinterpret_cast<const unsigned char *>(text.data()),
                               text.size());
  int documents = 0;
  for (;;) {
    struct Event {
      yaml_event_t e;
      Event() { std::memset(&e, 0, sizeof e); }
      ~Event() { yaml_event_delete(&e); }
    } event;
    if (!yaml_parser_parse(&parser.p, &event.e)) {
      b->at_line(0);  // the message below has the place
      const yaml_parser_t &p = parser.p;
      const std::string problem = p.problem ? p.problem : "unknown error";
      if (p.error == YAML_READER_ERROR)
        return b->refuse("is not valid YAML (byte " + std::to_string(p.problem_offset) + ": " +
                         problem + "; a model file must be UTF-8 text)");
      std::string s = "is not valid YAML (line " + std::to_string(p.problem_mark.line + 1) +
                      ", column " + std::to_string(p.problem_mark.column + 1) + ": " + problem;
      if (p.context)
        s += ", " + std::string(p.context) + " at line " + std::to_string(p.context_mark.line + 1) +
             ", column " + std::to_string(p.context_mark.column + 1);
      return b->refuse(s + ")");
    }
    const yaml_event_t &e = event.e;
    b->at_line(e.start_mark.line + 1);
    bool ok = true;
    switch (e.type) {
      case YAML_STREAM_END_EVENT:
        return true;
      case YAML_DOCUMENT_START_EVENT:
        if (++documents > 1) ok = b->refuse("holds more than one YAML document");
        break;
      case YAML_ALIAS_EVENT:
        ok = b->refuse("uses an alias (*" +
                       excerpt(reinterpret_cast<const char *>(e.data.alias.anchor)) +
                       "), which a model file cannot: write the value out");
        break;
      case YAML_SCALAR_EVENT:
        ok = yaml_scalar(e, b);
        break;
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT: {
        if (b->wants_key()) {
          ok = b->refuse("has a map key that is not text");
          break;
        }
        if (e.type == YAML_SEQUENCE_START_EVENT) {
          ok = b->start_array(0);
          break;
        }
        ok = b->start_object(0);
        // OpenCV's tags (!!opencv-matrix) become what its JSON writes for
        // them: "type_id": "opencv-matrix".
        const char *tag = reinterpret_cast<const char *>(e.data.mapping_start.tag);
        const char *opencv = "tag:yaml.org,2002:opencv-";
        if (ok && tag && std::strncmp(tag, opencv, std::strlen(opencv)) == 0) {
          std::string key = "type_id", value = tag + std::strlen("tag:yaml.org,2002:");
          ok = b->key(key) && b->string(value);
        }
        break;
      }
      case YAML_SEQUENCE_END_EVENT:
        ok = b->end_array();
        break;
      case YAML_MAPPING_END_EVENT:
        ok = b->end_object();
        break;
      default:  // stream start, document end, no event
        break;
    }
    if (!ok) return false;
  }
}

// --- the fields ----------------------------------------------------------------

// What a value is, for messages.
std::string kind(const Json &v) {
  if (v.is_number()) return "one number";
  if (v.is_object()) return "a map";
  if (v.is_array()) return "a sequence of " + std::to_string(v.size());
  if (v.is_null()) return "empty";
  return excerpt(v.dump(-1, ' ', false, Json::error_handler_t::replace));  // text, true, false
}

std::string quoted(const Json &v) {
  return excerpt(v.dump(-1, ' ', false, Json::error_handler_t::replace));
}

// An opencv-matrix: rows × cols elements of `channels` numbers, row-major.
struct Matrix {
  int rows = 0, cols = 0, channels = 1;
  std::vector<double> values;
};

// A value as OpenCV stores it in a matrix of element type `depth` (its
// FileStorage letters: u c w s i f d h), so the reader gives what
// cv::FileStorage >> cv::Mat gave: integers rounded and saturated, floats
// rounded to float.
double as_stored(double v, char depth) {
  auto whole = [&](double lo, double hi) {
    return std::isfinite(v) ? std::clamp(std::nearbyint(v), lo, hi) : v;
  };
  switch (depth) {
    case 'u':
      return whole(0, 255);
    case 'c':
      return whole(-128, 127);
    case 'w':
      return whole(0, 65535);
    case 's':
      return whole(-32768, 32767);
    case 'i':
      return whole(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    case 'f':
    case 'h':
      if (std::isfinite(v) && std::abs(v) > std::numeric_limits<float>::max())
        return std::copysign(std::numeric_limits<double>::infinity(), v);
      return depth == 'f' ? double(float(v)) : double(float(cv::float16_t(float(v))));
    default:
      return v;
  }
}

// An opencv-matrix map (rows, cols, dt, data; "type_id": "opencv-matrix" or
// the YAML tag optional, as for cv::FileStorage). The declared shape is
// checked against bounds and against the data before anything is sized by
// it: found by fuzzing, "rows: 1000000000" once asked for gigabytes.
bool read_matrix(const Json &node, Matrix *m, std::string *why) {
  constexpr int kMaxRows = 100000, kMaxCols = 16, kMaxChannels = 512;  // CV_CN_MAX
  const auto type_id = node.find("type_id");
  if (type_id != node.end() && *type_id != "opencv-matrix") {
    *why = "a map that is not an opencv-matrix (type_id " + quoted(*type_id) + ")";
    return false;
  }
  const auto rows = node.find("rows"), cols = node.find("cols");
  const auto whole_in = [&](Json::const_iterator it, std::int64_t lo, std::int64_t hi) {
    return it != node.end() && it->is_number_integer() && it->get<std::int64_t>() >= lo &&
           it->get<std::int64_t>() <= hi;
  };
  if (!whole_in(rows, 0, kMaxRows) || !whole_in(cols, 1, kMaxCols)) {
    *why = "an opencv-matrix needs whole rows (0.." + std::to_string(kMaxRows) + ") and cols (1.." +
           std::to_string(kMaxCols) + ")";
    return false;
  }
  m->rows = rows->get<int>();
  m->cols = cols->get<int>();
  // dt: a count of channels (1 when left out) and one of OpenCV's letters.
  const auto dt = node.find("dt");
  std::string type = dt != node.end() && dt->is_string() ? dt->get<std::string>() : "";
  const size_t letter = type.empty() ? 0 : type.size() - 1;
  int channels = 1;
  const bool count_ok =
      letter == 0 || (std::all_of(type.begin(), type.begin() + letter,
                                  [](unsigned char c) { return std::isdigit(c); }) &&
                      letter <= 3 && (channels = std::stoi(type.substr(0, letter))) >= 1 &&
                      channels <= kMaxChannels);
  if (type.empty() || !count_ok ||
      std::string_view("ucwsifdh").find(type[letter]) == std::string_view::npos) {
    *why = "an opencv-matrix needs dt, an element type such as d, f, i or 3d";
    return false;
  }
  m->channels = channels;
  const auto data = node.find("data");
  const size_t count = size_t(m->rows) * size_t(m->cols) * size_t(channels);
  if (data == node.end() || !data->is_array()) {
    *why = "an opencv-matrix needs data, a sequence of rows × cols × channels numbers";
    return false;
  }
  if (data->size() != count) {
    *why = "data holds " + std::to_string(data->size()) +
           " numbers, rows × cols × channels = " + std::to_string(m->rows) + " × " +
           std::to_string(m->cols) + " × " + std::to_string(channels) + " needs " +
           std::to_string(count);
    return false;
  }
  m->values.clear();
  m->values.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const Json &v = (*data)[i];
    if (!v.is_number()) {
      *why = "data value " + std::to_string(i) + " is not a number: " + quoted(v);
      return false;
    }
    m->values.push_back(as_stored(v.get<double>(), type[letter]));
  }
  return true;
}

// An N×cols matrix of numbers, row-major into *out (N = out->size() / cols),
// from an opencv-matrix or a sequence of rows. `meaning` names the columns
// for messages ("x, y, z in metres"). On failure *why says what is wrong
// (without the field's name).
bool read_rows(const Json &node, int cols, const char *meaning, std::vector<double> *out,
               std::string *why) {
  out->clear();
  if (node.is_object()) {
    Matrix m;
    if (!read_matrix(node, &m, why)) return false;
    if (m.channels == cols && m.cols == 1) {  // N×1 of cols channels (dt: 3d)
      m.cols = cols;
      m.channels = 1;
    }
    if (m.channels != 1 || m.cols != cols) {
      *why = "is " + std::to_string(m.rows) + "×" + std::to_string(m.cols) +
             (m.channels != 1 ? " with " + std::to_string(m.channels) + " channels" : "") +
             ", expected N×" + std::to_string(cols) + " (" + meaning + ")";
      return false;
    }
    *out = std::move(m.values);
    return true;
  }
  if (!node.is_array()) {
    *why = "is neither a matrix nor a sequence of rows (it is " + kind(node) + ")";
    return false;
  }
  out->reserve(node.size() * size_t(cols));
  for (size_t r = 0; r < node.size(); ++r) {
    const Json &row = node[r];
    const std::string name = "row " + std::to_string(r);
    if (!row.is_array()) {
      *why = name + " is " + kind(row) + ", expected a sequence of " + std::to_string(cols) +
             " numbers (" + meaning + ")";
      return false;
    }
    if (int(row.size()) != cols) {
      *why = name + " has " + std::to_string(row.size()) + " value" + (row.size() == 1 ? "" : "s") +
             ", expected " + std::to_string(cols) + " (" + meaning + ")";
      return false;
    }
    for (const Json &v : row) {
      if (!v.is_number()) {
        *why = name + " holds a value that is not a number: " + quoted(v);
        return false;
      }
      out->push_back(v.get<double>());
    }
  }
  return true;
}

// A value holding `count` numbers: a sequence, an opencv-matrix, or (when
// `scalar_ok`) a single number. Returns false with *why.
bool read_numbers(const Json &node, size_t count, bool scalar_ok, std::vector<double> *out,
                  std::string *why) {
  out->clear();
  if (node.is_number()) {
    if (!scalar_ok) {
      *why = "is one number, expected " + std::to_string(count);
      return false;
    }
    out->push_back(node.get<double>());
    return true;
  }
  if (node.is_object()) {
    Matrix m;
    if (!read_matrix(node, &m, why)) return false;
    if (m.values.size() != count) {
      *why = "holds " + std::to_string(m.values.size()) + " numbers, expected " +
             std::to_string(count);
      return false;
    }
    *out = std::move(m.values);
    return true;
  }
  if (!node.is_array() || node.size() != count) {
    *why =
        "expected a sequence of " + std::to_string(count) + " numbers (it is " + kind(node) + ")";
    return false;
  }
  for (const Json &v : node) {
    if (!v.is_number()) {
      *why = "holds a value that is not a number: " + quoted(v);
      return false;
    }
    out->push_back(v.get<double>());
  }
  return true;
}

bool all_finite(const std::vector<double> &v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// The fields of the document into *out; on failure *field and *why.
bool read_fields(const Json &doc, ModelFile *out, std::string *field, std::string *why) {
  auto fail = [&](const char *name, const std::string &what) {
    *field = name;
    *why = what;
    return false;
  };
  // The optional fields: absent or empty (YAML "focal_length:") is "not given".
  auto given = [&](const char *name) -> const Json * {
    const auto it = doc.find(name);
    return it == doc.end() || it->is_null() ? nullptr : &*it;
  };
  std::vector<double> model, image;
  const Json *model_node = given("model_points");
  if (!model_node) return fail("model_points", "missing (N×3 model points in metres)");
  if (!read_rows(*model_node, 3, "x, y, z in metres", &model, why))
    return fail("model_points", *why);
  const Json *image_node = given("image_points");
  if (!image_node) return fail("image_points", "missing (N×2 image points in px, first frame)");
  if (!read_rows(*image_node, 2, "x, y in px", &image, why)) return fail("image_points", *why);

  const size_t n = model.size() / 3, n_image = image.size() / 2;
  if (n < 4)
    return fail("model_points", "has " + std::to_string(n) +
                                    " points; pose needs at least 4 (not coplanar for posit)");
  if (n_image != n)
    return fail("image_points", "has " + std::to_string(n_image) + " rows, model_points " +
                                    std::to_string(n) + ": row i must match row i");
  for (size_t r = 0; r < n; ++r) {
    const double *m = &model[3 * r], *p = &image[2 * r];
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
  if (const Json *f = given("focal_length")) {
    if (!read_numbers(*f, 2, true, &v, why)) return fail("focal_length", *why);
    if (v.size() == 1) v.push_back(v[0]);
    if (!all_finite(v) || !(v[0] > 0.0) || !(v[1] > 0.0))
      return fail("focal_length", "must be finite and > 0 (px)");
    out->focal_length_px = cv::Vec2d(v[0], v[1]);
  }
  if (const Json *c = given("principal_point")) {
    if (!read_numbers(*c, 2, false, &v, why)) return fail("principal_point", *why);
    if (!all_finite(v)) return fail("principal_point", "must be finite (px)");
    out->principal_point_px = cv::Point2d(v[0], v[1]);
  }
  if (const Json *s = given("image_size")) {
    if (!read_numbers(*s, 2, false, &v, why)) return fail("image_size", *why);
    if (!all_finite(v) || !(v[0] >= 1.0) || !(v[1] >= 1.0) || v[0] > 1e6 || v[1] > 1e6 ||
        v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
      return fail("image_size", "must be [width, height], whole numbers of px ≥ 1");
    out->image_size_px = cv::Size(int(v[0]), int(v[1]));
  }
  return true;
}

// The file's bytes, at most kMaxFileBytes, read in chunks so that a file
// that never ends (a device, a pipe) is refused rather than read forever.
bool read_text(const std::string &path, std::string *text, std::string *why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot be opened for reading";
    return false;
  }
  text->clear();
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text->append(chunk, size_t(in.gcount()));
    if (text->size() > kMaxFileBytes) {
      *why = "is larger than " + std::to_string(kMaxFileBytes >> 20) +
             " MiB, too large for a model file";
      return false;
    }
  }
  if (in.bad()) {
    *why = "cannot be read (is it a directory?)";
    return false;
  }
  return true;
}

}  // namespace

bool read_model_file(const std::string &path, ModelFile *out, std::string *error) {
  *out = ModelFile();
  std::string text, field, why;
  auto fail = [&]() {
    *out = ModelFile();
    *error = path + ": " + (field.empty() ? "" : field + ": ") + why;
    return false;
  };
  if (!read_text(path, &text, &why)) return fail();
  const size_t bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  const size_t first = text.find_first_not_of(" \t\r\n", bom);
  if (first == std::string::npos) {
    why = "is empty";
    return fail();
  }
  if (text[first] == '<') {
    why =
        "looks like XML, which is not read: write the model file as YAML or JSON "
        "(hapticgen --model F.yml writes YAML)";
    return fail();
  }
  DocumentBuilder document;
  try {
    const bool parsed =
        text[first] == '{'
            ? Json::sax_parse(text, &document, Json::input_format_t::json, true /* strict */,
                              true /* ignore comments: cv::FileStorage writes them */)
            : parse_yaml(std::move(text), &document);
    if (!parsed) {
      why = document.error();
      return fail();
    }
  } catch (const std::exception &e) {  // std::bad_alloc, or a bug: still a message
    why = std::string("could not be parsed (") + e.what() + ")";
    return fail();
  }
  if (!document.root().is_object()) {
    why = "must be a map with model_points and image_points at the top level";
    return fail();
  }
  if (!read_fields(document.root(), out, &field, &why)) return fail();
  return true;
}

SeedComparison compare_seeded_points(const ModelFile &file, const std::vector<SeededPoint> &seeded,
                                     double tolerance_px) {
  SeedComparison c;
  const std::vector<cv::Point2d> &rows = file.image_points_px;
  for (size_t i = 0; i < seeded.size(); ++i) {
    const SeededPoint &p = seeded[i];
    ++c.seeded;
    c.max_id = std::max(c.max_id, p.id);
    if (p.id >= rows.size()) {
      ++c.beyond_rows;
      continue;
    }
    const double d = cv::norm(p.position_px - rows[p.id]);
    if (!(d <= tolerance_px)) {  // NaN counts as moved
      ++c.moved;
      if (c.worst < 0 || d > c.worst_px) {
        c.worst = static_cast<int>(i);
        c.worst_px = d;
      }
    }
  }
  return c;
}

}  // namespace haptic::pose
