// hapticoverlay under GstHarness: hand-made metas drawn on uniform frames.
#include <gst/base/gstbasetransform.h>
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "harness_util.h"

using test_util::buffer_from_gray;
using test_util::caps_string;

namespace {

constexpr int kW = 320, kH = 240;
constexpr guint8 kGrey = 100;

// A uniform frame: luma (or R, G, B) kGrey, chroma neutral, padding zero.
GstBuffer *uniform_buffer(GstVideoFormat format) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, format, kW, kH);
  if (GST_VIDEO_INFO_IS_YUV(&info) || GST_VIDEO_INFO_IS_GRAY(&info))
    return buffer_from_gray(cv::Mat(kH, kW, CV_8UC1, cv::Scalar(kGrey)), format, 0,
                            GST_SECOND / 30);
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  gst_buffer_memset(buf, 0, 0, GST_VIDEO_INFO_SIZE(&info));
  GstVideoFrame frame;
  gst_video_frame_map(&frame, &info, buf, GST_MAP_WRITE);
  for (guint c = 0; c < 3; ++c) {
    auto *data = static_cast<guint8 *>(GST_VIDEO_FRAME_COMP_DATA(&frame, c));
    const int stride = GST_VIDEO_FRAME_COMP_STRIDE(&frame, c);
    const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE(&frame, c);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) data[y * stride + x * pstride] = kGrey;
  }
  gst_video_frame_unmap(&frame);
  GST_BUFFER_PTS(buf) = 0;
  GST_BUFFER_DURATION(buf) = GST_SECOND / 30;
  return buf;
}

std::vector<guint8> bytes_of(GstBuffer *buf) {
  std::vector<guint8> b(gst_buffer_get_size(buf));
  gst_buffer_extract(buf, 0, b.data(), b.size());
  return b;
}

// Component c at frame pixel (x, y); chroma at the subsampled position.
int comp_at(GstBuffer *buf, GstVideoFormat format, guint c, int x, int y) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, format, kW, kH);
  GstVideoFrame frame;
  if (!gst_video_frame_map(
          &frame, &info, buf,
          static_cast<GstMapFlags>(GST_MAP_READ | GST_VIDEO_FRAME_MAP_FLAG_NO_REF)))
    return -1;
  const GstVideoFormatInfo *finfo = info.finfo;
  const int cx = x >> GST_VIDEO_FORMAT_INFO_W_SUB(finfo, c);
  const int cy = y >> GST_VIDEO_FORMAT_INFO_H_SUB(finfo, c);
  const auto *data = static_cast<const guint8 *>(GST_VIDEO_FRAME_COMP_DATA(&frame, c));
  const int v = data[cy * GST_VIDEO_FRAME_COMP_STRIDE(&frame, c) +
                     cx * GST_VIDEO_FRAME_COMP_PSTRIDE(&frame, c)];
  gst_video_frame_unmap(&frame);
  return v;
}

// Whether any pixel within r px of (x, y) differs from the uniform frame in
// its first component (luma, or red).
bool changed_near(GstBuffer *buf, GstVideoFormat format, int x, int y, int r = 1) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int xx = std::clamp(x + dx, 0, kW - 1), yy = std::clamp(y + dy, 0, kH - 1);
      if (comp_at(buf, format, 0, xx, yy) != kGrey) return true;
    }
  return false;
}

int changed_count(GstBuffer *buf, GstVideoFormat format) {
  int n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) n += comp_at(buf, format, 0, x, y) != kGrey;
  return n;
}

// One track 40 px to the right along y = 40, one new feature, one lost one,
// and the region (150, 100) 100 × 80.
void add_tracks(GstBuffer *buf) {
  GstHapticTracksMeta *m = gst_buffer_add_haptic_tracks_meta(buf, 3);
  m->roi = GstHapticRect{150, 100, 100, 80};
  m->dt = GST_SECOND / 30;
  m->tracks[0] = GstHapticTrack{1, 5, 40, 40, 100, 40, GST_HAPTIC_TRACK_TRACKED, {0, 0, 0}};
  m->tracks[1] = GstHapticTrack{2, 0, 200, 60, 200, 60, GST_HAPTIC_TRACK_NEW, {0, 0, 0}};
  m->tracks[2] = GstHapticTrack{3, 9, 280, 220, 300, 220, GST_HAPTIC_TRACK_LOST, {0, 0, 0}};
}

void add_force(GstBuffer *buf, double fx_n, double fy_n) {
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(buf);
  f->force[0] = fx_n;
  f->force[1] = fy_n;
  f->force[2] = 0;
  f->valid = GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y;
  f->law = GST_HAPTIC_LAW_ARCTAN;
}

GstHarness *overlay(const std::string &props, GstVideoFormat format) {
  GstHarness *hh = gst_harness_new_parse(("hapticoverlay " + props).c_str());
  gst_harness_set_src_caps_str(hh, caps_string(format, kW, kH).c_str());
  return hh;
}

GstBaseTransform *element_of(GstHarness *hh) {
  GstElement *e = gst_harness_find_element(hh, "hapticoverlay");
  gst_object_unref(e);  // the harness keeps it alive
  return GST_BASE_TRANSFORM(e);
}

}  // namespace

class OverlayFormats : public ::testing::TestWithParam<GstVideoFormat> {};

TEST_P(OverlayFormats, TrackArrowAndRegionDrawnNothingElse) {
  const GstVideoFormat format = GetParam();
  GstHarness *hh = overlay("draw-force=false", format);
  GstBuffer *in = uniform_buffer(format);
  add_tracks(in);
  ASSERT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(hh);
  ASSERT_NE(out, nullptr);

  // Along the track arrow, its head and the new feature's dot.
  for (int x : {45, 60, 80, 98}) EXPECT_TRUE(changed_near(out, format, x, 40)) << "x " << x;
  EXPECT_TRUE(changed_near(out, format, 200, 60));
  // The region's four sides.
  EXPECT_TRUE(changed_near(out, format, 200, 100));
  EXPECT_TRUE(changed_near(out, format, 200, 179));
  EXPECT_TRUE(changed_near(out, format, 150, 140));
  EXPECT_TRUE(changed_near(out, format, 249, 140));
  // Far from all of them: inside the region, the corners, the lost track,
  // beyond the arrow's head, where the gauge would be without draw-force.
  for (auto [x, y] : std::vector<std::pair<int, int>>{
           {200, 140}, {10, 230}, {310, 10}, {290, 220}, {110, 40}, {70, 60}, {20, 15}})
    EXPECT_FALSE(changed_near(out, format, x, y, 2)) << "(" << x << ", " << y << ")";
  EXPECT_LT(changed_count(out, format), kW * kH / 10);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, OverlayFormats,
    ::testing::Values(GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_YV12,
                      GST_VIDEO_FORMAT_Y42B, GST_VIDEO_FORMAT_Y444, GST_VIDEO_FORMAT_NV12,
                      GST_VIDEO_FORMAT_NV21, GST_VIDEO_FORMAT_BGRx, GST_VIDEO_FORMAT_RGBx,
                      GST_VIDEO_FORMAT_xRGB, GST_VIDEO_FORMAT_ABGR, GST_VIDEO_FORMAT_RGB,
                      GST_VIDEO_FORMAT_BGR),
    [](const auto &info) { return std::string(gst_video_format_to_string(info.param)); });

// I420 draws in colour: the region's yellow reaches the chroma planes
// (U below neutral, V above), the chroma far from it stays neutral.
TEST(Overlay, I420ChromaCarriesColour) {
  GstHarness *hh = overlay("draw-force=false draw-tracks=false", GST_VIDEO_FORMAT_I420);
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_I420);
  add_tracks(in);
  gst_harness_push(hh, in);
  GstBuffer *out = gst_harness_pull(hh);
  int u_min = 255, v_max = 0;
  for (int y = 98; y <= 102; ++y) {
    u_min = std::min(u_min, comp_at(out, GST_VIDEO_FORMAT_I420, 1, 200, y));
    v_max = std::max(v_max, comp_at(out, GST_VIDEO_FORMAT_I420, 2, 200, y));
  }
  EXPECT_LT(u_min, 100);
  EXPECT_GT(v_max, 135);
  EXPECT_EQ(comp_at(out, GST_VIDEO_FORMAT_I420, 1, 200, 140), 128);
  EXPECT_EQ(comp_at(out, GST_VIDEO_FORMAT_I420, 2, 20, 220), 128);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

// Packed colour in the right byte order: yellow is red and green, not blue.
TEST(Overlay, PackedColourOrder) {
  for (GstVideoFormat format : {GST_VIDEO_FORMAT_BGRx, GST_VIDEO_FORMAT_RGBx, GST_VIDEO_FORMAT_xRGB,
                                GST_VIDEO_FORMAT_ABGR, GST_VIDEO_FORMAT_BGR}) {
    GstHarness *hh = overlay("draw-force=false draw-tracks=false", format);
    GstBuffer *in = uniform_buffer(format);
    add_tracks(in);
    gst_harness_push(hh, in);
    GstBuffer *out = gst_harness_pull(hh);
    bool yellow = false;
    for (int y = 98; y <= 102; ++y) {
      const int r = comp_at(out, format, 0, 200, y), g = comp_at(out, format, 1, 200, y),
                b = comp_at(out, format, 2, 200, y);
      yellow |= r > 200 && g > 170 && b < 60;
    }
    EXPECT_TRUE(yellow) << gst_video_format_to_string(format);
    gst_buffer_unref(out);
    gst_harness_teardown(hh);
  }
}

TEST(Overlay, DisabledIsPassthroughSameBufferSameBytes) {
  GstHarness *hh = overlay("enabled=false", GST_VIDEO_FORMAT_I420);
  EXPECT_TRUE(gst_base_transform_is_passthrough(element_of(hh)));
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_I420);
  add_tracks(in);
  add_force(in, 1.0, 1.0);
  const std::vector<guint8> before = bytes_of(in);
  ASSERT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(hh);
  EXPECT_EQ(out, in) << "not passed through";
  EXPECT_EQ(bytes_of(out), before);
  gst_buffer_unref(out);

  // Enabled again while running: it draws.
  g_object_set(element_of(hh), "enabled", TRUE, nullptr);
  EXPECT_FALSE(gst_base_transform_is_passthrough(element_of(hh)));
  in = uniform_buffer(GST_VIDEO_FORMAT_I420);
  add_tracks(in);
  gst_harness_push(hh, in);
  out = gst_harness_pull(hh);
  EXPECT_NE(bytes_of(out), before);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

TEST(Overlay, NothingSelectedIsPassthrough) {
  GstHarness *hh =
      overlay("draw-tracks=false draw-roi=false draw-force=false", GST_VIDEO_FORMAT_GRAY8);
  EXPECT_TRUE(gst_base_transform_is_passthrough(element_of(hh)));
  gst_harness_teardown(hh);
}

// No meta: the buffer goes on as it came, even when upstream still holds it
// (not made writable, so neither copied nor mapped).
TEST(Overlay, NoMetaNoChangeNoCopy) {
  GstHarness *hh = overlay("", GST_VIDEO_FORMAT_GRAY8);
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_GRAY8);
  GstMemory *mem = gst_buffer_peek_memory(in, 0);
  const std::vector<guint8> before = bytes_of(in);
  gst_buffer_ref(in);  // like a tee
  ASSERT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(hh);
  EXPECT_EQ(out, in);
  EXPECT_EQ(gst_buffer_peek_memory(out, 0), mem);
  EXPECT_EQ(bytes_of(out), before);
  gst_buffer_unref(out);
  gst_buffer_unref(in);
  gst_harness_teardown(hh);
}

// Only what is selected counts: tracks alone with draw-tracks=false and
// draw-roi=false leave the frame as it was.
TEST(Overlay, MetaNotSelectedNoChange) {
  GstHarness *hh = overlay("draw-tracks=false draw-roi=false", GST_VIDEO_FORMAT_GRAY8);
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_GRAY8);
  add_tracks(in);
  const std::vector<guint8> before = bytes_of(in);
  gst_harness_push(hh, in);
  GstBuffer *out = gst_harness_pull(hh);
  EXPECT_EQ(out, in);
  EXPECT_EQ(bytes_of(out), before);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

// When upstream still holds the buffer, what it holds stays clean.
TEST(Overlay, DrawsOnACopyWhenUpstreamHoldsTheBuffer) {
  GstHarness *hh = overlay("", GST_VIDEO_FORMAT_GRAY8);
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_GRAY8);
  add_tracks(in);
  const std::vector<guint8> before = bytes_of(in);
  gst_buffer_ref(in);
  gst_harness_push(hh, in);
  GstBuffer *out = gst_harness_pull(hh);
  EXPECT_EQ(bytes_of(in), before);
  EXPECT_NE(bytes_of(out), before);
  EXPECT_NE(gst_buffer_get_haptic_tracks_meta(out), nullptr);
  gst_buffer_unref(out);
  gst_buffer_unref(in);
  gst_harness_teardown(hh);
}

// Device +y is up on the screen: the arrow from the frame centre goes up for
// +y, down for −y, right for +x; the gauge is drawn at the top left.
TEST(Overlay, ForceArrowDeviceYIsScreenUp) {
  struct Case {
    double fx_n, fy_n;
    int dx, dy;  // screen direction expected
  };
  for (const Case &c : {Case{0, 1, 0, -1}, Case{0, -1, 0, 1}, Case{1, 0, 1, 0}}) {
    GstHarness *hh = overlay("force-scale=50", GST_VIDEO_FORMAT_GRAY8);
    GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_GRAY8);
    add_force(in, c.fx_n, c.fy_n);
    gst_harness_push(hh, in);
    GstBuffer *out = gst_harness_pull(hh);
    const int cx = kW / 2, cy = kH / 2;
    for (int d : {15, 30, 45})
      EXPECT_TRUE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, cx + c.dx * d, cy + c.dy * d))
          << "F (" << c.fx_n << ", " << c.fy_n << ") at " << d << " px";
    for (int d : {15, 30, 45})
      EXPECT_FALSE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, cx - c.dx * d, cy - c.dy * d, 2))
          << "F (" << c.fx_n << ", " << c.fy_n << ") behind at " << d << " px";
    EXPECT_FALSE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, cx + 60 * c.dx, cy + 60 * c.dy, 2))
        << "longer than 50 px/N";
    EXPECT_TRUE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, 12, 12, 4)) << "no gauge";
    gst_buffer_unref(out);
    gst_harness_teardown(hh);
  }
}

// With a region, the force arrow starts at its centre.
TEST(Overlay, ForceArrowFromRegionCentre) {
  GstHarness *hh =
      overlay("force-scale=30 draw-tracks=false draw-roi=false", GST_VIDEO_FORMAT_GRAY8);
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_GRAY8);
  add_tracks(in);  // region centre (200, 140)
  add_force(in, 0, 1);
  gst_harness_push(hh, in);
  GstBuffer *out = gst_harness_pull(hh);
  EXPECT_TRUE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, 200, 125));
  EXPECT_FALSE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, 200, 155, 2));
  EXPECT_FALSE(changed_near(out, GST_VIDEO_FORMAT_GRAY8, kW / 2, kH / 2 - 15, 2));
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

// Region wholly outside the frame, tracks at infinity, a NaN force: nothing
// breaks, the frame still flows.
TEST(Overlay, ExtremeMetasDoNotBreak) {
  GstHarness *hh = overlay("line-width=32", GST_VIDEO_FORMAT_NV12);
  GstBuffer *in = uniform_buffer(GST_VIDEO_FORMAT_NV12);
  GstHapticTracksMeta *m = gst_buffer_add_haptic_tracks_meta(in, 2);
  m->roi = GstHapticRect{1e9f, -1e9f, 1e30f, 5};
  m->tracks[0] = GstHapticTrack{1, 1, -1e30f, 0, 1e30f, 0, GST_HAPTIC_TRACK_TRACKED, {0, 0, 0}};
  m->tracks[1] = GstHapticTrack{2, 1, NAN, NAN, NAN, NAN, GST_HAPTIC_TRACK_NEW, {0, 0, 0}};
  add_force(in, NAN, 1e300);
  ASSERT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(hh);
  ASSERT_NE(out, nullptr);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}
