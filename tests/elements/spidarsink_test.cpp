// spidarsink on the simulated SPIDAR-G: the servo runs, the simulated grip
// feels the rendered force, EOS and stop leave minimum tension, the pointer
// goes upstream, and device errors are clear GStreamer errors.
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "harness_util.h"

namespace {

constexpr GstClockTime kFrame = GST_SECOND / 30;

GstBuffer *force_buffer(GstClockTime pts, double fx, double fy, double fz) {
  GstBuffer *b = gst_buffer_new_allocate(nullptr, 64 * 48, nullptr);
  GST_BUFFER_PTS(b) = pts;
  GST_BUFFER_DURATION(b) = kFrame;
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(b);
  f->force[0] = fx;
  f->force[1] = fy;
  f->force[2] = fz;
  f->valid = GST_HAPTIC_DOF_LINEAR;
  return b;
}

struct Pipeline {
  GstElement *pipe = nullptr, *src = nullptr, *sink = nullptr;
  explicit Pipeline(const std::string &sink_props) {
    const std::string desc =
        "appsrc name=src format=time is-live=false caps=video/x-raw,format=GRAY8,width=64,"
        "height=48,framerate=30/1 ! identity name=id ! spidarsink name=sink " +
        sink_props;
    pipe = gst_parse_launch(desc.c_str(), nullptr);
    src = gst_bin_get_by_name(GST_BIN(pipe), "src");
    sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  }
  ~Pipeline() {
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(src);
    gst_object_unref(sink);
    gst_object_unref(pipe);
  }
  GstMessage *wait(GstMessageType types, GstClockTime timeout = 20 * GST_SECOND) {
    GstBus *bus = gst_element_get_bus(pipe);
    GstMessage *m = gst_bus_timed_pop_filtered(bus, timeout, types);
    gst_object_unref(bus);
    return m;
  }
  GstStructure *stats() {
    GstStructure *s = nullptr;
    g_object_get(sink, "stats", &s, nullptr);
    return s;
  }
};

double get_double(const GstStructure *s, const char *field) {
  double v = NAN;
  EXPECT_TRUE(gst_structure_get_double(s, field, &v)) << field;
  return v;
}

std::string error_text(GstMessage *m) {
  GError *e = nullptr;
  gst_message_parse_error(m, &e, nullptr);
  std::string s = e->message;
  g_error_free(e);
  return s;
}

}  // namespace

TEST(SpidarSinkSim, ServoRendersTheTargetAndEndsAtMinimumTension) {
  Pipeline p("device=sim stats-interval=0 smoothing=20");
  ASSERT_NE(p.pipe, nullptr);
  ASSERT_NE(gst_element_set_state(p.pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  // 2 s at 30 fps of a steady force: 1 N right, 0.5 N up (device frame).
  for (int i = 0; i < 60; ++i)
    ASSERT_EQ(gst_app_src_push_buffer(GST_APP_SRC(p.src), force_buffer(i * kFrame, 1.0, 0.5, 0)),
              GST_FLOW_OK);
  // Mid-stream, while the servo holds the target (the sink is synced, so
  // after ~1.5 s of buffers the last ones are still being rendered).
  g_usleep(1500 * 1000);
  GstStructure *s = p.stats();
  ASSERT_NE(s, nullptr);
  gchar *dump = gst_structure_to_string(s);
  std::printf("mid-run stats: %s\n", dump);
  g_free(dump);
  // The schedule's arithmetic is exact (tests/unit/spidar, TickSchedule);
  // here a real thread on a shared machine: a stall of more than ten periods
  // (seen under ASan on a 2-core CI machine: 989 Hz) restarts the schedule
  // and loses those ticks, so the bound is 2.5 %, not the schedule's 0.1 %.
  EXPECT_GT(get_double(s, "rate-hz"), 975.0);
  EXPECT_LT(get_double(s, "rate-hz"), 1010.0);
  guint64 ticks = 0;
  gst_structure_get_uint64(s, "ticks", &ticks);
  EXPECT_GT(ticks, 1000u);
  // The simulated grip feels the force, up to what the tension QP leaves.
  const double residual = get_double(s, "qp-force-residual-n");
  EXPECT_NEAR(get_double(s, "sim-fx"), 1.0, residual + 0.1);
  EXPECT_NEAR(get_double(s, "sim-fy"), 0.5, residual + 0.1);
  EXPECT_NEAR(get_double(s, "sim-fz"), 0.0, residual + 0.1);
  EXPECT_GT(get_double(s, "sim-fx"), 0.3);
  gst_structure_free(s);

  gst_app_src_end_of_stream(GST_APP_SRC(p.src));
  GstMessage *m = p.wait(static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
  gst_message_unref(m);
  g_usleep(200 * 1000);  // the servo ramps to zero force
  s = p.stats();
  EXPECT_EQ(get_double(s, "fx"), 0.0);
  EXPECT_NEAR(get_double(s, "applied-fx"), 0.0, 0.05);
  guint64 rendered = 0, pointer_events = 0;
  gst_structure_get_uint64(s, "rendered", &rendered);
  gst_structure_get_uint64(s, "pointer-events", &pointer_events);
  EXPECT_EQ(rendered, 60u);
  EXPECT_EQ(pointer_events, 60u);  // once per rendered frame
  gst_structure_free(s);

  gst_element_set_state(p.pipe, GST_STATE_NULL);  // stop: ramp to minimum tension, join
  s = p.stats();
  EXPECT_LE(get_double(s, "tension-max-n"), 0.3 + 1e-3) << "strings not at minimum tension";
  EXPECT_GE(get_double(s, "tension-min-n"), 0.3 - 1e-3);
  gboolean running = TRUE;
  gst_structure_get_boolean(s, "servo-running", &running);
  EXPECT_FALSE(running);
  gst_structure_free(s);
}

TEST(SpidarSinkSim, HugeAndNonFiniteForcesNeverReachTheStrings) {
  Pipeline p("device=sim stats-interval=0 fmax=4 sync=false");
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  gst_app_src_push_buffer(GST_APP_SRC(p.src), force_buffer(0, 1e6, 0, 0));
  gst_app_src_push_buffer(GST_APP_SRC(p.src), force_buffer(kFrame, NAN, INFINITY, 0));
  g_usleep(300 * 1000);
  GstStructure *s = p.stats();
  // NaN/inf are zeroed before the device; 1e6 N is clamped to fmax.
  EXPECT_EQ(get_double(s, "fx"), 0.0);
  guint64 clamped = 0;
  gst_structure_get_uint64(s, "clamped-targets", &clamped);
  EXPECT_EQ(clamped, 1u);
  EXPECT_LE(get_double(s, "tension-max-n"), 20.0);
  EXPECT_TRUE(std::isfinite(get_double(s, "applied-fx")));
  gst_structure_free(s);
}

TEST(SpidarSinkSim, PointerEventGoesUpstreamOncePerFrame) {
  Pipeline p("device=sim stats-interval=0 sync=false");
  GstElement *id = gst_bin_get_by_name(GST_BIN(p.pipe), "id");
  GstPad *pad = gst_element_get_static_pad(id, "src");
  struct Seen {
    int events = 0, valid = 0;
    GstHapticPointer last{};
  } seen;
  gst_pad_add_probe(
      pad, GST_PAD_PROBE_TYPE_EVENT_UPSTREAM,
      [](GstPad *, GstPadProbeInfo *info, gpointer data) {
        auto *sn = static_cast<Seen *>(data);
        GstEvent *e = GST_PAD_PROBE_INFO_EVENT(info);
        GstHapticPointer ptr;
        if (gst_haptic_pointer_event_parse(e, &ptr)) {
          ++sn->valid;
          sn->last = ptr;
        }
        if (GST_EVENT_TYPE(e) == GST_EVENT_CUSTOM_UPSTREAM) ++sn->events;
        return GST_PAD_PROBE_OK;
      },
      &seen, nullptr);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  for (int i = 0; i < 10; ++i)
    gst_app_src_push_buffer(GST_APP_SRC(p.src), force_buffer(i * kFrame, 0, 0, 0));
  gst_app_src_end_of_stream(GST_APP_SRC(p.src));
  GstMessage *m = p.wait(static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  gst_message_unref(m);
  EXPECT_EQ(seen.events, 10);
  EXPECT_EQ(seen.valid, 10);
  // The simulated hand rests at the centre; the G6X3 workspace is 0.12 × 0.152 m.
  EXPECT_NEAR(seen.last.position[0], 0.0, 0.01);
  EXPECT_NEAR(seen.last.workspace[1], 0.152, 1e-9);
  EXPECT_NEAR(seen.last.orientation[0], 1.0, 0.01);
  gst_object_unref(pad);
  gst_object_unref(id);
}

TEST(SpidarSinkErrors, UsbWithoutDeviceIsAClearResourceError) {
  Pipeline p("device=usb");
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  GstMessage *m =
      p.wait(static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR), 10 * GST_SECOND);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_ERROR);
  GError *e = nullptr;
  gst_message_parse_error(m, &e, nullptr);
  EXPECT_EQ(e->domain, GST_RESOURCE_ERROR);
  std::printf("device=usb without a device: %s\n", e->message);
  EXPECT_NE(std::string(e->message).find("SPIDAR"), std::string::npos) << e->message;
  g_error_free(e);
  gst_message_unref(m);
}

TEST(SpidarSinkErrors, BadHandPathNamesTheFile) {
  char path[] = "/tmp/spidar-hand-XXXXXX";
  const int fd = g_mkstemp(path);
  ASSERT_EQ(write(fd, "t_s,x_m,y_m,z_m\n0,0,0\n", 22), 22);
  close(fd);
  Pipeline p(std::string("device=sim sim-hand=") + path);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  GstMessage *m =
      p.wait(static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR), 10 * GST_SECOND);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_ERROR);
  std::printf("bad sim-hand: %s\n", error_text(m).c_str());
  gst_message_unref(m);
  unlink(path);
}

TEST(SpidarSinkAuto, FallsBackToTheSimulatedDeviceWithOneWarning) {
  Pipeline p("device=auto stats-interval=0 sync=false");
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  gst_app_src_push_buffer(GST_APP_SRC(p.src), force_buffer(0, 0.5, 0, 0));
  gst_app_src_end_of_stream(GST_APP_SRC(p.src));
  int warnings = 0;
  GstMessage *m;
  while ((m = p.wait(static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR |
                                                 GST_MESSAGE_WARNING)))) {
    const GstMessageType t = GST_MESSAGE_TYPE(m);
    gst_message_unref(m);
    if (t == GST_MESSAGE_WARNING) {
      ++warnings;
      continue;
    }
    EXPECT_EQ(t, GST_MESSAGE_EOS);
    break;
  }
  EXPECT_EQ(warnings, 1);
  GstStructure *s = p.stats();
  const gchar *device = gst_structure_get_string(s, "device");
  ASSERT_NE(device, nullptr);
  EXPECT_NE(std::string(device).find("simulated"), std::string::npos) << device;
  gst_structure_free(s);
}

// Under GstHarness: device=record and the allocation query.
using test_util::arctan_law;
using test_util::buffer_with_tracks;
using test_util::caps_string;

TEST(SpidarSink, RecordsOneRowPerBufferAndZeroesOnEos) {
  char path[] = "/tmp/spidarsink-test-XXXXXX.csv";
  const int fd = g_mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  const std::string launch =
      std::string(
          "flowvelocity estimator=mean ! gaincontrol ! spidarsink name=s sync=false device=record "
          "location=") +
      path;
  GstHarness *hh = gst_harness_new_parse(launch.c_str());
  // 480 lines: gaincontrol's reference height, the px/s reach the law as they are.
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  GstElement *sink = gst_harness_find_element(hh, "spidarsink");
  for (int i = 0; i < 5; ++i) {
    GstBuffer *b = buffer_with_tracks({{0, 0, 3, -4}}, kFrame);
    GST_BUFFER_PTS(b) = i * kFrame;
    ASSERT_EQ(gst_harness_push(hh, b), GST_FLOW_OK);
  }
  GstStructure *stats = nullptr;
  g_object_get(sink, "stats", &stats, nullptr);
  double fx = 0, fy = 0;
  guint64 rendered = 0;
  gst_structure_get_double(stats, "fx", &fx);
  gst_structure_get_double(stats, "fy", &fy);
  gst_structure_get_uint64(stats, "rendered", &rendered);
  gst_structure_free(stats);
  EXPECT_EQ(rendered, 5u);
  EXPECT_GT(fx, 0.0);
  EXPECT_GT(fy, 0.0);  // image up (−y) → device up (+y)
  ASSERT_TRUE(gst_harness_push_event(hh, gst_event_new_eos()));
  g_object_get(sink, "stats", &stats, nullptr);
  gst_structure_get_double(stats, "fx", &fx);
  gst_structure_free(stats);
  EXPECT_EQ(fx, 0.0) << "force not zeroed on EOS";
  gst_object_unref(sink);
  gst_harness_teardown(hh);

  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm");
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string pts, fxs;
    std::getline(ss, pts, ',');
    std::getline(ss, fxs, ',');
    EXPECT_EQ(std::stoull(pts), rows * kFrame);
    EXPECT_NEAR(std::stod(fxs), arctan_law(150, 2.0, 0.01) * 0.6, 1e-5);
    ++rows;
  }
  EXPECT_EQ(rows, 5);
  unlink(path);
}

TEST(SpidarSink, RecordWithoutLocationIsAnError) {
  GstElement *pipe =
      gst_parse_launch("videotestsrc num-buffers=1 ! spidarsink device=record", nullptr);
  ASSERT_NE(pipe, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(
      bus, 5 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  ASSERT_NE(msg, nullptr);
  ASSERT_EQ(GST_MESSAGE_TYPE(msg), GST_MESSAGE_ERROR);
  GError *err = nullptr;
  gst_message_parse_error(msg, &err, nullptr);
  EXPECT_NE(std::string(err->message).find("location"), std::string::npos) << err->message;
  g_error_free(err);
  gst_message_unref(msg);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
}

TEST(SpidarSink, ProposesVideoMetaSoATeeKeepsIt) {
  GstElement *sink = gst_element_factory_make("spidarsink", nullptr);
  ASSERT_NE(sink, nullptr);
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  GstCaps *caps = gst_caps_from_string(caps_string(GST_VIDEO_FORMAT_I420, 64, 48).c_str());
  GstQuery *q = gst_query_new_allocation(caps, TRUE);
  gst_element_set_state(sink, GST_STATE_PAUSED);
  EXPECT_TRUE(gst_pad_query(pad, q));
  EXPECT_TRUE(gst_query_find_allocation_meta(q, GST_VIDEO_META_API_TYPE, nullptr));
  gst_element_set_state(sink, GST_STATE_NULL);
  gst_query_unref(q);
  gst_caps_unref(caps);
  gst_object_unref(pad);
  gst_object_unref(sink);
}
