// What the chain computed, drawn on the video frame in place: feature tracks
// as arrows from the previous to the current position (thesis Figs. 9 and 18:
// direction of the arrow is the direction of the flow, its length the
// magnitude), the region square (3.2.2), and the felt force as an arrow, a
// gauge and its value in newtons.
//
// Plain C++ on OpenCV, no GStreamer: the frame comes as cv::Mat views of its
// planes (no copy), each with what its channels hold (Y, U, V or R, G, B), so
// one drawing serves GRAY8, planar and semi-planar YUV and packed RGB. Chroma
// planes are drawn at their own resolution.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <vector>

namespace haptic {

enum class OverlayTrackStatus { New, Tracked, Lost };

struct OverlayTrack {
  cv::Point2f prev_px;  // image frame: x right, y down
  cv::Point2f cur_px;
  OverlayTrackStatus status = OverlayTrackStatus::Tracked;
};

// One frame's results in plain types. Reused from frame to frame: clear()
// keeps the capacity of `tracks`, so the steady state does not allocate.
struct OverlayContent {
  std::vector<OverlayTrack> tracks;
  bool has_roi = false;
  cv::Rect2f roi_px;
  bool has_force = false;
  cv::Vec3d force_n{0, 0, 0};  // device frame: x right, y up, z toward the user
  std::array<bool, 3> force_valid{};
  bool has_torque = false;
  cv::Vec3d torque_nm{0, 0, 0};

  void clear();
};

struct OverlayStyle {
  bool draw_tracks = true;
  bool draw_roi = true;
  bool draw_force = true;
  double force_scale_px_per_n = 60.0;  // force arrow length per newton
  double track_scale = 1.0;            // track arrow length per px of displacement
  int line_width_px = 2;
  double gauge_max_n = 2.0;  // force at a full gauge
};

// What a channel of a plane holds. Opaque: alpha or padding, set to 255
// where something is drawn.
enum class OverlayChannel : unsigned char { Y, U, V, R, G, B, Opaque };

struct OverlayPlane {
  cv::Mat view;  // CV_8UC1..CV_8UC4 view of the plane's memory
  std::array<OverlayChannel, 4> channels{OverlayChannel::Y, OverlayChannel::Opaque,
                                         OverlayChannel::Opaque, OverlayChannel::Opaque};
  cv::Vec2d scale{1.0, 1.0};  // plane px per frame px (0.5 for 4:2:0 chroma)
};

struct OverlayTarget {
  cv::Size frame_px;
  std::array<OverlayPlane, 3> planes;
  int n_planes = 0;
  bool full_range = true;  // YUV 0..255 (else 16..235/240, BT.601 studio range)

  void add_plane(const OverlayPlane &plane);
};

// Targets for the common layouts, viewing the given memory in place.
OverlayTarget overlay_target_gray(const cv::Mat &luma);
OverlayTarget overlay_target_i420(const cv::Mat &luma, const cv::Mat &u, const cv::Mat &v,
                                  bool full_range);
// Packed colour: `view` is CV_8UC3 or CV_8UC4; r, g, b are the channel
// indices of red, green and blue (BGRx: 2, 1, 0); any other channel is opaque.
OverlayTarget overlay_target_packed(const cv::Mat &view, int r, int g, int b);

// True if draw_overlay() would change a pixel: the caller can then skip
// mapping the frame for writing altogether.
bool overlay_draws_anything(const OverlayContent &content, const OverlayStyle &style,
                            cv::Size frame_px);

// Draws `content` onto every plane of `target`. Coordinates outside the
// frame are clipped, non-finite ones skipped; never throws for bad input
// values. Planes smaller than their scale implies are clipped too.
void draw_overlay(const OverlayTarget &target, const OverlayContent &content,
                  const OverlayStyle &style);

}  // namespace haptic
