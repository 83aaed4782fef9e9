// hapticgen: writes a synthetic scene (src/synth) as a WebM/VP8 file, with its
// ground truth as CSV and, for the cube, the model file posit-pose reads.
//
//   hapticgen --scene pan -o pan.webm --truth pan.csv
//   hapticgen --scene objects --size 1280x720 --frames 150 -o objects.webm
//   hapticgen --scene cube -o cube.webm --truth cube.csv --model cube.yml
//   hapticgen --scene pan --texture photo.jpg --noise 2 --shutter 0.5 -o real.webm
//   hapticgen --scene box --texture a.jpg,b.jpg -o box.webm --truth box.csv --model box.yml
//
// Pipeline: appsrc (BGR, PTS and duration on every buffer) ! videoconvert !
// vp8enc (constant quality, near lossless so that corners survive) ! webmmux !
// filesink. avenc_mpeg4 is not used: it writes broken timestamps here.
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "synth/cube.h"
#include "synth/scene.h"
#include "synth/texture_warp.h"
#include "synth/textured_box.h"
#include "synth/truth_csv.h"

namespace {

using haptic::synth::SceneKind;
using haptic::synth::SceneParams;

const char kUsage[] =
    "usage: hapticgen --scene pan|objects|rotate|zoom|cube|box -o OUT.webm [options]\n"
    "\n"
    "Writes a synthetic scene with exact ground truth as WebM (VP8).\n"
    "\n"
    "  --scene KIND         pan: the textured plane translates; objects: two textured\n"
    "                       objects move in opposite directions over a static background;\n"
    "                       rotate / zoom: the plane turns / scales about the centre;\n"
    "                       cube: a textured cube turning and moving (6DOF);\n"
    "                       box: a box textured with photographs (--texture) turning and\n"
    "                       swaying like a hand-held object before a VGA webcam (6DOF)\n"
    "  -o, --output FILE    the video (required)\n"
    "  --truth FILE         ground truth CSV, one row per frame per object:\n"
    "                       frame,pts_ns,object,vx_px_s,vy_px_s,x_px,y_px,w_px,h_px[,...]\n"
    "  --model FILE         cube and box: model file (cv::FileStorage YAML) with\n"
    "                       model_points, image_points, focal_length, principal_point;\n"
    "                       for the box made as a user makes one (src/pose/README.md):\n"
    "                       --model-points corners of frame 0, spread over its faces\n"
    "  --model-points N     box: at most N model points from frame 0, corners 8 px apart\n"
    "                       (default 170; a small frame has fewer)\n"
    "  --size WxH           frame size in px (default 640x480)\n"
    "  --fps F              frames per second (default 30)\n"
    "  --frames N           number of frames (default 90)\n"
    "  --velocity VX,VY     px/s; pan: plane velocity (default 120,-40); objects:\n"
    "                       velocity of object 1, object 2 moves the opposite way\n"
    "  --rotation RAD_S     rotate / zoom: angular rate, positive is clockwise on screen\n"
    "                       (default 0.5 for rotate)\n"
    "  --zoom PER_S         rotate / zoom: log scale rate, positive zooms in (default 0.2\n"
    "                       for zoom)\n"
    "  --noise SIGMA        additive Gaussian noise, grey levels (default 0)\n"
    "  --blur SIGMA         Gaussian blur, px (default 0)\n"
    "  --illumination S     brightness drift, grey levels per second (default 0)\n"
    "  --textureless        flat grey: nothing to track\n"
    "  --texture IMAGE      box: IMAGE[,IMAGE...] one per face, cycled (default: textures\n"
    "                       made here);\n"
    "                       pan / rotate / zoom: the plane is this photograph (any image\n"
    "                       GStreamer decodes: JPEG, PNG, ...), in grey, mirrored at its\n"
    "                       borders, scaled up when smaller than the frame; same motion\n"
    "                       and truth as the generated plane\n"
    "  --shutter F          --texture: motion blur, exposure as a fraction 0..1 of the\n"
    "                       frame interval, centred on the frame time (default 0)\n"
    "  --shot-noise K       --texture: signal-dependent noise, variance K per grey level\n"
    "                       (a sensor's photon noise; default 0), with --noise as read noise\n"
    "  --seed N             texture and noise seed (default 1)\n"
    "  --cq-level Q         VP8 constant quality 0..63, lower is better (default 4)\n"
    "  -q, --quiet          no progress line\n"
    "  -h, --help           this text\n";

[[noreturn]] void die_usage(const std::string &msg) {
  std::fprintf(stderr, "hapticgen: %s\n(hapticgen --help lists the options)\n", msg.c_str());
  std::exit(2);
}

double parse_double(const std::string &opt, const std::string &s) {
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno != 0 || !std::isfinite(v))
    die_usage(opt + " expects a number, got '" + s + "'");
  return v;
}

long parse_long(const std::string &opt, const std::string &s) {
  char *end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno != 0)
    die_usage(opt + " expects an integer, got '" + s + "'");
  return v;
}

struct Options {
  std::string scene;
  std::string output, truth, model, texture;
  double shutter = 0.0, shot_noise = 0.0;
  int width_px = 640, height_px = 480;
  double fps = 30.0;
  long frames = 90;
  std::optional<cv::Vec2d> velocity_px_s;
  std::optional<double> rotation_rad_s, zoom_per_s;
  double noise = 0.0, blur = 0.0, illumination = 0.0;
  bool textureless = false, quiet = false;
  long seed = 1;
  long cq_level = 4;
  long model_points = 170;
};

Options parse_args(int argc, char **argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) die_usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--scene") {
      o.scene = value();
    } else if (a == "-o" || a == "--output") {
      o.output = value();
    } else if (a == "--truth") {
      o.truth = value();
    } else if (a == "--model") {
      o.model = value();
    } else if (a == "--size") {
      const std::string s = value();
      int w = 0, h = 0;
      char tail = 0;
      if (std::sscanf(s.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 ||
          h > 8192)
        die_usage("--size expects WxH with 16..8192 px each side, got '" + s + "'");
      if (w % 2 || h % 2)
        die_usage("--size must be even on both sides (VP8 with I420), got '" + s + "'");
      o.width_px = w;
      o.height_px = h;
    } else if (a == "--fps") {
      o.fps = parse_double(a, value());
      if (o.fps <= 0.0 || o.fps > 1000.0) die_usage("--fps must be in (0, 1000]");
    } else if (a == "--frames") {
      o.frames = parse_long(a, value());
      if (o.frames < 1 || o.frames > 1000000) die_usage("--frames must be 1..1000000");
    } else if (a == "--velocity") {
      const std::string s = value();
      const auto comma = s.find(',');
      if (comma == std::string::npos)
        die_usage("--velocity expects VX,VY in px/s, got '" + s + "'");
      o.velocity_px_s =
          cv::Vec2d(parse_double(a, s.substr(0, comma)), parse_double(a, s.substr(comma + 1)));
    } else if (a == "--rotation") {
      o.rotation_rad_s = parse_double(a, value());
    } else if (a == "--zoom") {
      o.zoom_per_s = parse_double(a, value());
    } else if (a == "--noise") {
      o.noise = parse_double(a, value());
      if (o.noise < 0) die_usage("--noise must be >= 0");
    } else if (a == "--blur") {
      o.blur = parse_double(a, value());
      if (o.blur < 0) die_usage("--blur must be >= 0");
    } else if (a == "--illumination") {
      o.illumination = parse_double(a, value());
    } else if (a == "--texture") {
      o.texture = value();
    } else if (a == "--model-points") {
      o.model_points = parse_long(a, value());
      if (o.model_points < 6 || o.model_points > 5000) die_usage("--model-points must be 6..5000");
    } else if (a == "--shutter") {
      o.shutter = parse_double(a, value());
      if (o.shutter < 0 || o.shutter > 1) die_usage("--shutter must be in [0, 1]");
    } else if (a == "--shot-noise") {
      o.shot_noise = parse_double(a, value());
      if (o.shot_noise < 0) die_usage("--shot-noise must be >= 0");
    } else if (a == "--textureless") {
      o.textureless = true;
    } else if (a == "--seed") {
      o.seed = parse_long(a, value());
      if (o.seed < 0 || o.seed > 0xFFFFFFFFL) die_usage("--seed must be 0..4294967295");
    } else if (a == "--cq-level") {
      o.cq_level = parse_long(a, value());
      if (o.cq_level < 0 || o.cq_level > 63) die_usage("--cq-level must be 0..63");
    } else if (a == "-q" || a == "--quiet") {
      o.quiet = true;
    } else {
      die_usage("unknown argument '" + a + "'");
    }
  }
  if (o.scene.empty()) die_usage("--scene is required");
  if (o.output.empty()) die_usage("-o OUT.webm is required");
  if (!o.texture.empty() && o.scene != "pan" && o.scene != "rotate" && o.scene != "zoom" &&
      o.scene != "box")
    die_usage("--texture applies to pan, rotate, zoom and box scenes");
  if (!o.texture.empty() && o.textureless)
    die_usage("--texture and --textureless exclude each other");
  if ((o.texture.empty() || o.scene == "box") && (o.shutter > 0 || o.shot_noise > 0))
    die_usage("--shutter and --shot-noise apply with --texture on pan, rotate and zoom");
  return o;
}

SceneParams scene_params(const Options &o) {
  SceneKind kind;
  // The box is a 6DOF scene like the cube: the same truth columns, its own
  // renderer (src/synth/textured_box.h).
  const bool box = o.scene == "box";
  if (box) {
    kind = SceneKind::Cube;
    if (o.velocity_px_s || o.rotation_rad_s || o.zoom_per_s || o.textureless || o.illumination != 0)
      die_usage(
          "--velocity, --rotation, --zoom, --illumination and --textureless do not apply "
          "to the box");
  } else if (!haptic::synth::parse_scene_kind(o.scene, &kind)) {
    die_usage("--scene must be pan, objects, rotate, zoom, cube or box, got '" + o.scene + "'");
  }
  if (!o.model.empty() && kind != SceneKind::Cube)
    die_usage("--model is only for --scene cube and box");
  if (box) {
    SceneParams p;
    p.kind = kind;
    p.width_px = o.width_px;
    p.height_px = o.height_px;
    p.fps = o.fps;
    p.n_frames = static_cast<int>(o.frames);
    p.noise_sigma = o.noise;
    p.blur_sigma_px = o.blur;
    p.seed = static_cast<uint32_t>(o.seed);
    return p;
  }
  SceneParams p = haptic::synth::default_scene(kind, o.width_px, o.height_px);
  p.fps = o.fps;
  p.n_frames = static_cast<int>(o.frames);
  if (o.velocity_px_s) {
    if (kind == SceneKind::Pan) {
      p.pan_velocity_px_s = *o.velocity_px_s;
    } else if (kind == SceneKind::Objects) {
      p.objects[0].velocity_px_s = *o.velocity_px_s;
      p.objects[1].velocity_px_s = -*o.velocity_px_s;
    } else {
      die_usage("--velocity applies to pan and objects scenes");
    }
  }
  if (o.rotation_rad_s || o.zoom_per_s) {
    if (kind != SceneKind::Rotate && kind != SceneKind::Zoom)
      die_usage("--rotation and --zoom apply to rotate and zoom scenes");
    if (o.rotation_rad_s) p.rotation_rad_s = *o.rotation_rad_s;
    if (o.zoom_per_s) p.zoom_per_s = *o.zoom_per_s;
  }
  p.noise_sigma = o.noise;
  p.blur_sigma_px = o.blur;
  p.illumination_per_s = o.illumination;
  p.textureless = o.textureless;
  p.seed = static_cast<uint32_t>(o.seed);
  return p;
}

GstElement *make_element(const char *factory, const char *name, const char *package) {
  GstElement *e = gst_element_factory_make(factory, name);
  if (!e) {
    std::fprintf(stderr, "hapticgen: GStreamer element '%s' is missing (install %s)\n", factory,
                 package);
    std::exit(1);
  }
  return e;
}

// Waits for EOS or an error; returns true on EOS.
bool wait_for_eos(GstElement *pipeline) {
  GstBus *bus = gst_element_get_bus(pipeline);
  bool ok = false;
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered(
        bus, GST_CLOCK_TIME_NONE, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
      GError *err = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_error(msg, &err, &dbg);
      std::fprintf(stderr, "hapticgen: %s: %s\n", GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)),
                   err->message);
      if (dbg) std::fprintf(stderr, "  (%s)\n", dbg);
      g_clear_error(&err);
      g_free(dbg);
    } else {
      ok = true;
    }
    gst_message_unref(msg);
    break;
  }
  gst_object_unref(bus);
  return ok;
}

// An error posted while we were still pushing (for example filesink failing to
// open its file) ends the run early with its message.
bool pipeline_failed(GstElement *pipeline) {
  GstBus *bus = gst_element_get_bus(pipeline);
  GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  gst_object_unref(bus);
  if (!msg) return false;
  GError *err = nullptr;
  gst_message_parse_error(msg, &err, nullptr);
  std::fprintf(stderr, "hapticgen: %s: %s\n", GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), err->message);
  g_clear_error(&err);
  gst_message_unref(msg);
  return true;
}

// Decodes one image with GStreamer (decodebin: JPEG, PNG, ...) into BGR.
// Returns an empty Mat and says why when it cannot.
cv::Mat load_image(const std::string &path) {
  if (!g_file_test(path.c_str(), G_FILE_TEST_IS_REGULAR)) {
    std::fprintf(stderr, "hapticgen: --texture '%s': no such file\n", path.c_str());
    return {};
  }
  GError *error = nullptr;
  GstElement *p = gst_parse_launch(
      "filesrc name=src ! decodebin ! videoconvert ! video/x-raw,format=BGR ! "
      "appsink name=sink sync=false max-buffers=1",
      &error);
  if (!p || error) {
    std::fprintf(stderr, "hapticgen: cannot build the image decoder: %s\n",
                 error ? error->message : "?");
    g_clear_error(&error);
    if (p) gst_object_unref(p);
    return {};
  }
  GstElement *src = gst_bin_get_by_name(GST_BIN(p), "src");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  g_object_set(src, "location", path.c_str(), nullptr);
  gst_element_set_state(p, GST_STATE_PLAYING);
  cv::Mat out;
  GstSample *sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 10 * GST_SECOND);
  if (sample) {
    GstVideoInfo info;
    GstBuffer *buf = gst_sample_get_buffer(sample);
    GstMapInfo map;
    if (gst_video_info_from_caps(&info, gst_sample_get_caps(sample)) &&
        gst_buffer_map(buf, &map, GST_MAP_READ)) {
      out = cv::Mat(GST_VIDEO_INFO_HEIGHT(&info), GST_VIDEO_INFO_WIDTH(&info), CV_8UC3, map.data,
                    GST_VIDEO_INFO_PLANE_STRIDE(&info, 0))
                .clone();
      gst_buffer_unmap(buf, &map);
    }
    gst_sample_unref(sample);
  }
  if (out.empty()) {
    GstBus *bus = gst_element_get_bus(p);
    GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    GError *err = nullptr;
    if (msg) gst_message_parse_error(msg, &err, nullptr);
    std::fprintf(stderr, "hapticgen: --texture '%s' is not an image GStreamer decodes%s%s\n",
                 path.c_str(), err ? ": " : "", err ? err->message : "");
    g_clear_error(&err);
    if (msg) gst_message_unref(msg);
    gst_object_unref(bus);
  }
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(p);
  return out;
}

// "a.jpg,b.jpg" -> {"a.jpg", "b.jpg"}; "" -> {}.
std::vector<std::string> split_commas(const std::string &s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < s.size()) {
    const size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// The box's truth for frame i: its pose, and as object 0 the projected
// corners' bounding box and the chord velocity of the projected centre.
haptic::synth::FrameTruth box_truth(const haptic::synth::TexturedBox &box, int i) {
  const cv::Matx33d k = box.camera_matrix();
  const cv::Vec3d half = box.params().size_m * 0.5;
  auto project = [&](const haptic::synth::PoseTruth &pose, const cv::Vec3d &x) {
    const cv::Vec3d c = pose.rotation * x + pose.translation_m;
    const cv::Vec3d u = k * c;
    return cv::Point2d(u[0] / u[2], u[1] / u[2]);
  };
  haptic::synth::FrameTruth t;
  t.index = i;
  t.pts_ns = box.pts_ns(i);
  t.has_pose = true;
  t.pose = box.pose(i);
  haptic::synth::ObjectTruth o;
  o.id = 0;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int c = 0; c < 8; ++c) {
    const cv::Point2d q = project(t.pose, {c & 1 ? half[0] : -half[0], c & 2 ? half[1] : -half[1],
                                           c & 4 ? half[2] : -half[2]});
    x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
  }
  o.box_px = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
  if (i > 0) {
    const cv::Point2d d = project(t.pose, {0, 0, 0}) - project(box.pose(i - 1), {0, 0, 0});
    o.velocity_px_s = cv::Vec2d(d.x, d.y) * box.params().fps;
  }
  t.objects.push_back(o);
  return t;
}

}  // namespace

int main(int argc, char **argv) {
  const Options opt = parse_args(argc, argv);
  const SceneParams params = scene_params(opt);
  gst_init(&argc, &argv);

  std::optional<haptic::synth::SceneRenderer> scene;
  std::optional<haptic::synth::TextureWarpRenderer> photo_scene;
  std::optional<haptic::synth::TexturedBox> box_scene;
  try {
    if (opt.scene == "box") {
      haptic::synth::TexturedBoxParams bp;
      bp.image_size_px = cv::Size(params.width_px, params.height_px);
      bp.fps = params.fps;
      // A VGA webcam's field (~56° horizontal) at any frame size.
      bp.focal_length_px *= params.width_px / 640.0;
      bp.noise_sigma = params.noise_sigma;
      bp.blur_sigma_px = params.blur_sigma_px;
      bp.seed = params.seed;
      std::vector<cv::Mat> faces;
      for (const std::string &path : split_commas(opt.texture)) {
        faces.push_back(load_image(path));
        if (faces.back().empty()) return 2;
      }
      if (faces.empty())
        for (uint32_t f = 0; f < 6; ++f)
          faces.push_back(haptic::synth::random_texture({512, 512}, bp.seed * 7 + f));
      box_scene.emplace(bp, faces, haptic::synth::random_texture(bp.image_size_px, bp.seed + 99));
    } else if (opt.texture.empty()) {
      scene.emplace(params);
    } else {
      const cv::Mat photo = load_image(opt.texture);
      if (photo.empty()) return 2;
      haptic::synth::TextureWarpParams tp;
      tp.scene = params;
      tp.shutter = opt.shutter;
      tp.shot_noise = opt.shot_noise;
      photo_scene.emplace(photo, tp);
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "hapticgen: %s\n", e.what());
    return 2;
  }
  cv::Mat box_gray;
  auto render_bgr = [&](int i, cv::Mat &out) {
    if (box_scene) {
      box_scene->render(i, box_gray);
      cv::cvtColor(box_gray, out, cv::COLOR_GRAY2BGR);
    } else if (photo_scene)
      photo_scene->render_bgr(i, out);
    else
      scene->render_bgr(i, out);
  };
  auto pts_ns = [&](int i) {
    return box_scene     ? box_scene->pts_ns(i)
           : photo_scene ? photo_scene->pts_ns(i)
                         : scene->pts_ns(i);
  };
  auto truth_of = [&](int i) {
    return box_scene     ? box_truth(*box_scene, i)
           : photo_scene ? photo_scene->truth(i)
                         : scene->truth(i);
  };

  std::ofstream truth_file;
  if (!opt.truth.empty()) {
    truth_file.open(opt.truth);
    if (!truth_file) {
      std::fprintf(stderr, "hapticgen: cannot write truth file '%s': %s\n", opt.truth.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }
  if (!opt.model.empty()) {
    try {
      haptic::synth::write_model_file(
          opt.model, box_scene ? box_scene->model_file(0, static_cast<int>(opt.model_points))
                               : scene->cube()->model_file());
    } catch (const std::exception &e) {
      std::fprintf(stderr, "hapticgen: cannot write model file '%s': %s\n", opt.model.c_str(),
                   e.what());
      return 1;
    }
  }

  int fps_n = 0, fps_d = 1;
  gst_util_double_to_fraction(params.fps, &fps_n, &fps_d);
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, params.width_px, params.height_px);
  info.fps_n = fps_n;
  info.fps_d = fps_d;
  GstCaps *caps = gst_video_info_to_caps(&info);

  GstElement *pipeline = gst_pipeline_new("hapticgen");
  GstElement *src = make_element("appsrc", "src", "gstreamer1.0-plugins-base");
  GstElement *convert = make_element("videoconvert", "convert", "gstreamer1.0-plugins-base");
  GstElement *enc = make_element("vp8enc", "enc", "gstreamer1.0-plugins-good");
  GstElement *mux = make_element("webmmux", "mux", "gstreamer1.0-plugins-good");
  GstElement *sink = make_element("filesink", "sink", "gstreamer1.0 core");
  g_object_set(src, "caps", caps, "format", GST_FORMAT_TIME, "block", TRUE, "max-bytes",
               guint64(8) * GST_VIDEO_INFO_SIZE(&info), nullptr);
  gst_caps_unref(caps);
  // Constant quality near lossless: tracking on the decoded file should see
  // the same corners as on the rendered frames. The bitrate is only a ceiling,
  // but a low one starves the first delta frames: VP8 then rounds the pan to
  // its quarter-pel motion vectors and the error drifts (0.17 px by frame 2 at
  // 3.7 Mbit/s; 0.04 px at this ceiling, 4 bits per pixel).
  const double bps =
      std::clamp(params.width_px * double(params.height_px) * params.fps * 4.0, 2e6, 2e9);
  g_object_set(enc, "deadline", gint64(1), "threads", 2, "keyframe-max-dist", 60, nullptr);
  gst_util_set_object_arg(G_OBJECT(enc), "end-usage", "cq");
  g_object_set(enc, "cq-level", int(opt.cq_level), "target-bitrate", int(bps), nullptr);
  // WebM's default timestamp unit is 1 ms, which makes the PTS differences
  // alternate (33, 34, 33 ms at 30 fps) and velocities from Δt jitter by 3 %.
  // 10 µs keeps Δt exact to 0.03 %; a block's 16-bit relative timecode then
  // limits a cluster to 327 ms.
  g_object_set(mux, "timecodescale", gint64(10000), "max-cluster-duration", gint64(300000000),
               "min-cluster-duration", gint64(250000000), nullptr);
  g_object_set(sink, "location", opt.output.c_str(), nullptr);
  gst_bin_add_many(GST_BIN(pipeline), src, convert, enc, mux, sink, nullptr);
  if (!gst_element_link_many(src, convert, enc, mux, sink, nullptr)) {
    std::fprintf(stderr, "hapticgen: cannot link appsrc ! videoconvert ! vp8enc ! webmmux\n");
    return 1;
  }
  if (gst_element_set_state(pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    if (!pipeline_failed(pipeline))
      std::fprintf(stderr, "hapticgen: cannot start the pipeline (is '%s' writable?)\n",
                   opt.output.c_str());
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(pipeline);
    return 1;
  }

  haptic::synth::TruthCsvWriter truth(truth_file, params.kind);
  if (truth_file.is_open()) truth.write_header();
  const bool tty = isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  bool failed = false;
  for (int i = 0; i < params.n_frames && !failed; ++i) {
    GstBuffer *buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
    GstMapInfo map;
    gst_buffer_map(buf, &map, GST_MAP_WRITE);
    // Render straight into the buffer, honouring GStreamer's row stride.
    cv::Mat frame(params.height_px, params.width_px, CV_8UC3, map.data,
                  GST_VIDEO_INFO_PLANE_STRIDE(&info, 0));
    render_bgr(i, frame);
    gst_buffer_unmap(buf, &map);
    GST_BUFFER_PTS(buf) = pts_ns(i);
    GST_BUFFER_DURATION(buf) = pts_ns(i + 1) - pts_ns(i);
    GST_BUFFER_OFFSET(buf) = i;
    if (gst_app_src_push_buffer(GST_APP_SRC(src), buf) != GST_FLOW_OK) failed = true;
    if (truth_file.is_open()) truth.write(truth_of(i));
    failed = failed || pipeline_failed(pipeline);

    const auto now = std::chrono::steady_clock::now();
    if (!opt.quiet && (now - last_report > std::chrono::seconds(1) || i + 1 == params.n_frames) &&
        now - start > std::chrono::seconds(1)) {
      last_report = now;
      const double s = std::chrono::duration<double>(now - start).count();
      std::fprintf(stderr, "%shapticgen: frame %d/%d, %.1f frames/s%s", tty ? "\r" : "", i + 1,
                   params.n_frames, (i + 1) / s, tty ? "" : "\n");
    }
  }
  if (tty && !opt.quiet && std::chrono::steady_clock::now() - start > std::chrono::seconds(1))
    std::fputc('\n', stderr);
  if (!failed) gst_app_src_end_of_stream(GST_APP_SRC(src));
  const bool ok = !failed && wait_for_eos(pipeline);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
  if (truth_file.is_open()) {
    truth_file.close();
    if (!truth_file) {
      std::fprintf(stderr, "hapticgen: error writing '%s'\n", opt.truth.c_str());
      return 1;
    }
  }
  if (!ok) return 1;
  if (!opt.quiet)
    std::fprintf(stderr, "hapticgen: wrote %s (%d frames, %dx%d, %.3f fps, scene %s%s%s)%s%s\n",
                 opt.output.c_str(), params.n_frames, params.width_px, params.height_px, params.fps,
                 opt.scene.c_str(), opt.texture.empty() ? "" : " on ", opt.texture.c_str(),
                 opt.truth.empty() ? "" : ", truth ", opt.truth.c_str());
  return 0;
}
