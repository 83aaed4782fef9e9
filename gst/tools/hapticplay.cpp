// hapticplay: plays a video and renders its motion on a SPIDAR-G (or the
// simulated one), showing position and the live force in the terminal.
//
//   hapticplay sample.webm                                  2DOF passive
//   hapticplay objects.webm --scene 3dof                    3DOF active, pointer region
//   hapticplay cube.webm --scene 6dof --model cube.yml      force and torque
//   hapticplay sample.webm --law linear --device record:force.csv --no-video
//
// It builds only what the scene needs (thesis ch. 3):
//   2dof: featuretrack → flowvelocity → gaincontrol → spidarsink, the video beside it;
//   3dof: featuretrack roi-mode=pointer|navigation|fixed|lock → flowvelocity →
//         gaincontrol → tee → spidarsink and [hapticoverlay →] the video. featuretrack
//         is upstream of the tee so that both the haptic-pointer event of spidarsink
//         and the navigation events of the video sink reach it;
//   6dof: featuretrack model-file → posit-pose → gaincontrol → spidarsink, no region.
// Ctrl-C brings the force to zero before it exits. --print-pipeline shows the
// gst-launch-1.0 description instead of playing.
#include <gst/gst.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

const char kUsage[] =
    "usage: hapticplay FILE [options]\n"
    "\n"
    "Plays FILE and renders the motion in it as force on a SPIDAR-G.\n"
    "\n"
    "  --scene 2dof|3dof|6dof  what is felt (default 2dof):\n"
    "                       2dof  mean motion of the whole frame (thesis 3.1)\n"
    "                       3dof  motion of the object in a square region (thesis 3.2)\n"
    "                       6dof  translation and rotation of a modelled object as force\n"
    "                             and torque (thesis 3.3; needs --model)\n"
    "  --law arctan|linear  gain law (default arctan, thesis eq. (7); linear is eq. (3)-(5))\n"
    "  --fmax N             largest force in newtons (default 2)\n"
    "  --alpha A            arctan slope for force (default 0.01)\n"
    "  --device sim|usb|record:FILE.csv\n"
    "                       simulated SPIDAR-G (default), the SPIDAR-G on USB, or no\n"
    "                       device and the forces written to FILE.csv\n"
    "  --record FILE.csv    also write the forces to FILE.csv\n"
    "  --sim-hand FILE.csv  sim: rows t_s,x_m,y_m,z_m move the simulated hand (and so the\n"
    "                       grip, the pointer of --roi-mode pointer); default: at rest\n"
    "  --overlay            draw tracks, region and force on the video (hapticoverlay)\n"
    "  --no-video           do not show the video (default when there is no display)\n"
    "  --fast               do not wait for the clock: process as fast as possible\n"
    "  --print-pipeline     print the gst-launch-1.0 description and exit\n"
    "  -q, --quiet          no progress line\n"
    "  -h, --help           this text\n"
    "\n"
    "3dof:\n"
    "  --roi-mode pointer|navigation|fixed|lock\n"
    "                       where the region comes from: pointer = the grip of the device\n"
    "                       (default with sim and usb; z sets the size), navigation = the\n"
    "                       mouse on the video window (wheel for the size), fixed = --roi\n"
    "                       (default with record:), lock = picked once, then follows the\n"
    "                       object\n"
    "  --roi X,Y[,SIZE]     region centre as fractions of width and height, side as a\n"
    "                       fraction of the smaller dimension (default 0.5,0.5,0.3)\n"
    "6dof:\n"
    "  --model FILE.yml     model points and their first-frame image points (required;\n"
    "                       hapticgen --scene cube --model writes one)\n"
    "  --method posit|epnp|sqpnp|iterative|ippe\n"
    "                       pose method (default posit, the thesis's)\n"
    "  --beta B             arctan slope for torque (default 0.01)\n"
    "  --taumax NM          largest torque in N·m (default 0.05)\n";

struct Options {
  std::string file;
  std::string scene = "2dof";
  std::string law = "arctan";
  double fmax_n = 2.0;
  double alpha = 0.01;
  double beta = 0.01;
  double taumax_nm = 0.05;
  bool beta_given = false, taumax_given = false;
  std::string device = "sim";
  std::string record;
  std::string sim_hand;
  bool video = true;
  bool overlay = false;
  bool fast = false;
  bool quiet = false;
  bool print_pipeline = false;
  // 3dof
  std::string roi_mode;  // empty: the default for the device
  bool roi_mode_given = false;
  bool roi_given = false;
  double roi_x = 0.5, roi_y = 0.5, roi_size = 0.3;
  // 6dof
  std::string model;
  std::string method;
};

[[noreturn]] void usage_error(const std::string &msg) {
  std::fprintf(stderr, "hapticplay: %s\n(run hapticplay --help for the options)\n", msg.c_str());
  std::exit(2);
}

double parse_number(const std::string &flag, const char *text, double lo, double hi) {
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno || end == text || *end || !std::isfinite(v) || v < lo || v > hi)
    usage_error(flag + " wants a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], not '" + text + "'");
  return v;
}

bool one_of(const std::string &s, const std::vector<std::string> &choices) {
  return std::find(choices.begin(), choices.end(), s) != choices.end();
}

void parse_roi(Options &o, const std::string &text) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (parts.size() < 2 || parts.size() > 3)
    usage_error("--roi is X,Y or X,Y,SIZE (fractions of the frame), not '" + text + "'");
  o.roi_x = parse_number("--roi X", parts[0].c_str(), 0.0, 1.0);
  o.roi_y = parse_number("--roi Y", parts[1].c_str(), 0.0, 1.0);
  if (parts.size() == 3) o.roi_size = parse_number("--roi SIZE", parts[2].c_str(), 0.0, 1.0);
  o.roi_given = true;
}

void require_readable(const std::string &what, const std::string &path) {
  if (access(path.c_str(), R_OK) != 0)
    usage_error("cannot read " + what + "'" + path + "': " + std::strerror(errno));
}

Options parse_args(int argc, char **argv) {
  Options o;
  const char *display = std::getenv("DISPLAY");
  const char *wayland = std::getenv("WAYLAND_DISPLAY");
  o.video = (display && *display) || (wayland && *wayland);
  bool no_video = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char * {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--scene") {
      o.scene = value();
      if (!one_of(o.scene, {"2dof", "3dof", "6dof"}))
        usage_error("--scene is 2dof, 3dof or 6dof, not '" + o.scene + "'");
    } else if (a == "--law") {
      o.law = value();
      if (!one_of(o.law, {"arctan", "linear"}))
        usage_error("--law is arctan or linear, not '" + o.law + "'");
    } else if (a == "--fmax") {
      o.fmax_n = parse_number(a, value(), 0.0, 100.0);
    } else if (a == "--alpha") {
      o.alpha = parse_number(a, value(), 0.0, 1e6);
    } else if (a == "--beta") {
      o.beta = parse_number(a, value(), 0.0, 1e6);
      o.beta_given = true;
    } else if (a == "--taumax") {
      o.taumax_nm = parse_number(a, value(), 0.0, 10.0);
      o.taumax_given = true;
    } else if (a == "--device") {
      o.device = value();
      if (o.device.rfind("record:", 0) == 0) {
        o.record = o.device.substr(7);
        o.device = "record";
        if (o.record.empty()) usage_error("--device record:FILE.csv needs a file name");
      } else if (!one_of(o.device, {"sim", "usb"})) {
        usage_error("--device is sim, usb or record:FILE.csv, not '" + o.device + "'");
      }
    } else if (a == "--record") {
      o.record = value();
    } else if (a == "--sim-hand") {
      o.sim_hand = value();
      if (o.sim_hand.empty()) usage_error("--sim-hand needs a file name");
    } else if (a == "--overlay") {
      o.overlay = true;
    } else if (a == "--no-video") {
      no_video = true;
    } else if (a == "--fast") {
      o.fast = true;
    } else if (a == "--print-pipeline") {
      o.print_pipeline = true;
    } else if (a == "-q" || a == "--quiet") {
      o.quiet = true;
    } else if (a == "--roi-mode") {
      o.roi_mode = value();
      o.roi_mode_given = true;
      if (!one_of(o.roi_mode, {"pointer", "navigation", "fixed", "lock"}))
        usage_error("--roi-mode is pointer, navigation, fixed or lock, not '" + o.roi_mode + "'");
    } else if (a == "--roi") {
      parse_roi(o, value());
    } else if (a == "--model") {
      o.model = value();
      if (o.model.empty()) usage_error("--model needs a file name");
    } else if (a == "--method") {
      o.method = value();
      if (!one_of(o.method, {"posit", "epnp", "sqpnp", "iterative", "ippe"}))
        usage_error("--method is posit, epnp, sqpnp, iterative or ippe, not '" + o.method + "'");
    } else if (!a.empty() && a[0] == '-') {
      usage_error("unknown option " + a);
    } else if (o.file.empty()) {
      o.file = a;
    } else {
      usage_error("one file at a time (got '" + o.file + "' and '" + a + "')");
    }
  }
  if (no_video) o.video = false;

  // What belongs to which scene: a 2DOF scene has no pose, a 6DOF scene no region.
  if (o.scene != "3dof" && (o.roi_mode_given || o.roi_given))
    usage_error("--roi-mode and --roi are for --scene 3dof (this is " + o.scene + ")");
  if (o.scene != "6dof" &&
      (!o.model.empty() || !o.method.empty() || o.beta_given || o.taumax_given))
    usage_error("--model, --method, --beta and --taumax are for --scene 6dof (this is " + o.scene +
                ")");
  if (o.scene == "6dof" && o.model.empty())
    usage_error(
        "--scene 6dof needs --model FILE.yml: the object's model points and where "
        "they are in the first frame (hapticgen --scene cube --model writes one)");
  if (o.scene == "3dof") {
    if (o.roi_mode.empty()) o.roi_mode = o.device == "record" ? "fixed" : "pointer";
    if (o.roi_mode == "pointer" && o.device == "record")
      usage_error(
          "--roi-mode pointer takes the region from the grip, and record: has no "
          "device; use --device sim|usb, or --roi-mode fixed");
    if (o.roi_mode == "navigation" && !o.video)
      usage_error(
          "--roi-mode navigation takes the region from the mouse on the video window, "
          "and there is none (no display, or --no-video)");
  }
  if (o.method.empty()) o.method = "posit";
  if (!o.sim_hand.empty() && o.device != "sim")
    usage_error("--sim-hand moves the simulated SPIDAR-G's hand: it wants --device sim");

  if (o.file.empty()) usage_error("which video? give a FILE");
  require_readable("", o.file);
  if (!o.model.empty()) require_readable("the model ", o.model);
  if (!o.sim_hand.empty()) require_readable("the hand path ", o.sim_hand);
  return o;
}

// gst-launch syntax quoting for a property value.
std::string quoted(const std::string &s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Whether featuretrack of the plugin on the path knows roi-mode=nick.
bool featuretrack_has_roi_mode(const std::string &nick, std::string &known) {
  GstElementFactory *f = gst_element_factory_find("featuretrack");
  if (!f) return false;
  bool found = false;
  GType t = gst_element_factory_get_element_type(f);
  if (t == G_TYPE_INVALID) {
    // Not loaded yet: load the plugin to see the element's properties.
    GstPluginFeature *loaded = gst_plugin_feature_load(GST_PLUGIN_FEATURE(f));
    if (loaded) {
      t = gst_element_factory_get_element_type(GST_ELEMENT_FACTORY(loaded));
      gst_object_unref(loaded);
    }
  }
  if (t != G_TYPE_INVALID) {
    gpointer klass = g_type_class_ref(t);
    GParamSpec *ps = g_object_class_find_property(G_OBJECT_CLASS(klass), "roi-mode");
    if (ps && G_IS_PARAM_SPEC_ENUM(ps)) {
      GEnumClass *e = G_PARAM_SPEC_ENUM(ps)->enum_class;
      found = g_enum_get_value_by_nick(e, nick.c_str()) != nullptr;
      for (guint i = 0; i < e->n_values; ++i)
        known += std::string(known.empty() ? "" : ", ") + e->values[i].value_nick;
    }
    g_type_class_unref(klass);
  }
  gst_object_unref(f);
  return found;
}

bool have_element(const char *name) {
  GstElementFactory *f = gst_element_factory_find(name);
  if (f) gst_object_unref(f);
  return f != nullptr;
}

// The checks that need the registry: the plugin, the overlay, the region modes
// of this build. Exit 2 for what the user asked and this build lacks.
void check_elements(Options &o) {
  if (!have_element("featuretrack")) {
    const char *path = std::getenv("GST_PLUGIN_PATH");
    std::fprintf(stderr,
                 "hapticplay: the gst-haptic plugin is not found (GST_PLUGIN_PATH=%s); "
                 "source pipelines/env.sh or meson install\n",
                 path ? path : "");
    std::exit(1);
  }
  if (o.overlay && !have_element("hapticoverlay"))
    usage_error(
        "--overlay needs the hapticoverlay element, which this gst-haptic build does not "
        "have (gst-inspect-1.0 hapticoverlay finds nothing); play without --overlay");
  if (o.scene == "3dof") {
    std::string known;
    if (!featuretrack_has_roi_mode(o.roi_mode, known)) {
      if (o.roi_mode_given)
        usage_error("featuretrack of this build has no roi-mode=" + o.roi_mode +
                    " (it has: " + known + ")");
      std::fprintf(stderr,
                   "hapticplay: featuretrack of this build has no roi-mode=%s (it has: %s); "
                   "using a fixed region\n",
                   o.roi_mode.c_str(), known.c_str());
      o.roi_mode = "fixed";
    }
  }
}

std::string describe_pipeline(const Options &o) {
  const std::string sync = o.fast ? " sync=false" : "";

  std::string analysis = "featuretrack";
  if (o.scene == "3dof") {
    analysis += " roi-mode=" + o.roi_mode;
    if (o.roi_given || o.roi_mode == "fixed" || o.roi_mode == "lock")
      analysis += " roi-x=" + number(o.roi_x) + " roi-y=" + number(o.roi_y) +
                  " roi-size=" + number(o.roi_size);
  }
  if (o.scene == "6dof")
    analysis += " model-file=" + quoted(o.model) + " ! posit-pose model-file=" + quoted(o.model) +
                " method=" + o.method;
  else
    analysis += " ! flowvelocity";
  analysis +=
      " ! gaincontrol method=" + o.law + " fmax=" + number(o.fmax_n) + " alpha=" + number(o.alpha);
  if (o.scene == "6dof") analysis += " beta=" + number(o.beta) + " tau-max=" + number(o.taumax_nm);

  std::string sink = "spidarsink name=haptic device=" + o.device + sync;
  if (!o.record.empty()) sink += " location=" + quoted(o.record);
  if (!o.sim_hand.empty()) sink += " sim-hand=" + quoted(o.sim_hand);

  // fakesink stands in for the display: it keeps time too (its default is sync=false,
  // which would let the video branch run a queue ahead and the position with it).
  std::string video = o.video ? "videoconvert ! autovideosink" : "fakesink";
  video += o.fast ? sync : (o.video ? "" : " sync=true");
  if (o.overlay) video = "hapticoverlay gauge-max=" + number(o.fmax_n) + " ! " + video;

  const std::string src = "filesrc location=" + quoted(o.file) + " ! decodebin";
  if (!o.video && !o.overlay) return src + " ! " + analysis + " ! " + sink;
  // The video after the analysis: the overlay reads its metas, and the region
  // modes get their upstream events (spidarsink's pointer, the sink's mouse).
  if (o.scene == "3dof" || o.overlay)
    return src + " ! " + analysis + " ! tee name=t t. ! queue ! " + video + " t. ! queue ! " + sink;
  // Passive scenes without an overlay: the video does not wait for the analysis.
  return src + " ! tee name=t t. ! queue ! " + video + " t. ! queue ! " + analysis + " ! " + sink;
}

volatile std::sig_atomic_t interrupted = 0;
void on_sigint(int) {
  interrupted = 1;
}

struct Stats {
  double f[3] = {0, 0, 0};
  double t[3] = {0, 0, 0};
  guint64 rendered = 0;
};

Stats read_stats(GstElement *sink) {
  Stats s;
  GstStructure *st = nullptr;
  g_object_get(sink, "stats", &st, nullptr);
  if (!st) return s;
  const char *fn[3] = {"fx", "fy", "fz"}, *tn[3] = {"tx", "ty", "tz"};
  for (int i = 0; i < 3; ++i) {
    gst_structure_get_double(st, fn[i], &s.f[i]);
    gst_structure_get_double(st, tn[i], &s.t[i]);
  }
  gst_structure_get_uint64(st, "rendered", &s.rendered);
  gst_structure_free(st);
  return s;
}

double norm(const double v[3]) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

void print_progress(const Options &o, bool tty, gint64 pos, gint64 dur, const Stats &s) {
  const double f = norm(s.f);
  const int bar = static_cast<int>(std::lround(20.0 * std::min(1.0, f / std::max(o.fmax_n, 1e-9))));
  std::printf("%s%7.2f / %6.2f s  F = (%+6.3f, %+6.3f, %+6.3f) N  |F| %5.3f N", tty ? "\r" : "",
              pos / 1e9, dur / 1e9, s.f[0], s.f[1], s.f[2], f);
  if (o.scene == "6dof")
    std::printf("  T = (%+7.4f, %+7.4f, %+7.4f) N·m", s.t[0], s.t[1], s.t[2]);
  else
    std::printf("  [%-20.*s]", bar, "####################");
  std::fputs(tty ? "" : "\n", stdout);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  Options o = parse_args(argc, argv);
  check_elements(o);
  const std::string description = describe_pipeline(o);
  if (o.print_pipeline) {
    std::printf("%s\n", description.c_str());
    return 0;
  }
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch(description.c_str(), &err);
  if (!pipeline || err) {
    std::fprintf(stderr, "hapticplay: could not build the pipeline: %s\n",
                 err ? err->message : "unknown error");
    std::fprintf(stderr, "  (%s)\n", description.c_str());
    if (err) g_error_free(err);
    if (pipeline) gst_object_unref(pipeline);
    return 1;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipeline), "haptic");
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  const bool tty = isatty(STDOUT_FILENO) && !o.quiet;
  if (!o.quiet) {
    std::printf("hapticplay: %s, %s scene, %s law, device %s", o.file.c_str(), o.scene.c_str(),
                o.law.c_str(), o.device.c_str());
    if (o.scene == "3dof") std::printf(", region %s", o.roi_mode.c_str());
    if (o.scene == "6dof") std::printf(", pose by %s", o.method.c_str());
    std::printf("%s\n", o.overlay ? ", overlay" : "");
  }
  // A failure here also posts an error on the bus, which says why.
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipeline);
  int rc = 0;
  double max_force_n = 0.0, sum_force_n = 0.0, max_torque_nm = 0.0;
  guint64 samples = 0;
  gint64 last_line_ns = 0;
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered(
        bus, 100 * GST_MSECOND,
        static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_WARNING));
    if (msg) {
      if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_WARNING) {
        GError *w = nullptr;
        gst_message_parse_warning(msg, &w, nullptr);
        std::fprintf(stderr, "%shapticplay: warning from %s: %s\n", tty ? "\n" : "",
                     GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), w->message);
        g_error_free(w);
        gst_message_unref(msg);
        continue;
      }
      if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
        GError *e = nullptr;
        gchar *dbg = nullptr;
        gst_message_parse_error(msg, &e, &dbg);
        std::fprintf(stderr, "%shapticplay: error from %s: %s\n", tty ? "\n" : "",
                     GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), e->message);
        if (dbg) std::fprintf(stderr, "  (%s)\n", dbg);
        g_error_free(e);
        g_free(dbg);
        rc = 1;
      }
      gst_message_unref(msg);
      break;
    }
    if (interrupted) {
      std::printf("%shapticplay: interrupted, force to zero\n", tty ? "\n" : "");
      rc = 130;
      break;
    }
    const Stats s = read_stats(sink);
    const double f = norm(s.f);
    if (s.rendered) {
      max_force_n = std::max(max_force_n, f);
      max_torque_nm = std::max(max_torque_nm, norm(s.t));
      sum_force_n += f;
      ++samples;
    }
    gint64 pos = 0, dur = 0;
    gst_element_query_position(pipeline, GST_FORMAT_TIME, &pos);
    if (!gst_element_query_duration(pipeline, GST_FORMAT_TIME, &dur)) dur = 0;
    const gint64 now = g_get_monotonic_time() * 1000;
    if (!o.quiet && (tty || now - last_line_ns > GST_SECOND)) {
      last_line_ns = now;
      print_progress(o, tty, pos, dur, s);
    }
  }
  // NULL stops the sink, which brings the force to zero first.
  gst_element_set_state(pipeline, GST_STATE_NULL);
  const Stats end = read_stats(sink);
  if (!o.quiet) {
    std::printf("%shapticplay: %" G_GUINT64_FORMAT " frames rendered, |F| max %.3f N, mean %.3f N",
                tty ? "\n" : "", end.rendered, max_force_n, samples ? sum_force_n / samples : 0.0);
    if (o.scene == "6dof") std::printf(", |T| max %.4f N·m", max_torque_nm);
    std::printf("%s%s\n", o.record.empty() ? "" : ", forces in ", o.record.c_str());
  }
  gst_object_unref(bus);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
  return rc;
}
