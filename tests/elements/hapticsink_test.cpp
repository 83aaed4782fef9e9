// GstHapticSink through the smallest subclass a third party would write
// (gst/libs/gst/haptic/README.md, "Writing a sink for your device"): the
// example sink below uses the installed header only. Its "device" keeps every
// target it is handed, so the tests can see what the base hands a device.
#include <gst/app/gstappsrc.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/haptic/gsthapticsink.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <string>
#include <unistd.h>
#include <vector>

// ---- the example sink ------------------------------------------------------

struct ExampleTarget {
  double force_n[3], torque_nm[3];
  GstClockTime pts;
  gint64 at_us;  // monotonic time it was handed over (what the tests read of "when")
};

// The device: a list of targets. A real one hands them to its own thread.
struct ExampleDevice {
  std::mutex lock;
  std::vector<ExampleTarget> targets;
};

#define GST_TYPE_EXAMPLE_SINK (gst_example_sink_get_type())
G_DECLARE_FINAL_TYPE(GstExampleSink, gst_example_sink, GST, EXAMPLE_SINK, GstHapticSink)

struct _GstExampleSink {
  GstHapticSink parent;
  gboolean refuse_open;   // stands for "no such device"
  gboolean unplugged;     // stands for a device that stopped answering
  ExampleDevice *device;  // from open() to close()
};

G_DEFINE_TYPE(GstExampleSink, gst_example_sink, GST_TYPE_HAPTIC_SINK)

static gboolean example_open(GstHapticSink *sink) {
  GstExampleSink *self = GST_EXAMPLE_SINK(sink);
  if (self->refuse_open) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No example device is attached."), (nullptr));
    return FALSE;
  }
  self->device = new ExampleDevice();
  gst_haptic_sink_set_device(sink, "example device");
  return TRUE;
}

static GstFlowReturn example_set_target(GstHapticSink *sink, const gdouble force_n[3],
                                        const gdouble torque_nm[3], GstClockTime pts) {
  if (GST_EXAMPLE_SINK(sink)->unplugged) {
    GST_ELEMENT_ERROR(sink, RESOURCE, FAILED, ("The example device was unplugged."), (nullptr));
    return GST_FLOW_ERROR;
  }
  ExampleDevice *dev = GST_EXAMPLE_SINK(sink)->device;
  std::lock_guard<std::mutex> g(dev->lock);  // never held across device I/O
  dev->targets.push_back({{force_n[0], force_n[1], force_n[2]},
                          {torque_nm[0], torque_nm[1], torque_nm[2]},
                          pts,
                          g_get_monotonic_time()});
  return GST_FLOW_OK;
}

static gboolean example_get_pointer(GstHapticSink *, GstHapticPointer *p) {
  const GstHapticPointer centre = {{0.01, 0.02, 0.0}, {1, 0, 0, 0}, {0.1, 0.1, 0.1}, 0};
  *p = centre;
  return TRUE;
}

static void example_add_stats(GstHapticSink *sink, GstStructure *stats) {
  ExampleDevice *dev = GST_EXAMPLE_SINK(sink)->device;
  std::lock_guard<std::mutex> g(dev->lock);
  gst_structure_set(stats, "targets", G_TYPE_UINT, (guint)dev->targets.size(), nullptr);
}

static gboolean example_close(GstHapticSink *sink, GstStructure *final_stats) {
  example_add_stats(sink, final_stats);
  delete GST_EXAMPLE_SINK(sink)->device;
  GST_EXAMPLE_SINK(sink)->device = nullptr;
  return TRUE;
}

static void gst_example_sink_class_init(GstExampleSinkClass *klass) {
  GstHapticSinkClass *haptic = GST_HAPTIC_SINK_CLASS(klass);
  haptic->open = example_open;
  haptic->set_target = example_set_target;
  haptic->get_pointer = example_get_pointer;
  haptic->add_stats = example_add_stats;
  haptic->close = example_close;
  gst_element_class_set_static_metadata(GST_ELEMENT_CLASS(klass), "Example haptic sink",
                                        "Sink/Video/Haptic", "Keeps the targets it is handed",
                                        "gst-haptic developers");
}

static void gst_example_sink_init(GstExampleSink *self) {
  g_object_set(self, "fmax", 2.0, "tau-max", 0.1, nullptr);  // this device's limits
}

// ---- the tests --------------------------------------------------------------

namespace {

struct GstOnce {
  GstOnce() {
    gst_init(nullptr, nullptr);
    gst_element_register(nullptr, "examplesink", GST_RANK_NONE, GST_TYPE_EXAMPLE_SINK);
  }
} gst_once;

constexpr GstClockTime kFrame = GST_SECOND / 30;
const char *kCaps = "video/x-raw,format=GRAY8,width=8,height=8,framerate=30/1";

GstBuffer *force_buffer(GstClockTime pts, double fx, double fy, double fz, double tz = 0,
                        guint valid = GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR) {
  GstBuffer *b = gst_buffer_new_allocate(nullptr, 64, nullptr);
  GST_BUFFER_PTS(b) = pts;
  GST_BUFFER_DURATION(b) = kFrame;
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(b);
  f->force[0] = fx;
  f->force[1] = fy;
  f->force[2] = fz;
  f->torque[2] = tz;
  f->valid = valid;
  return b;
}

// The sink under a harness, sync=false: the tests are about what is
// rendered, not when.
struct Sink {
  GstHarness *h;
  GstElement *sink;
  explicit Sink(const std::string &props = "") {
    h = gst_harness_new_parse(("examplesink name=s sync=false " + props).c_str());
    gst_harness_set_src_caps_str(h, kCaps);
    sink = gst_harness_find_element(h, "examplesink");
  }
  ~Sink() {
    gst_object_unref(sink);
    gst_harness_teardown(h);
  }
  std::vector<ExampleTarget> targets() {
    ExampleDevice *dev = GST_EXAMPLE_SINK(sink)->device;
    std::lock_guard<std::mutex> g(dev->lock);
    return dev->targets;
  }
  GstStructure *stats() {
    GstStructure *s = nullptr;
    g_object_get(sink, "stats", &s, nullptr);
    return s;
  }
};

guint64 stat_u64(const GstStructure *s, const char *field) {
  guint64 v = 0;
  EXPECT_TRUE(gst_structure_get_uint64(s, field, &v)) << field;
  return v;
}

bool is_zero(const ExampleTarget &t) {
  for (int i = 0; i < 3; ++i)
    if (t.force_n[i] != 0.0 || t.torque_nm[i] != 0.0) return false;
  return true;
}

}  // namespace

TEST(HapticSink, HandsTheDeviceEachTargetWithinItsLimitsDirectionKept) {
  Sink s;
  // 3-4-0 N is 5 N: scaled to fmax = 2 N, direction kept; 1 N·m to 0.1 N·m.
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(0, 3.0, 4.0, 0.0, 1.0)), GST_FLOW_OK);
  // Within the limits: as it is.
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(kFrame, 0.5, -0.25, 0.1, -0.05)), GST_FLOW_OK);
  // Only valid components, nothing non-finite: x NaN → 0, z not valid → 0.
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(2 * kFrame, NAN, 1.0, 7.0, 0,
                                               GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y)),
            GST_FLOW_OK);
  const std::vector<ExampleTarget> t = s.targets();
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[0].force_n[0], 1.2, 1e-12);
  EXPECT_NEAR(t[0].force_n[1], 1.6, 1e-12);
  EXPECT_NEAR(t[0].torque_nm[2], 0.1, 1e-12);
  EXPECT_EQ(t[0].pts, 0u);
  EXPECT_EQ(t[1].force_n[0], 0.5);
  EXPECT_EQ(t[1].force_n[1], -0.25);
  EXPECT_EQ(t[1].force_n[2], 0.1);
  EXPECT_EQ(t[1].torque_nm[2], -0.05);
  EXPECT_EQ(t[1].pts, kFrame);
  EXPECT_EQ(t[2].force_n[0], 0.0);
  EXPECT_EQ(t[2].force_n[1], 1.0);
  EXPECT_EQ(t[2].force_n[2], 0.0);
  GstStructure *st = s.stats();
  EXPECT_EQ(stat_u64(st, "rendered"), 3u);
  EXPECT_EQ(stat_u64(st, "clamped-targets"), 1u);
  EXPECT_STREQ(gst_structure_get_string(st, "device"), "example device");
  guint targets = 0;
  EXPECT_TRUE(gst_structure_get_uint(st, "targets", &targets));  // the subclass's own field
  EXPECT_EQ(targets, 3u);
  gst_structure_free(st);
}

TEST(HapticSink, ZeroesTheDeviceOnEosAndFlush) {
  Sink s;
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(0, 1.0, 0, 0)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(s.h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(s.h, gst_event_new_flush_stop(TRUE)));
  std::vector<ExampleTarget> t = s.targets();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_FALSE(is_zero(t[0]));
  EXPECT_TRUE(is_zero(t[1])) << "no zero on flush";
  gst_harness_set_src_caps_str(s.h, kCaps);  // a flush forgets the segment
  ASSERT_TRUE(gst_harness_push_event(s.h, gst_event_new_segment([] {
                                       static GstSegment seg;
                                       gst_segment_init(&seg, GST_FORMAT_TIME);
                                       return &seg;
                                     }())));
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(kFrame, 0, 1.0, 0)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(s.h, gst_event_new_eos()));
  t = s.targets();
  ASSERT_EQ(t.size(), 4u);
  EXPECT_FALSE(is_zero(t[2]));
  EXPECT_TRUE(is_zero(t[3])) << "no zero on EOS";
  GstStructure *st = s.stats();
  EXPECT_EQ(stat_u64(st, "zeroed"), 2u);
  double fy = -1;
  gst_structure_get_double(st, "fy", &fy);
  EXPECT_EQ(fy, 0.0);
  gst_structure_free(st);
}

namespace {

// appsrc ! examplesink sync=true: `n` frames of `frame` each with force, then
// EOS; returns the targets once EOS has reached the bus, or after
// `stop_after_us` when that is given (the pipeline then goes to NULL with
// the stream not finished).
std::vector<ExampleTarget> play_with_clock(int n, GstClockTime frame, bool durations,
                                           gint64 stop_after_us = 0,
                                           gint64 *stopped_in_us = nullptr) {
  GstElement *pipe = gst_parse_launch(
      "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=8,height=8,framerate=10/1 "
      "! examplesink name=s sync=true",
      nullptr);
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  for (int i = 0; i < n; ++i) {
    GstBuffer *b = force_buffer(i * frame, 1.0, 0, 0);
    GST_BUFFER_DURATION(b) = durations ? frame : GST_CLOCK_TIME_NONE;
    gst_app_src_push_buffer(GST_APP_SRC(src), b);
  }
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  GstBus *bus = gst_element_get_bus(pipe);
  if (stop_after_us > 0) {
    g_usleep(stop_after_us);
  } else {
    GstMessage *m = gst_bus_timed_pop_filtered(
        bus, 10 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    EXPECT_NE(m, nullptr);
    if (m) {
      EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
      gst_message_unref(m);
    }
  }
  std::vector<ExampleTarget> t;
  {
    ExampleDevice *dev = GST_EXAMPLE_SINK(sink)->device;
    std::lock_guard<std::mutex> g(dev->lock);
    t = dev->targets;
  }
  const gint64 t0 = g_get_monotonic_time();
  gst_element_set_state(pipe, GST_STATE_NULL);
  if (stopped_in_us) *stopped_in_us = g_get_monotonic_time() - t0;
  gst_object_unref(bus);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  return t;
}

}  // namespace

// With the clock, the last frame is felt for as long as it is seen: its
// zero comes when it ends, not the moment EOS arrives behind it.
TEST(HapticSink, AtEosTheLastFramesForceLastsUntilTheFrameEnds) {
  const GstClockTime frame = GST_SECOND / 10;  // 100 ms
  for (bool durations : {true, false}) {
    const std::vector<ExampleTarget> t = play_with_clock(3, frame, durations);
    ASSERT_EQ(t.size(), 4u) << "three frames and one zero";
    EXPECT_FALSE(is_zero(t[2]));
    ASSERT_TRUE(is_zero(t[3]));
    const double held_ms = (t[3].at_us - t[2].at_us) / 1000.0;
    const double frame_ms = (t[2].at_us - t[1].at_us) / 1000.0;
    std::printf("durations %s: frames %.1f ms apart, the last held %.1f ms before zero\n",
                durations ? "set" : "none", frame_ms, held_ms);
    EXPECT_GE(held_ms, 80.0) << "the last frame's force was cut short";
    EXPECT_LE(held_ms, 1000.0);
  }
}

// A stop while the last frame is held ends the hold: no hang, still zero.
TEST(HapticSink, AStopDuringTheLastFramesHoldEndsItAndZeroes) {
  gint64 stopped_in_us = 0;
  // One frame of 30 s (durations set): the hold would last 30 s.
  const std::vector<ExampleTarget> t =
      play_with_clock(1, 30 * GST_SECOND, true, 300 * 1000, &stopped_in_us);
  ASSERT_EQ(t.size(), 1u) << "held: no zero yet 0.3 s into a 30 s frame";
  EXPECT_LT(stopped_in_us, 3 * 1000 * 1000) << "the hold did not end at the state change";
}

TEST(HapticSink, ZeroesTheDeviceOnPause) {
  GstElement *pipe = gst_parse_launch(
      "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=8,height=8,framerate=30/1 "
      "! examplesink name=s sync=false",
      nullptr);
  ASSERT_NE(pipe, nullptr);
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
  ASSERT_NE(gst_element_set_state(pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  gst_app_src_push_buffer(GST_APP_SRC(src), force_buffer(0, 1.0, 0, 0));
  ExampleDevice *dev = nullptr;
  for (int i = 0; i < 200; ++i) {  // wait for the buffer to be rendered
    GstStructure *st = nullptr;
    g_object_get(sink, "stats", &st, nullptr);
    guint64 rendered = 0;
    gst_structure_get_uint64(st, "rendered", &rendered);
    gst_structure_free(st);
    if (rendered == 1) break;
    g_usleep(10 * 1000);
  }
  ASSERT_EQ(gst_element_get_state(pipe, nullptr, nullptr, 5 * GST_SECOND),
            GST_STATE_CHANGE_SUCCESS);
  gst_element_set_state(pipe, GST_STATE_PAUSED);
  dev = GST_EXAMPLE_SINK(sink)->device;
  {
    std::lock_guard<std::mutex> g(dev->lock);
    ASSERT_EQ(dev->targets.size(), 2u);
    EXPECT_EQ(dev->targets[0].force_n[0], 1.0);
    EXPECT_TRUE(is_zero(dev->targets[1])) << "no zero on pause";
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(pipe);
}

TEST(HapticSink, RecordsTheRenderedForceOneRowPerBuffer) {
  char path[] = "/tmp/hapticsink-test-XXXXXX";
  const int fd = g_mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  {
    Sink s(std::string("location=") + path);
    ASSERT_EQ(gst_harness_push(s.h, force_buffer(0, 3.0, 4.0, 0.0)), GST_FLOW_OK);
    ASSERT_EQ(gst_harness_push(s.h, force_buffer(GST_CLOCK_TIME_NONE, 0.5, 0, 0, 0.02)),
              GST_FLOW_OK);
    ASSERT_TRUE(gst_harness_push_event(s.h, gst_event_new_eos()));
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm");
  std::getline(in, line);
  EXPECT_EQ(line, "0,1.200000,1.600000,0.000000,0.000000,0.000000,0.000000");  // after fmax
  std::getline(in, line);
  EXPECT_EQ(line, "-1,0.500000,0.000000,0.000000,0.000000,0.000000,0.020000");  // no PTS: -1
  EXPECT_FALSE(std::getline(in, line)) << "extra row: " << line;
  unlink(path);
}

TEST(HapticSink, SendsThePointerUpstreamOncePerRenderedFrame) {
  GstHarness *h = gst_harness_new_parse("identity name=up ! examplesink sync=false");
  gst_harness_set_src_caps_str(h, kCaps);
  GstElement *up = gst_harness_find_element(h, "identity");
  GstPad *pad = gst_element_get_static_pad(up, "src");
  struct Seen {
    int pointers = 0;
    GstHapticPointer last{};
  } seen;
  gst_pad_add_probe(
      pad, GST_PAD_PROBE_TYPE_EVENT_UPSTREAM,
      [](GstPad *, GstPadProbeInfo *info, gpointer data) {
        auto *sn = static_cast<Seen *>(data);
        if (gst_haptic_pointer_event_parse(GST_PAD_PROBE_INFO_EVENT(info), &sn->last))
          ++sn->pointers;
        return GST_PAD_PROBE_OK;
      },
      &seen, nullptr);
  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(gst_harness_push(h, force_buffer(i * kFrame, 0.1, 0, 0)), GST_FLOW_OK);
  EXPECT_EQ(seen.pointers, 4);
  EXPECT_EQ(seen.last.position[1], 0.02);
  EXPECT_EQ(seen.last.workspace[0], 0.1);
  EXPECT_EQ(seen.last.orientation[0], 1.0);
  GstElement *sink = gst_harness_find_element(h, "examplesink");
  g_object_set(sink, "pointer", FALSE, nullptr);
  ASSERT_EQ(gst_harness_push(h, force_buffer(4 * kFrame, 0.1, 0, 0)), GST_FLOW_OK);
  EXPECT_EQ(seen.pointers, 4) << "pointer=false still sends";
  gst_object_unref(sink);
  gst_object_unref(pad);
  gst_object_unref(up);
  gst_harness_teardown(h);
}

TEST(HapticSink, PostsTheStatsAsAnElementMessage) {
  Sink s("stats-interval=1");
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(s.sink, bus);
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(0, 0.5, 0, 0)), GST_FLOW_OK);
  GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
  ASSERT_NE(m, nullptr);
  const GstStructure *st = gst_message_get_structure(m);
  EXPECT_TRUE(gst_structure_has_name(st, "examplesink-stats")) << gst_structure_get_name(st);
  EXPECT_EQ(stat_u64(st, "rendered"), 1u);
  double fx = 0;
  EXPECT_TRUE(gst_structure_get_double(st, "fx", &fx));
  EXPECT_EQ(fx, 0.5);
  EXPECT_TRUE(gst_structure_has_field(st, "targets"));
  gst_message_unref(m);
  gst_element_set_bus(s.sink, nullptr);
  gst_object_unref(bus);
}

TEST(HapticSink, WarnsOnceWhenTheVideoCarriesNoForce) {
  Sink s;
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(s.sink, bus);
  for (int i = 0; i < 3; ++i) {
    GstBuffer *b = gst_buffer_new_allocate(nullptr, 64, nullptr);
    GST_BUFFER_PTS(b) = i * kFrame;
    ASSERT_EQ(gst_harness_push(s.h, b), GST_FLOW_OK);
  }
  int warnings = 0;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    GError *e = nullptr;
    gst_message_parse_warning(m, &e, nullptr);
    EXPECT_NE(std::string(e->message).find("gaincontrol"), std::string::npos) << e->message;
    g_error_free(e);
    gst_message_unref(m);
    ++warnings;
  }
  EXPECT_EQ(warnings, 1);
  const std::vector<ExampleTarget> t = s.targets();
  ASSERT_EQ(t.size(), 3u);
  EXPECT_TRUE(is_zero(t[2]));
  gst_element_set_bus(s.sink, nullptr);
  gst_object_unref(bus);
}

TEST(HapticSink, AnOpenFailureIsAnErrorMessage) {
  GstElement *pipe = gst_parse_launch("videotestsrc num-buffers=3 ! examplesink name=s", nullptr);
  ASSERT_NE(pipe, nullptr);
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
  GST_EXAMPLE_SINK(sink)->refuse_open = TRUE;
  EXPECT_EQ(gst_element_set_state(pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 5 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_ERROR);
  GError *e = nullptr;
  gst_message_parse_error(m, &e, nullptr);
  EXPECT_EQ(e->domain, GST_RESOURCE_ERROR);
  EXPECT_STREQ(e->message, "No example device is attached.");
  g_error_free(e);
  gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
}

TEST(HapticSink, ADeviceThatFailsEndsTheStreamWithItsError) {
  Sink s;
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(s.sink, bus);
  ASSERT_EQ(gst_harness_push(s.h, force_buffer(0, 0.5, 0, 0)), GST_FLOW_OK);
  GST_EXAMPLE_SINK(s.sink)->unplugged = TRUE;
  EXPECT_EQ(gst_harness_push(s.h, force_buffer(kFrame, 0.5, 0, 0)), GST_FLOW_ERROR);
  GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  ASSERT_NE(m, nullptr);
  GError *e = nullptr;
  gst_message_parse_error(m, &e, nullptr);
  EXPECT_STREQ(e->message, "The example device was unplugged.");
  g_error_free(e);
  gst_message_unref(m);
  GstStructure *st = s.stats();
  EXPECT_EQ(stat_u64(st, "rendered"), 1u);  // the failed buffer was not rendered
  gst_structure_free(st);
  GST_EXAMPLE_SINK(s.sink)->unplugged = FALSE;  // so the teardown's zero reaches the list
  gst_element_set_bus(s.sink, nullptr);
  gst_object_unref(bus);
}

TEST(HapticSink, LimitsRefuseAZeroFmaxAndAcceptNoTorque) {
  GParamSpec *fmax = g_object_class_find_property(
      G_OBJECT_CLASS(g_type_class_peek(GST_TYPE_EXAMPLE_SINK)), "fmax");
  GParamSpec *tau = g_object_class_find_property(
      G_OBJECT_CLASS(g_type_class_peek(GST_TYPE_EXAMPLE_SINK)), "tau-max");
  ASSERT_NE(fmax, nullptr);
  ASSERT_NE(tau, nullptr);
  EXPECT_GT(G_PARAM_SPEC_DOUBLE(fmax)->minimum, 0.0);
  EXPECT_EQ(G_PARAM_SPEC_DOUBLE(tau)->minimum, 0.0);
}
