// Shared by the stability catalogue (tests/stability): what every case
// checks for a user — finite values in every meta, force within its maximum,
// pipelines that end (EOS or ERROR) within a bound, messages that say what
// happened.
#pragma once

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace stability {

struct GstOnce {
  GstOnce() { gst_init(nullptr, nullptr); }
};

inline bool finite3(const double *v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

inline double norm3(const double *v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// Every haptic meta on `buf` holds finite numbers; force and torque are within
// their maxima. Returns the number of failed checks (0: all good), so callers
// can stop a loop early.
inline int expect_sane_metas(GstBuffer *buf, double fmax_n, double tau_max_nm = 10.0,
                             const std::string &where = "") {
  int bad = 0;
  if (const GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(buf)) {
    for (guint i = 0; i < t->n_tracks; ++i) {
      const GstHapticTrack &k = t->tracks[i];
      if (!std::isfinite(k.x) || !std::isfinite(k.y) || !std::isfinite(k.prev_x) ||
          !std::isfinite(k.prev_y)) {
        ADD_FAILURE() << where << ": track " << k.id << " not finite";
        ++bad;
        break;
      }
    }
    if (GST_CLOCK_TIME_IS_VALID(t->dt) && t->dt == 0) {
      ADD_FAILURE() << where << ": tracks dt = 0";
      ++bad;
    }
  }
  if (const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(buf)) {
    if (!finite3(m->linear) || !finite3(m->angular)) {
      ADD_FAILURE() << where << ": motion not finite (" << m->linear[0] << ", " << m->linear[1]
                    << ")";
      ++bad;
    }
  }
  if (const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(buf)) {
    for (double v : p->rotation)
      if (!std::isfinite(v)) {
        ADD_FAILURE() << where << ": pose rotation not finite";
        ++bad;
        break;
      }
    if (!finite3(p->translation) || !finite3(p->euler)) {
      ADD_FAILURE() << where << ": pose not finite";
      ++bad;
    }
  }
  if (const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(buf)) {
    if (!finite3(f->force) || !finite3(f->torque)) {
      ADD_FAILURE() << where << ": force not finite";
      ++bad;
    } else {
      if (norm3(f->force) > fmax_n * (1 + 1e-12)) {
        ADD_FAILURE() << where << ": |F| = " << norm3(f->force) << " N above fmax " << fmax_n;
        ++bad;
      }
      if (norm3(f->torque) > tau_max_nm * (1 + 1e-12)) {
        ADD_FAILURE() << where << ": |tau| = " << norm3(f->torque) << " above " << tau_max_nm;
        ++bad;
      }
    }
  }
  return bad;
}

// Messages of one type a bus holds, their texts (message | debug) joined.
inline int pop_messages(GstBus *bus, GstMessageType type, std::string *texts = nullptr) {
  int n = 0;
  while (GstMessage *m = gst_bus_pop_filtered(bus, type)) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    if (type == GST_MESSAGE_WARNING)
      gst_message_parse_warning(m, &err, &dbg);
    else if (type == GST_MESSAGE_ERROR)
      gst_message_parse_error(m, &err, &dbg);
    if (texts && err) *texts += std::string(err->message) + " | " + (dbg ? dbg : "") + "\n";
    if (err) g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    ++n;
  }
  return n;
}

// A harness around a parsed bin whose elements post to a bus we can read.
struct Chain {
  GstHarness *h = nullptr;
  GstBus *bus = nullptr;

  Chain(const std::string &launch, const std::string &caps) {
    h = gst_harness_new_parse(launch.c_str());
    bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, caps.c_str());
  }
  ~Chain() {
    // Messages nobody popped hold the elements, which hold the bus.
    gst_bus_set_flushing(bus, TRUE);
    gst_harness_teardown(h);
    gst_object_unref(bus);
  }
  Chain(const Chain &) = delete;
  Chain &operator=(const Chain &) = delete;

  // Pushes `in`, returns the output buffer (caller unrefs), nullptr if none.
  GstBuffer *push(GstBuffer *in) {
    EXPECT_EQ(gst_harness_push(h, in), GST_FLOW_OK);
    return gst_harness_try_pull(h);
  }
  void flush() {
    EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_flush_start()));
    EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_segment(&seg)));
  }
  int warnings(std::string *texts = nullptr) {
    return pop_messages(bus, GST_MESSAGE_WARNING, texts);
  }
  GstElement *find(const char *factory) { return gst_harness_find_element(h, factory); }
};

// Outcome of running a pipeline to its end.
struct RunEnd {
  bool ended = false;  // EOS or ERROR within the timeout
  bool eos = false;
  std::string error;  // message | debug of the first ERROR
  std::string error_source;
  std::string warnings;
};

// Plays `pipe` until EOS or ERROR or timeout; leaves it in NULL.
inline RunEnd run_to_end(GstElement *pipe, GstClockTime timeout) {
  RunEnd r;
  GstBus *bus = gst_element_get_bus(pipe);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  const gint64 deadline = g_get_monotonic_time() + static_cast<gint64>(timeout / 1000);
  while (!r.ended) {
    const gint64 left_us = deadline - g_get_monotonic_time();
    if (left_us <= 0) break;
    GstMessage *m = gst_bus_timed_pop_filtered(
        bus, static_cast<GstClockTime>(left_us) * 1000,
        static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING));
    if (!m) break;
    GError *err = nullptr;
    gchar *dbg = nullptr;
    switch (GST_MESSAGE_TYPE(m)) {
      case GST_MESSAGE_EOS:
        r.ended = r.eos = true;
        break;
      case GST_MESSAGE_ERROR:
        gst_message_parse_error(m, &err, &dbg);
        r.ended = true;
        r.error = std::string(err->message) + " | " + (dbg ? dbg : "");
        r.error_source = GST_OBJECT_NAME(GST_MESSAGE_SRC(m));
        break;
      case GST_MESSAGE_WARNING:
        gst_message_parse_warning(m, &err, &dbg);
        r.warnings += std::string(err->message) + " | " + (dbg ? dbg : "") + "\n";
        break;
      default:
        break;
    }
    if (err) g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  return r;
}

}  // namespace stability
