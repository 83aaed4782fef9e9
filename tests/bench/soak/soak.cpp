// bench-soak: the 2DOF pipeline looped on a generated file for a long time,
// with memory and servo stats sampled: no growth, no overruns beyond the
// budget. The plugin is the one of the build this executable is in, in a
// registry of its own (tests/bench/pipeline_run.h).
//
//   filesrc ! decodebin ! featuretrack ! flowvelocity ! gaincontrol
//       ! spidarsink device=sim (sync=true: the servo and the video in real time)
//
// The file is played as a segment and looped with non-flushing segment seeks
// (GST_SEEK_FLAG_SEGMENT), so the running time, the servo and every element's
// state carry on across the loop as in a long video. Every --interval-s the
// resident set (/proc/self/statm) and spidarsink's stats (servo rate,
// overruns, period error p99, frames rendered) are sampled into a table; the
// verdict: RSS after warm-up grows by no more than --rss-budget-mib, and
// overruns stay within --overrun-budget of the servo ticks.
//
// usage: bench-soak HAPTICGEN [--minutes N (10)] [--interval-s S (10)]
//                   [--rss-budget-mib M (4)] [--overrun-budget F]
// (F: overruns per tick; default 0.001 with SCHED_FIFO, 0.01 without)
// exit: 0 pass, 1 fail, 2 bad arguments or setup.
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../pipeline_run.h"

namespace {

struct Options {
  std::string hapticgen;
  double minutes = 10;
  double interval_s = 10;
  double rss_budget_mib = 4;
  // Overruns per servo tick: 0.1 % with SCHED_FIFO, 1 % without it (then the
  // servo thread competes with the video thread for the CPU).
  double overrun_budget = 0;  // 0: by the servo's priority
};

struct Sample {
  double t_s = 0;
  double rss_mib = 0;
  guint64 loops = 0, rendered = 0, ticks = 0, overruns = 0, transport_errors = 0;
  double rate_hz = 0;
  gint64 p99_ns = 0, max_ns = 0;
  gboolean realtime = FALSE;
};

struct Soak {
  Options opt;
  GstElement *pipe = nullptr;
  GstElement *sink = nullptr;
  GMainLoop *loop = nullptr;
  gint64 start_us = 0;
  guint64 loops = 0;
  std::vector<Sample> samples;
  std::string error;
};

double rss_mib() {
  FILE *f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long size = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0) : 0;
}

bool segment_seek(GstElement *pipe, bool flush) {
  const auto flags = static_cast<GstSeekFlags>(GST_SEEK_FLAG_SEGMENT | GST_SEEK_FLAG_ACCURATE |
                                               (flush ? GST_SEEK_FLAG_FLUSH : 0));
  return gst_element_seek(pipe, 1.0, GST_FORMAT_TIME, flags, GST_SEEK_TYPE_SET, 0,
                          GST_SEEK_TYPE_NONE, GST_CLOCK_TIME_NONE);
}

Sample take_sample(Soak *s) {
  Sample x;
  x.t_s = (g_get_monotonic_time() - s->start_us) / 1e6;
  x.rss_mib = rss_mib();
  x.loops = s->loops;
  GstStructure *st = nullptr;
  g_object_get(s->sink, "stats", &st, nullptr);
  if (st) {
    gst_structure_get_uint64(st, "rendered", &x.rendered);
    gst_structure_get_uint64(st, "ticks", &x.ticks);
    gst_structure_get_uint64(st, "overruns", &x.overruns);
    gst_structure_get_uint64(st, "transport-errors", &x.transport_errors);
    gst_structure_get_double(st, "rate-hz", &x.rate_hz);
    gst_structure_get_int64(st, "period-error-p99-ns", &x.p99_ns);
    gst_structure_get_int64(st, "period-error-max-ns", &x.max_ns);
    gst_structure_get_boolean(st, "realtime", &x.realtime);
    gst_structure_free(st);
  }
  return x;
}

void print_row(const Sample &x) {
  std::printf("%7.1f %9.2f %6" G_GUINT64_FORMAT " %9" G_GUINT64_FORMAT " %10" G_GUINT64_FORMAT
              " %8.1f %9" G_GUINT64_FORMAT " %8.1f %8.1f %6" G_GUINT64_FORMAT "\n",
              x.t_s, x.rss_mib, x.loops, x.rendered, x.ticks, x.rate_hz, x.overruns,
              x.p99_ns / 1000.0, x.max_ns / 1000.0, x.transport_errors);
  std::fflush(stdout);
}

gboolean on_tick(gpointer data) {
  auto *s = static_cast<Soak *>(data);
  s->samples.push_back(take_sample(s));
  print_row(s->samples.back());
  if (s->samples.back().t_s >= s->opt.minutes * 60 - 0.5) {
    g_main_loop_quit(s->loop);
    return G_SOURCE_REMOVE;
  }
  return G_SOURCE_CONTINUE;
}

gboolean on_bus(GstBus *, GstMessage *m, gpointer data) {
  auto *s = static_cast<Soak *>(data);
  switch (GST_MESSAGE_TYPE(m)) {
    case GST_MESSAGE_SEGMENT_DONE:
      // The loop: a non-flushing segment seek back to the start.
      ++s->loops;
      if (!segment_seek(s->pipe, false)) {
        s->error = "segment seek back to the start failed";
        g_main_loop_quit(s->loop);
      }
      break;
    case GST_MESSAGE_EOS:
      // Only if segment looping did not take: flush back to the start.
      ++s->loops;
      if (!segment_seek(s->pipe, true)) {
        s->error = "seek back to the start failed at EOS";
        g_main_loop_quit(s->loop);
      }
      break;
    case GST_MESSAGE_ERROR: {
      GError *err = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_error(m, &err, &dbg);
      s->error = std::string(err->message) + " (" + (dbg ? dbg : "") + ")";
      g_error_free(err);
      g_free(dbg);
      g_main_loop_quit(s->loop);
      break;
    }
    default:
      break;
  }
  return TRUE;
}

[[noreturn]] void usage(const char *msg) {
  std::fprintf(stderr,
               "bench-soak: %s\nusage: bench-soak HAPTICGEN [--minutes N] [--interval-s S] "
               "[--rss-budget-mib M] [--overrun-budget F]\n",
               msg);
  std::exit(2);
}

Options parse(int argc, char **argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() {
      if (i + 1 >= argc) usage((a + " needs a value").c_str());
      char *end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end || !(v > 0)) usage((a + " wants a positive number").c_str());
      return v;
    };
    if (a == "--minutes")
      o.minutes = value();
    else if (a == "--interval-s")
      o.interval_s = value();
    else if (a == "--rss-budget-mib")
      o.rss_budget_mib = value();
    else if (a == "--overrun-budget")
      o.overrun_budget = value();
    else if (o.hapticgen.empty() && a.rfind("--", 0) != 0)
      o.hapticgen = a;
    else
      usage(("unknown argument " + a).c_str());
  }
  if (o.hapticgen.empty()) usage("give the hapticgen program");
  return o;
}

}  // namespace

int main(int argc, char **argv) {
  bench::use_build_plugins("bench-soak");
  gst_init(&argc, &argv);
  Soak s;
  s.opt = parse(argc, argv);
  for (const char *e : {"featuretrack", "flowvelocity", "gaincontrol", "spidarsink"})
    bench::require_element("bench-soak", e);

  // A 10 s pan at 640x480, 30 fps.
  char dir_tmpl[] = "/tmp/bench-soak-XXXXXX";
  if (!g_mkdtemp(dir_tmpl)) usage("cannot make a temporary directory");
  const std::string file = std::string(dir_tmpl) + "/pan.webm";
  const std::string gen =
      s.opt.hapticgen + " -q --scene pan --size 640x480 --frames 300 -o " + file;
  if (std::system(gen.c_str()) != 0) usage(("hapticgen failed: " + gen).c_str());

  const std::string desc = "filesrc location=" + file +
                           " ! decodebin ! featuretrack ! flowvelocity ! gaincontrol "
                           "! spidarsink name=s device=sim stats-interval=0";
  GError *err = nullptr;
  s.pipe = gst_parse_launch(desc.c_str(), &err);
  if (!s.pipe || err) usage(err ? err->message : "pipeline did not parse");
  s.sink = gst_bin_get_by_name(GST_BIN(s.pipe), "s");
  s.loop = g_main_loop_new(nullptr, FALSE);
  GstBus *bus = gst_element_get_bus(s.pipe);
  gst_bus_add_watch(bus, on_bus, &s);

  gst_element_set_state(s.pipe, GST_STATE_PAUSED);
  if (gst_element_get_state(s.pipe, nullptr, nullptr, 30 * GST_SECOND) == GST_STATE_CHANGE_FAILURE)
    usage("the pipeline did not preroll");
  if (!segment_seek(s.pipe, true)) usage("the first segment seek failed");
  gst_element_set_state(s.pipe, GST_STATE_PLAYING);

  std::printf("bench-soak: %.1f min of %s, a sample every %.0f s\n", s.opt.minutes, desc.c_str(),
              s.opt.interval_s);
  std::printf("%7s %9s %6s %9s %10s %8s %9s %8s %8s %6s\n", "t_s", "rss_MiB", "loops", "rendered",
              "ticks", "rate_Hz", "overruns", "p99_us", "max_us", "xerr");
  s.start_us = g_get_monotonic_time();
  s.samples.push_back(take_sample(&s));
  print_row(s.samples.back());
  g_timeout_add(static_cast<guint>(s.opt.interval_s * 1000), on_tick, &s);
  g_main_loop_run(s.loop);

  gst_element_set_state(s.pipe, GST_STATE_NULL);
  gst_bus_remove_watch(bus);
  gst_object_unref(bus);
  gst_object_unref(s.sink);
  gst_object_unref(s.pipe);
  g_main_loop_unref(s.loop);
  g_unlink(file.c_str());
  g_rmdir(dir_tmpl);

  // Verdict. Warm-up: the first fifth of the run (at least one interval):
  // allocators, OpenCV's buffers and the decoder settle there.
  bool pass = s.error.empty();
  if (!s.error.empty()) std::printf("error: %s\n", s.error.c_str());
  if (s.samples.size() < 3) {
    std::printf("verdict: FAIL (too few samples: run longer than three intervals)\n");
    return 1;
  }
  const Sample &last = s.samples.back();
  const size_t warm = std::max<size_t>(1, s.samples.size() / 5);
  const Sample &base = s.samples[warm];
  double peak = 0;
  for (size_t i = warm; i < s.samples.size(); ++i) peak = std::max(peak, s.samples[i].rss_mib);
  const double growth_mib = peak - base.rss_mib;
  const guint64 ticks = last.ticks - base.ticks;
  const guint64 overruns = last.overruns - base.overruns;
  const double overrun_rate = ticks ? static_cast<double>(overruns) / ticks : 1.0;
  if (!(s.opt.overrun_budget > 0)) s.opt.overrun_budget = last.realtime ? 0.001 : 0.01;
  const bool rss_ok = growth_mib <= s.opt.rss_budget_mib;
  const bool overruns_ok = overrun_rate <= s.opt.overrun_budget && ticks > 0;
  const bool looped = last.loops >= 1 || s.opt.minutes * 60 < 12;
  pass = pass && rss_ok && overruns_ok && looped;
  std::printf(
      "after warm-up (t = %.0f s): RSS %.2f -> peak %.2f MiB, growth %.2f MiB (budget %.2f): %s\n",
      base.t_s, base.rss_mib, peak, growth_mib, s.opt.rss_budget_mib, rss_ok ? "ok" : "FAIL");
  std::printf("overruns %" G_GUINT64_FORMAT " in %" G_GUINT64_FORMAT
              " ticks (%.4f %%, budget %.4f %%): %s; servo %.1f Hz (%s), period error p99 %.1f "
              "us\n",
              overruns, ticks, 100 * overrun_rate, 100 * s.opt.overrun_budget,
              overruns_ok ? "ok" : "FAIL", last.rate_hz,
              last.realtime ? "SCHED_FIFO" : "no real-time priority", last.p99_ns / 1000.0);
  std::printf("loops %" G_GUINT64_FORMAT ", frames rendered %" G_GUINT64_FORMAT
              ", transport errors %" G_GUINT64_FORMAT "%s\n",
              last.loops, last.rendered, last.transport_errors, looped ? "" : " (never looped)");
  std::printf("verdict: %s\n", pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}
