// Runs a gst-launch description to EOS and times it, for the benchmarks.
#pragma once

#include <gst/gst.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace bench {

inline long minor_faults() {
  rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_minflt;
}

struct PipelineRun {
  double wall_ms = 0;  // PLAYING to EOS
  long minor_faults = 0;
};

// Exits the benchmark with a message naming `who` when the pipeline cannot be
// built or ends in an error rather than EOS (a benchmark of a broken chain
// measures nothing).
inline PipelineRun run_to_eos(const std::string &desc, const char *who) {
  GError *error = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &error);
  if (!p || error) {
    std::fprintf(stderr, "%s: cannot build '%s': %s\n", who, desc.c_str(),
                 error ? error->message : "?");
    std::exit(1);
  }
  const long f0 = minor_faults();
  const auto t0 = std::chrono::steady_clock::now();
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 300 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const auto t1 = std::chrono::steady_clock::now();
  if (!m || GST_MESSAGE_TYPE(m) != GST_MESSAGE_EOS) {
    std::fprintf(stderr, "%s: pipeline failed: %s\n", who, desc.c_str());
    std::exit(1);
  }
  gst_message_unref(m);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(p);
  return {std::chrono::duration<double, std::milli>(t1 - t0).count(), minor_faults() - f0};
}

}  // namespace bench
