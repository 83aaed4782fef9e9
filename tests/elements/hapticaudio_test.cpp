// hapticaudio: the audio it makes against the forces it is given. Held
// forces give an envelope within 2 % of |F|/fmax of full scale, the carrier
// is at `frequency`, buffer edges are no discontinuity (second difference
// below -60 dBFS), timestamps run on without a gap and sit on the video's,
// a flush restarts from silence, EOS fades out, channels and S16LE, and a
// WAV file through wavenc.
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace {

constexpr GstClockTime kFrameNs = 40 * GST_MSECOND;  // 25 fps
constexpr int kRate = 48000;

GstBuffer *frame(GstClockTime pts, double fx, double fy, double fz = 0) {
  GstBuffer *b = gst_buffer_new_allocate(nullptr, 16 * 16, nullptr);
  gst_buffer_memset(b, 0, 0, 16 * 16);
  GST_BUFFER_PTS(b) = pts;
  GST_BUFFER_DURATION(b) = kFrameNs;
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(b);
  f->force[0] = fx;
  f->force[1] = fy;
  f->force[2] = fz;
  f->valid = GST_HAPTIC_DOF_LINEAR;
  return b;
}

struct Out {
  std::vector<float> samples;     // interleaved, as floats of full scale
  std::vector<size_t> edges;      // frame index where each buffer starts
  std::vector<GstClockTime> pts;  // per buffer
  std::vector<GstClockTime> dur;
  std::vector<bool> discont;
  int channels = 0;
};

class HapticAudioTest : public ::testing::Test {
 protected:
  void SetUp() override { gst_init(nullptr, nullptr); }
  void TearDown() override {
    if (pipe_) {
      gst_element_set_state(pipe_, GST_STATE_NULL);
      gst_object_unref(src_);
      if (sink_) gst_object_unref(sink_);
      gst_object_unref(e_);
      gst_object_unref(pipe_);
    }
  }
  void launch(const std::string &props, const std::string &caps = "format=F32LE,rate=48000") {
    const std::string desc =
        "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=16,height=16,"
        "framerate=25/1 ! hapticaudio name=e " +
        props + " ! audio/x-raw," + caps + " ! appsink name=out sync=false";
    GError *err = nullptr;
    pipe_ = gst_parse_launch(desc.c_str(), &err);
    ASSERT_EQ(err, nullptr) << err->message;
    src_ = gst_bin_get_by_name(GST_BIN(pipe_), "src");
    sink_ = gst_bin_get_by_name(GST_BIN(pipe_), "out");
    e_ = gst_bin_get_by_name(GST_BIN(pipe_), "e");
    ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  }
  void push(GstBuffer *b) { ASSERT_EQ(gst_app_src_push_buffer(GST_APP_SRC(src_), b), GST_FLOW_OK); }
  // Pulls until EOS (after end_of_stream) or `n` buffers.
  void pull(Out *out, size_t n = SIZE_MAX) {
    size_t got = 0;
    while (got < n) {
      GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink_), 10 * GST_SECOND);
      if (!s) break;
      GstBuffer *b = gst_sample_get_buffer(s);
      GstStructure *st = gst_caps_get_structure(gst_sample_get_caps(s), 0);
      gst_structure_get_int(st, "channels", &out->channels);
      const bool s16 = std::string(gst_structure_get_string(st, "format")) == "S16LE";
      GstMapInfo map;
      gst_buffer_map(b, &map, GST_MAP_READ);
      out->edges.push_back(out->samples.size() / out->channels);
      if (s16) {
        const auto *p = reinterpret_cast<const int16_t *>(map.data);
        for (size_t i = 0; i < map.size / 2; ++i) out->samples.push_back(p[i] / 32767.0f);
      } else {
        const auto *p = reinterpret_cast<const float *>(map.data);
        out->samples.insert(out->samples.end(), p, p + map.size / 4);
      }
      gst_buffer_unmap(b, &map);
      out->pts.push_back(GST_BUFFER_PTS(b));
      out->dur.push_back(GST_BUFFER_DURATION(b));
      out->discont.push_back(GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DISCONT));
      gst_sample_unref(s);
      ++got;
    }
  }
  GstElement *pipe_ = nullptr, *src_ = nullptr, *sink_ = nullptr, *e_ = nullptr;
};

// The worst |x[n] - 2x[n-1] + x[n-2]| of channel c at the buffer edges, dBFS.
double edge_db(const Out &o, int c, size_t from_edge = 1) {
  double worst = 1e-12;
  for (size_t k = from_edge; k < o.edges.size(); ++k) {
    const size_t n = o.edges[k];
    if (n < 2 || n >= o.samples.size() / o.channels) continue;
    auto x = [&](size_t i) { return static_cast<double>(o.samples[i * o.channels + c]); };
    worst = std::max(worst, std::fabs(x(n) - 2 * x(n - 1) + x(n - 2)));
  }
  return 20 * std::log10(worst);
}

}  // namespace

TEST_F(HapticAudioTest, EnvelopeCarrierEdgesAndTimestamps) {
  launch("fmax=2.0");
  // |F| held for 5 frames (200 ms) at each of these levels, on a 25 fps video
  // that starts at 1 s.
  const std::vector<double> levels_n = {0.4, 1.6, 0.9, 2.0, 0.1, 1.2};
  const GstClockTime t0 = GST_SECOND;
  int i = 0;
  for (double m : levels_n)
    for (int k = 0; k < 5; ++k, ++i) push(frame(t0 + i * kFrameNs, 0.6 * m, -0.8 * m));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  Out o;
  pull(&o);
  ASSERT_EQ(o.channels, 1);
  const int spf = kRate / 25;  // samples per frame
  // Timestamps: on the video's, without a gap.
  ASSERT_GE(o.pts.size(), static_cast<size_t>(i));
  for (int k = 0; k < i; ++k) EXPECT_EQ(o.pts[k], t0 + k * kFrameNs) << k;
  for (size_t k = 1; k < o.pts.size(); ++k) EXPECT_EQ(o.pts[k], o.pts[k - 1] + o.dur[k - 1]) << k;
  EXPECT_TRUE(o.discont[0]);
  EXPECT_EQ(o.samples.size(), static_cast<size_t>(i * spf + kRate / 100));  // + 10 ms fade
  // Envelope: in the last 3 frames of each hold the peak of every 25 ms
  // carrier period is |F|/fmax, within 2 % of full scale.
  const int period = kRate / 40;
  double worst = 0;
  for (size_t h = 0; h < levels_n.size(); ++h) {
    const double want = levels_n[h] / 2.0;
    for (size_t s = (h * 5 + 2) * spf; s + period <= (h * 5 + 5) * spf; s += period) {
      float peak = 0;
      for (size_t j = s; j < s + period; ++j) peak = std::max(peak, std::fabs(o.samples[j]));
      worst = std::max(worst, std::fabs(peak - want));
    }
  }
  std::printf("envelope: worst |peak - |F|/fmax| %.5f of full scale\n", worst);
  EXPECT_LT(worst, 0.02);
  // Carrier: rising zero crossings per second over the held part.
  // (first to last rising zero crossing: whole periods over their time).
  int rising = 0;
  size_t first = 0, last = 0;
  for (size_t j = 1; j < static_cast<size_t>(i * spf); ++j)
    if (o.samples[j - 1] < 0 && o.samples[j] >= 0) {
      if (rising++ == 0) first = j;
      last = j;
    }
  const double f_hz = (rising - 1) / ((last - first) / static_cast<double>(kRate));
  std::printf("carrier: %.2f Hz (frequency=40)\n", f_hz);
  EXPECT_NEAR(f_hz, 40, 0.1);
  // Edges: no click.
  const double db = edge_db(o, 0);
  std::printf("buffer edges: worst second difference %.1f dBFS over %zu edges\n", db,
              o.edges.size() - 1);
  EXPECT_LT(db, -60);
  // EOS: faded to silence.
  EXPECT_LT(std::fabs(o.samples.back()), 1e-3);
}

// A flush and a new segment (what a flushing seek brings) under GstHarness:
// the audio after it starts from silence at the new video time.
TEST(HapticAudioFlush, FlushRestartsFromSilence) {
  gst_init(nullptr, nullptr);
  GstHarness *h = gst_harness_new_parse("hapticaudio fmax=1.0 frequency=60");
  gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=16,height=16,framerate=25/1");
  gst_harness_set_sink_caps_str(
      h, "audio/x-raw,format=F32LE,rate=48000,channels=1,layout=interleaved");
  for (int k = 0; k < 10; ++k)
    ASSERT_EQ(gst_harness_push(h, frame(k * kFrameNs, 0.8, 0)), GST_FLOW_OK);
  Out a, b;
  a.channels = b.channels = 1;
  auto take = [&](Out *o) {
    while (GstBuffer *buf = gst_harness_try_pull(h)) {
      GstMapInfo map;
      gst_buffer_map(buf, &map, GST_MAP_READ);
      o->edges.push_back(o->samples.size());
      const auto *p = reinterpret_cast<const float *>(map.data);
      o->samples.insert(o->samples.end(), p, p + map.size / 4);
      gst_buffer_unmap(buf, &map);
      o->pts.push_back(GST_BUFFER_PTS(buf));
      o->discont.push_back(GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_DISCONT));
      gst_buffer_unref(buf);
    }
  };
  take(&a);
  ASSERT_EQ(a.pts.size(), 10u);
  float last_peak = 0;  // sounding when the flush comes: the last 20 ms
  for (size_t j = a.samples.size() - 960; j < a.samples.size(); ++j)
    last_peak = std::max(last_peak, std::fabs(a.samples[j]));
  EXPECT_NEAR(last_peak, 0.8, 0.02);
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  seg.start = seg.time = 5 * GST_SECOND;
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_segment(&seg)));
  for (int k = 0; k < 10; ++k)
    ASSERT_EQ(gst_harness_push(h, frame(5 * GST_SECOND + k * kFrameNs, 0.8, 0)), GST_FLOW_OK);
  take(&b);
  gst_harness_teardown(h);
  ASSERT_EQ(b.pts.size(), 10u);
  EXPECT_EQ(b.pts[0], 5 * GST_SECOND);
  EXPECT_TRUE(b.discont[0]);
  EXPECT_EQ(b.samples[0], 0.0f);  // from silence: no step at the seek
  const double db = edge_db(b, 0);
  std::printf("after flush: worst second difference at edges %.1f dBFS\n", db);
  EXPECT_LT(db, -60);
}

TEST_F(HapticAudioTest, TwoChannelsBySignOfXThreeByAxisS16) {
  launch("channels=2 fmax=1.0", "format=S16LE,rate=16000");
  for (int k = 0; k < 6; ++k) push(frame(k * kFrameNs, -0.5, 0));
  for (int k = 6; k < 12; ++k) push(frame(k * kFrameNs, 0.7, 0));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  Out o;
  pull(&o);
  ASSERT_EQ(o.channels, 2);
  const int spf = 16000 / 25;
  auto peak = [&](int c, int f0, int f1) {
    float p = 0;
    for (int j = f0 * spf; j < f1 * spf; ++j) p = std::max(p, std::fabs(o.samples[2 * j + c]));
    return p;
  };
  EXPECT_NEAR(peak(0, 2, 6), 0.5, 0.02);  // left while fx < 0
  EXPECT_NEAR(peak(1, 2, 6), 0.0, 1e-4);
  EXPECT_NEAR(peak(0, 8, 12), 0.0, 1e-4);  // right while fx > 0
  EXPECT_NEAR(peak(1, 8, 12), 0.7, 0.02);
}

TEST_F(HapticAudioTest, ThreeChannelsOnePerAxis) {
  launch("channels=3 fmax=1.0");
  for (int k = 0; k < 8; ++k) push(frame(k * kFrameNs, 0.2, -0.5, 0.9));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  Out o;
  pull(&o);
  ASSERT_EQ(o.channels, 3);
  const int spf = kRate / 25;
  const double want[3] = {0.2, 0.5, 0.9};
  for (int c = 0; c < 3; ++c) {
    float p = 0;
    for (int j = 3 * spf; j < 8 * spf; ++j) p = std::max(p, std::fabs(o.samples[3 * j + c]));
    EXPECT_NEAR(p, want[c], 0.02) << c;
  }
}

TEST(HapticAudioWav, WavencWritesTheStream) {
  gst_init(nullptr, nullptr);
  const std::string wav = ::testing::TempDir() + "hapticaudio.wav";
  const std::string desc =
      "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=16,height=16,"
      "framerate=25/1 ! hapticaudio ! audio/x-raw,format=S16LE,rate=44100 ! wavenc ! filesink "
      "location=" +
      wav;
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
  ASSERT_EQ(err, nullptr) << err->message;
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  for (int k = 0; k < 25; ++k)
    gst_app_src_push_buffer(GST_APP_SRC(src), frame(k * kFrameNs, 0.5, 0));
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 30 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
  gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(pipe);
  struct stat st {};
  ASSERT_EQ(stat(wav.c_str(), &st), 0);
  // 1 s of 44.1 kHz mono S16 plus the 10 ms fade (441 samples) and the header.
  EXPECT_EQ(st.st_size, 44 + 2 * (44100 + 441));
}
