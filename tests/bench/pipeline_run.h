// What the benchmarks that run pipelines share: the plugin of the build they
// belong to, and a pipeline run to EOS with its wall time and minor page
// faults, whole and from a given frame on (the steady state).
#pragma once

#include <gst/gst.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace bench {

// Minor page faults of the whole process so far. RUSAGE_SELF sums every
// thread, the streaming threads that have ended included (getrusage(2)), so
// the count never goes down and a difference of two readings is the faults
// between them; children (hapticgen) are counted apart (RUSAGE_CHILDREN).
inline long minor_faults() {
  rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_minflt;
}

// The build directory this benchmark belongs to: $HAPTIC_BUILD_ROOT (set by
// meson test), else the nearest directory above the executable holding
// build.ninja. Empty when neither is found.
inline std::string build_root() {
  if (const char *env = std::getenv("HAPTIC_BUILD_ROOT"); env && *env) return env;
  char exe[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return {};
  exe[n] = '\0';
  std::string dir = exe;
  while (true) {
    const size_t slash = dir.rfind('/');
    if (slash == std::string::npos || slash == 0) return {};
    dir.resize(slash);
    if (g_file_test((dir + "/build.ninja").c_str(), G_FILE_TEST_EXISTS)) return dir;
  }
}

// Before gst_init: load the plugin from this build's gst/elements, whatever
// the shell has sourced, into a registry of the benchmark's own (the build's
// tests/bench/registry.bin, unless the caller named one), so the user's
// registry never records a plugin in a build tree. The system's plugins
// (decodebin, the decoders) come from the usual system path.
inline void use_build_plugins(const char *who) {
  const std::string root = build_root();
  if (root.empty()) {
    std::fprintf(stderr,
                 "%s: cannot find the build directory (no build.ninja above the executable): "
                 "set HAPTIC_BUILD_ROOT to it\n",
                 who);
    std::exit(2);
  }
  const std::string elements = root + "/gst/elements";
  const char *old = std::getenv("GST_PLUGIN_PATH_1_0");
  const std::string path = old && *old ? elements + ":" + old : elements;
  setenv("GST_PLUGIN_PATH_1_0", path.c_str(), 1);
  setenv("GST_REGISTRY_1_0", (root + "/tests/bench/registry.bin").c_str(), 0);
}

// After gst_init: stops the benchmark with a sentence when an element it
// needs is not in the registry (a benchmark of a missing chain measures
// nothing).
inline void require_element(const char *who, const char *factory) {
  GstElementFactory *f = gst_element_factory_find(factory);
  if (!f) {
    std::fprintf(stderr,
                 "%s: no element \"%s\": build the plugin (ninja -C %s) or set "
                 "HAPTIC_BUILD_ROOT to the build directory that has it\n",
                 who, factory, build_root().c_str());
    std::exit(2);
  }
  gst_object_unref(f);
}

struct PipelineRun {
  int frames = 0;      // buffers that reached the sink
  double wall_ms = 0;  // PLAYING to EOS at the sink
  long minor_faults = 0;
  // From the end of buffer `mark_frame` at the sink to EOS there: the frames
  // after it, their wall time and faults (all zero when no mark was asked).
  int frames_after_mark = 0;
  double ms_after_mark = 0;
  long faults_after_mark = 0;
};

namespace detail {

// Written by the sink's streaming thread, read by the benchmark's thread
// after the EOS message (posted after the sink's EOS event went by).
struct SinkProbe {
  int mark_frame = 0;
  std::atomic<int> frames{0};
  std::atomic<long> mark_faults{0}, end_faults{0};
  std::atomic<std::chrono::steady_clock::rep> mark_t{0}, end_t{0};
};

inline GstPadProbeReturn count_at_sink(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<SinkProbe *>(data);
  const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
    // The mark is read as frame mark_frame + 1 arrives: the sink is done
    // with the first mark_frame frames.
    if (p->frames.fetch_add(1) == p->mark_frame) {
      p->mark_faults = minor_faults();
      p->mark_t = now;
    }
  } else if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_EOS) {
    p->end_faults = minor_faults();
    p->end_t = now;
  }
  return GST_PAD_PROBE_OK;
}

}  // namespace detail

// Runs a gst-launch description to EOS. With mark_frame > 0, also measures
// the frames after the first mark_frame, in the same run: a difference of
// two readings of one monotonic counter, never negative (two runs of
// different lengths differ by more than their frames: each starts from
// another state of the heap). Exits with a message naming `who` when the
// pipeline cannot be built or ends in an error rather than EOS.
inline PipelineRun run_to_eos(const std::string &desc, const char *who, int mark_frame = 0) {
  GError *error = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &error);
  if (!p || error) {
    std::fprintf(stderr, "%s: cannot build '%s': %s\n", who, desc.c_str(),
                 error ? error->message : "?");
    std::exit(1);
  }
  // The pipeline's sink: the last element of a linear description.
  GstElement *sink = nullptr;
  GstIterator *it = gst_bin_iterate_sinks(GST_BIN(p));
  GValue v = G_VALUE_INIT;
  if (gst_iterator_next(it, &v) == GST_ITERATOR_OK) {
    sink = GST_ELEMENT(g_value_dup_object(&v));
    g_value_unset(&v);
  }
  gst_iterator_free(it);
  if (!sink) {
    std::fprintf(stderr, "%s: '%s' has no sink\n", who, desc.c_str());
    std::exit(1);
  }
  detail::SinkProbe probe;
  probe.mark_frame = mark_frame;
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(
      pad,
      static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
      detail::count_at_sink, &probe, nullptr);
  const long f0 = minor_faults();
  const auto t0 = std::chrono::steady_clock::now();
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 300 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  if (!m || GST_MESSAGE_TYPE(m) != GST_MESSAGE_EOS) {
    std::fprintf(stderr, "%s: pipeline failed: %s\n", who, desc.c_str());
    std::exit(1);
  }
  gst_message_unref(m);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(pad);
  gst_object_unref(sink);
  gst_object_unref(bus);
  gst_object_unref(p);

  using Ms = std::chrono::duration<double, std::milli>;
  const std::chrono::steady_clock::time_point end{
      std::chrono::steady_clock::duration(probe.end_t.load())};
  PipelineRun r;
  r.frames = probe.frames;
  r.wall_ms = Ms(end - t0).count();
  r.minor_faults = probe.end_faults - f0;
  if (mark_frame > 0) {
    if (r.frames <= mark_frame) {
      std::fprintf(stderr, "%s: %d frames reached the sink, fewer than the mark at %d: %s\n", who,
                   r.frames, mark_frame, desc.c_str());
      std::exit(1);
    }
    const std::chrono::steady_clock::time_point mark{
        std::chrono::steady_clock::duration(probe.mark_t.load())};
    r.frames_after_mark = r.frames - mark_frame;
    r.ms_after_mark = Ms(end - mark).count();
    r.faults_after_mark = probe.end_faults - probe.mark_faults;
  }
  return r;
}

}  // namespace bench
