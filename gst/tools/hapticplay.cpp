// hapticplay: plays a video and renders its motion on a SPIDAR-G (or the
// simulated one), showing position and the live force in the terminal.
//
//   hapticplay sample.webm
//   hapticplay sample.webm --law linear --device record:force.csv --no-video
//
// It builds only what the scene needs: the 2DOF passive scene is
// featuretrack → flowvelocity → gaincontrol → spidarsink beside the video.
// Ctrl-C brings the force to zero before it exits.
#include <gst/gst.h>
#include <unistd.h>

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
    "  --scene 2dof         what is felt: 2dof = mean motion of the whole frame (default)\n"
    "  --law arctan|linear  gain law (default arctan, thesis eq. (7); linear is eq. (3)-(5))\n"
    "  --fmax N             largest force in newtons (default 2)\n"
    "  --alpha A            arctan slope in s/px (default 0.01)\n"
    "  --device sim|record:FILE.csv\n"
    "                       simulated SPIDAR-G (default), or no device and the forces\n"
    "                       written to FILE.csv\n"
    "  --record FILE.csv    also write the forces to FILE.csv\n"
    "  --no-video           do not show the video (default when there is no display)\n"
    "  --fast               do not wait for the clock: process as fast as possible\n"
    "  -q, --quiet          no progress line\n"
    "  -h, --help           this text\n";

struct Options {
  std::string file;
  std::string scene = "2dof";
  std::string law = "arctan";
  double fmax_n = 2.0;
  double alpha = 0.01;
  std::string device = "sim";
  std::string record;
  bool video = true;
  bool fast = false;
  bool quiet = false;
};

[[noreturn]] void usage_error(const std::string &msg) {
  std::fprintf(stderr, "hapticplay: %s\n(run hapticplay --help for the options)\n", msg.c_str());
  std::exit(2);
}

double parse_number(const char *flag, const char *text, double lo, double hi) {
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno || end == text || *end || !std::isfinite(v) || v < lo || v > hi)
    usage_error(std::string(flag) + " wants a number in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "], not '" + text + "'");
  return v;
}

Options parse_args(int argc, char **argv) {
  Options o;
  const char *display = std::getenv("DISPLAY");
  const char *wayland = std::getenv("WAYLAND_DISPLAY");
  o.video = (display && *display) || (wayland && *wayland);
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
      if (o.scene != "2dof") usage_error("--scene " + o.scene + " is not available yet; use 2dof");
    } else if (a == "--law") {
      o.law = value();
      if (o.law != "arctan" && o.law != "linear")
        usage_error("--law is arctan or linear, not '" + o.law + "'");
    } else if (a == "--fmax") {
      o.fmax_n = parse_number("--fmax", value(), 0.0, 100.0);
    } else if (a == "--alpha") {
      o.alpha = parse_number("--alpha", value(), 0.0, 1e6);
    } else if (a == "--device") {
      o.device = value();
      if (o.device.rfind("record:", 0) == 0) {
        o.record = o.device.substr(7);
        o.device = "record";
        if (o.record.empty()) usage_error("--device record:FILE.csv needs a file name");
      } else if (o.device != "sim") {
        usage_error("--device is sim or record:FILE.csv, not '" + o.device + "'");
      }
    } else if (a == "--record") {
      o.record = value();
    } else if (a == "--no-video") {
      o.video = false;
    } else if (a == "--fast") {
      o.fast = true;
    } else if (a == "-q" || a == "--quiet") {
      o.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      usage_error("unknown option " + a);
    } else if (o.file.empty()) {
      o.file = a;
    } else {
      usage_error("one file at a time (got '" + o.file + "' and '" + a + "')");
    }
  }
  if (o.file.empty()) usage_error("which video? give a FILE");
  if (access(o.file.c_str(), R_OK) != 0)
    usage_error("cannot read '" + o.file + "': " + std::strerror(errno));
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

std::string describe_pipeline(const Options &o) {
  const std::string sync = o.fast ? " sync=false" : "";
  std::string video = o.video ? "videoconvert ! autovideosink" : "fakesink";
  video += sync;
  std::string sink = "spidarsink name=haptic device=" + o.device + sync;
  if (!o.record.empty()) sink += " location=" + quoted(o.record);
  char law[128];
  std::snprintf(law, sizeof law, "gaincontrol method=%s fmax=%g alpha=%g", o.law.c_str(), o.fmax_n,
                o.alpha);
  return "filesrc location=" + quoted(o.file) + " ! decodebin ! tee name=t " + "t. ! queue ! " +
         video + " t. ! queue ! featuretrack ! flowvelocity ! " + law + " ! " + sink;
}

volatile std::sig_atomic_t interrupted = 0;
void on_sigint(int) {
  interrupted = 1;
}

struct Stats {
  double fx = 0, fy = 0, fz = 0;
  guint64 rendered = 0;
};

Stats read_stats(GstElement *sink) {
  Stats s;
  GstStructure *st = nullptr;
  g_object_get(sink, "stats", &st, nullptr);
  if (!st) return s;
  gst_structure_get_double(st, "fx", &s.fx);
  gst_structure_get_double(st, "fy", &s.fy);
  gst_structure_get_double(st, "fz", &s.fz);
  gst_structure_get_uint64(st, "rendered", &s.rendered);
  gst_structure_free(st);
  return s;
}

}  // namespace

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  const Options o = parse_args(argc, argv);
  const std::string description = describe_pipeline(o);
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch(description.c_str(), &err);
  if (!pipeline || err) {
    std::fprintf(stderr, "hapticplay: could not build the pipeline: %s\n",
                 err ? err->message : "unknown error");
    std::fprintf(stderr, "  (is the gst-haptic plugin on GST_PLUGIN_PATH?)\n");
    return 1;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipeline), "haptic");
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  const bool tty = isatty(STDOUT_FILENO) && !o.quiet;
  if (!o.quiet)
    std::printf("hapticplay: %s, %s law, device %s\n", o.file.c_str(), o.law.c_str(),
                o.device.c_str());
  if (gst_element_set_state(pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    // The error message on the bus says why.
  }
  GstBus *bus = gst_element_get_bus(pipeline);
  int rc = 0;
  double max_force_n = 0.0, sum_force_n = 0.0;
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
    const double f = std::sqrt(s.fx * s.fx + s.fy * s.fy + s.fz * s.fz);
    if (s.rendered) {
      max_force_n = std::max(max_force_n, f);
      sum_force_n += f;
      ++samples;
    }
    gint64 pos = 0, dur = 0;
    gst_element_query_position(pipeline, GST_FORMAT_TIME, &pos);
    if (!gst_element_query_duration(pipeline, GST_FORMAT_TIME, &dur)) dur = 0;
    const gint64 now = g_get_monotonic_time() * 1000;
    if (!o.quiet && (tty || now - last_line_ns > GST_SECOND)) {
      last_line_ns = now;
      std::printf("%s%7.2f / %6.2f s  F = (%+6.3f, %+6.3f, %+6.3f) N  |F| %5.3f N  [%-20.*s]%s",
                  tty ? "\r" : "", pos / 1e9, dur / 1e9, s.fx, s.fy, s.fz, f,
                  static_cast<int>(std::lround(20.0 * std::min(1.0, f / std::max(o.fmax_n, 1e-9)))),
                  "####################", tty ? "" : "\n");
      std::fflush(stdout);
    }
  }
  // NULL stops the sink, which brings the force to zero first.
  gst_element_set_state(pipeline, GST_STATE_NULL);
  const Stats end = read_stats(sink);
  if (!o.quiet)
    std::printf("%shapticplay: %" G_GUINT64_FORMAT
                " frames rendered, |F| max %.3f N, mean %.3f N%s%s\n",
                tty ? "\n" : "", end.rendered, max_force_n, samples ? sum_force_n / samples : 0.0,
                o.record.empty() ? "" : ", forces in ", o.record.c_str());
  gst_object_unref(bus);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
  return rc;
}
