#include "overlay/haptic_overlay.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace haptic {

void OverlayContent::clear() {
  tracks.clear();
  has_roi = false;
  roi_px = cv::Rect2f();
  has_force = false;
  force_n = cv::Vec3d(0, 0, 0);
  force_valid = {false, false, false};
  has_torque = false;
  torque_nm = cv::Vec3d(0, 0, 0);
}

void OverlayTarget::add_plane(const OverlayPlane &plane) {
  CV_Assert(n_planes < static_cast<int>(planes.size()));
  planes[n_planes++] = plane;
}

OverlayTarget overlay_target_gray(const cv::Mat &luma) {
  OverlayTarget t;
  t.frame_px = luma.size();
  OverlayPlane p;
  p.view = luma;
  t.add_plane(p);
  return t;
}

OverlayTarget overlay_target_i420(const cv::Mat &luma, const cv::Mat &u, const cv::Mat &v,
                                  bool full_range) {
  OverlayTarget t = overlay_target_gray(luma);
  t.full_range = full_range;
  const cv::Vec2d s(double(u.cols) / std::max(1, luma.cols),
                    double(u.rows) / std::max(1, luma.rows));
  OverlayPlane pu;
  pu.view = u;
  pu.channels[0] = OverlayChannel::U;
  pu.scale = s;
  t.add_plane(pu);
  OverlayPlane pv = pu;
  pv.view = v;
  pv.channels[0] = OverlayChannel::V;
  t.add_plane(pv);
  return t;
}

OverlayTarget overlay_target_packed(const cv::Mat &view, int r, int g, int b) {
  CV_Assert(view.depth() == CV_8U && view.channels() >= 3);
  OverlayTarget t;
  t.frame_px = view.size();
  OverlayPlane p;
  p.view = view;
  p.channels = {OverlayChannel::Opaque, OverlayChannel::Opaque, OverlayChannel::Opaque,
                OverlayChannel::Opaque};
  p.channels[r] = OverlayChannel::R;
  p.channels[g] = OverlayChannel::G;
  p.channels[b] = OverlayChannel::B;
  t.add_plane(p);
  return t;
}

namespace {

// An sRGB colour; `light` says what it becomes on a luma-only frame
// (white or black), where colours would be just shades of grey. An outline
// lies under a stroke of its own width + 2 and is drawn aliased: smooth
// edges there would not show and cost three times as much.
struct Colour {
  double r, g, b;
  bool light;
  bool outline = false;
};

constexpr Colour kShadow{0, 0, 0, false, true};
constexpr Colour kPanel{16, 16, 16, false};
constexpr Colour kText{255, 255, 255, true};
constexpr Colour kTracked{60, 255, 60, true};
constexpr Colour kNew{0, 210, 255, true};
constexpr Colour kRoi{255, 215, 0, true};
constexpr Colour kForce{255, 40, 140, true};

constexpr int kShift = 4;  // fractional bits of the fixed-point coordinates
constexpr double kOne = 1 << kShift;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

bool finite(cv::Point2d p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

// Draws every primitive on every plane, each at its own resolution, with
// the colour written as that plane's channels hold it.
class Painter {
 public:
  explicit Painter(const OverlayTarget &target) : target_(target) {
    mono_ = true;
    for (int i = 0; i < target.n_planes; ++i)
      for (int c = 0; c < target.planes[i].view.channels() && c < 4; ++c)
        if (target.planes[i].channels[c] != OverlayChannel::Y &&
            target.planes[i].channels[c] != OverlayChannel::Opaque)
          mono_ = false;
    const cv::Size f = target.frame_px;
    guard_px_ = std::max(f.width, f.height) + 16.0;
  }

  // A point is drawable if finite and at most guard_px_ outside the frame:
  // far enough for lines to leave the frame at the right angle, near enough
  // for fixed-point ints.
  bool drawable(cv::Point2d p) const {
    const cv::Size f = target_.frame_px;
    return finite(p) && p.x >= -guard_px_ && p.y >= -guard_px_ && p.x <= f.width + guard_px_ &&
           p.y <= f.height + guard_px_;
  }

  void line(cv::Point2d a, cv::Point2d b, const Colour &c, double width_px) const {
    for (int i = 0; i < target_.n_planes; ++i) {
      const OverlayPlane &p = target_.planes[i];
      cv::Mat img = p.view;
      cv::line(img, fixed(a, p), fixed(b, p), value(p, c), thickness(width_px, p), line_type(p, c),
               kShift);
    }
  }

  void arrow(cv::Point2d a, cv::Point2d b, const Colour &c, double width_px, double tip_px) const {
    const double len = cv::norm(b - a);
    const double tip = len > 0 ? std::min(0.5, tip_px / len) : 0.0;
    for (int i = 0; i < target_.n_planes; ++i) {
      const OverlayPlane &p = target_.planes[i];
      cv::Mat img = p.view;
      cv::arrowedLine(img, fixed(a, p), fixed(b, p), value(p, c), thickness(width_px, p),
                      line_type(p, c), kShift, tip);
    }
  }

  // width_px < 0: filled.
  void rect(const cv::Rect2d &r, const Colour &c, double width_px) const {
    for (int i = 0; i < target_.n_planes; ++i) {
      const OverlayPlane &p = target_.planes[i];
      cv::Mat img = p.view;
      // OpenCV's corners are inclusive: the far corner is the last pixel.
      const cv::Point2d far(r.x + r.width - 1, r.y + r.height - 1);
      cv::rectangle(img, fixed(r.tl(), p), fixed(far, p), value(p, c),
                    width_px < 0 ? cv::FILLED : thickness(width_px, p), cv::LINE_8, kShift);
    }
  }

  // width_px < 0: filled.
  void circle(cv::Point2d centre, double radius_px, const Colour &c, double width_px) const {
    for (int i = 0; i < target_.n_planes; ++i) {
      const OverlayPlane &p = target_.planes[i];
      cv::Mat img = p.view;
      const int r = std::max(1, cvRound(radius_px * p.scale[0] * kOne));
      cv::circle(img, fixed(centre, p), r, value(p, c),
                 width_px < 0 ? cv::FILLED : thickness(width_px, p), line_type(p, c), kShift);
    }
  }

  // Text in white or black only (neutral chroma), so it is drawn on the
  // planes that hold luma or colour at full resolution and nowhere else.
  void text(const char *s, cv::Point org, double font_scale, const Colour &c,
            int thickness_px) const {
    for (int i = 0; i < target_.n_planes; ++i) {
      const OverlayPlane &p = target_.planes[i];
      if (p.scale[0] != 1.0 || p.scale[1] != 1.0 || !holds_luma_or_colour(p)) continue;
      cv::Mat img = p.view;
      cv::putText(img, s, org, kFont, font_scale, value(p, c), thickness_px, line_type(p, c));
    }
  }

 private:
  static bool holds_luma_or_colour(const OverlayPlane &p) {
    for (int c = 0; c < p.view.channels() && c < 4; ++c)
      if (p.channels[c] != OverlayChannel::U && p.channels[c] != OverlayChannel::V &&
          p.channels[c] != OverlayChannel::Opaque)
        return true;
    return false;
  }

  // Sample centres: luma pixel x covers chroma x' = (x + 0.5)·s − 0.5.
  static cv::Point fixed(cv::Point2d q, const OverlayPlane &p) {
    return cv::Point(cvRound(((q.x + 0.5) * p.scale[0] - 0.5) * kOne),
                     cvRound(((q.y + 0.5) * p.scale[1] - 0.5) * kOne));
  }

  // Smooth edges on the full-resolution planes only: on subsampled chroma
  // they would not show, and OpenCV's anti-aliasing does not know the
  // 2-channel planes of NV12 anyway.
  static int line_type(const OverlayPlane &p, const Colour &c) {
    const bool full = p.scale[0] == 1.0 && p.scale[1] == 1.0;
    return full && !c.outline && p.view.channels() != 2 ? cv::LINE_AA : cv::LINE_8;
  }

  static int thickness(double width_px, const OverlayPlane &p) {
    return std::max(1, cvRound(width_px * p.scale[0]));
  }

  cv::Scalar value(const OverlayPlane &p, const Colour &c) const {
    // BT.601 luma and colour differences, full range; studio range below.
    double y = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
    double u = 128.0 + 0.564 * (c.b - y);
    double v = 128.0 + 0.713 * (c.r - y);
    if (mono_) y = c.light ? 255.0 : 0.0;
    if (!target_.full_range) {
      y = 16.0 + y * 219.0 / 255.0;
      u = 128.0 + (u - 128.0) * 224.0 / 255.0;
      v = 128.0 + (v - 128.0) * 224.0 / 255.0;
    }
    cv::Scalar s(255, 255, 255, 255);
    for (int i = 0; i < 4; ++i) {
      switch (p.channels[i]) {
        case OverlayChannel::Y:
          s[i] = y;
          break;
        case OverlayChannel::U:
          s[i] = u;
          break;
        case OverlayChannel::V:
          s[i] = v;
          break;
        case OverlayChannel::R:
          s[i] = c.r;
          break;
        case OverlayChannel::G:
          s[i] = c.g;
          break;
        case OverlayChannel::B:
          s[i] = c.b;
          break;
        case OverlayChannel::Opaque:
          s[i] = 255;
          break;
      }
    }
    return s;
  }

  const OverlayTarget &target_;
  bool mono_ = true;
  double guard_px_ = 0;
};

bool covers_frame(const cv::Rect2f &r, cv::Size f) {
  return r.x <= 0.5f && r.y <= 0.5f && r.x + r.width >= f.width - 0.5f &&
         r.y + r.height >= f.height - 0.5f;
}

bool roi_drawable(const OverlayContent &c, cv::Size f) {
  const cv::Rect2f &r = c.roi_px;
  if (!c.has_roi || !std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.width) ||
      !std::isfinite(r.height) || r.width <= 0 || r.height <= 0)
    return false;
  // The whole frame as region (2DOF passive) is not outlined: its border
  // would say nothing.
  if (covers_frame(r, f)) return false;
  return r.x < f.width && r.y < f.height && r.x + r.width > 0 && r.y + r.height > 0;
}

// Where the force arrow starts: the region's centre, else the frame's.
cv::Point2d force_origin(const OverlayContent &c, cv::Size f) {
  const cv::Rect2f &r = c.roi_px;
  if (roi_drawable(c, f)) {
    const cv::Point2d centre(r.x + r.width / 2.0, r.y + r.height / 2.0);
    return cv::Point2d(std::clamp(centre.x, 0.0, f.width - 1.0),
                       std::clamp(centre.y, 0.0, f.height - 1.0));
  }
  return cv::Point2d((f.width - 1) / 2.0, (f.height - 1) / 2.0);
}

void draw_tracks(const Painter &pt, const OverlayContent &c, const OverlayStyle &s) {
  const double w = s.line_width_px;
  for (const OverlayTrack &t : c.tracks) {
    const cv::Point2d cur(t.cur_px);
    if (t.status == OverlayTrackStatus::Lost || !pt.drawable(cur)) continue;
    if (t.status == OverlayTrackStatus::New) {
      pt.circle(cur, w + 1.5, kShadow, -1);
      pt.circle(cur, w + 0.5, kNew, -1);
      continue;
    }
    // Head on the current position, length the displacement times
    // track-scale (Fig. 9: direction and magnitude of the flow).
    const cv::Point2d d = (cur - cv::Point2d(t.prev_px)) * s.track_scale;
    const cv::Point2d tail = cur - d;
    if (!pt.drawable(tail)) continue;
    const double len = cv::norm(d);
    if (len < 1.0) {
      pt.circle(cur, 0.5 * w + 1.0, kShadow, -1);
      pt.circle(cur, 0.5 * w, kTracked, -1);
      continue;
    }
    const double tip_px = std::clamp(0.35 * len, 2.0, 4.0 + 2.0 * w);
    pt.arrow(tail, cur, kShadow, w + 2, tip_px);
    pt.arrow(tail, cur, kTracked, w, tip_px);
  }
}

void draw_roi(const Painter &pt, const OverlayContent &c, const OverlayStyle &s,
              cv::Size frame_px) {
  const double g = std::max(frame_px.width, frame_px.height);
  // Clipped to a margin around the frame in doubles, so any finite region
  // becomes safe fixed-point corners.
  const cv::Rect2d bound(-g, -g, frame_px.width + 2 * g, frame_px.height + 2 * g);
  const cv::Rect2d r = cv::Rect2d(c.roi_px) & bound;
  if (r.empty()) return;
  pt.rect(r, kShadow, s.line_width_px + 2);
  pt.rect(r, kRoi, s.line_width_px);
}

void draw_force(const Painter &pt, const OverlayContent &c, const OverlayStyle &s,
                cv::Size frame_px) {
  const double w = s.line_width_px;
  const cv::Vec3d f(c.force_valid[0] ? c.force_n[0] : 0.0, c.force_valid[1] ? c.force_n[1] : 0.0,
                    c.force_valid[2] ? c.force_n[2] : 0.0);
  const bool finite_force = std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2]);
  const double min_side = std::min(frame_px.width, frame_px.height);

  if (c.has_force && finite_force) {
    const cv::Point2d origin = force_origin(c, frame_px);
    // Device +y is up, image +y down: the screen arrow is (Fx, −Fy).
    cv::Point2d d(f[0] * s.force_scale_px_per_n, -f[1] * s.force_scale_px_per_n);
    double len = cv::norm(d);
    const double max_len = std::max(frame_px.width, frame_px.height);
    if (len > max_len) {  // scaled down, direction kept
      d *= max_len / len;
      len = max_len;
    }
    if (len >= 1.0) {
      const double tip_px = std::clamp(0.3 * len, 4.0, 8.0 + 3.0 * w);
      pt.arrow(origin, origin + d, kShadow, w + 3, tip_px);
      pt.arrow(origin, origin + d, kForce, w + 1, tip_px);
    }
    // Fz toward the user (+z) as ⊙, away (−z) as ⊗, radius by force-scale.
    const double rz = std::min(std::abs(f[2]) * s.force_scale_px_per_n, 0.25 * min_side);
    if (c.force_valid[2] && rz >= 3.0) {
      pt.circle(origin, rz, kShadow, w + 2);
      pt.circle(origin, rz, kForce, w);
      if (f[2] > 0) {
        pt.circle(origin, w + 1, kForce, -1);
      } else {
        const double k = rz * 0.7;
        pt.line(origin + cv::Point2d(-k, -k), origin + cv::Point2d(k, k), kForce, w);
        pt.line(origin + cv::Point2d(-k, k), origin + cv::Point2d(k, -k), kForce, w);
      }
    }
  }

  // The gauge: a dark panel at the top left with |F| as text and as a bar
  // filled to gauge-max; |τ| below it when the chain renders torque.
  const double fs = std::clamp(0.7 * min_side / 480.0, 0.35, 1.5);
  const int text_w_px = std::max(1, cvRound(2.2 * fs));
  const double f_n = finite_force ? cv::norm(f) : NAN;
  char line1[48], line2[48];
  if (c.has_force)
    std::snprintf(line1, sizeof line1, std::isfinite(f_n) ? "F %.2f N" : "F ? N", f_n);
  else
    std::snprintf(line1, sizeof line1, "F - N");
  const double tau_nm = cv::norm(c.torque_nm);
  if (c.has_torque)
    std::snprintf(line2, sizeof line2, std::isfinite(tau_nm) ? "T %.3f Nm" : "T ? Nm", tau_nm);

  int base1 = 0, base2 = 0;
  const cv::Size t1 = cv::getTextSize(line1, kFont, fs, text_w_px, &base1);
  const cv::Size t2 =
      c.has_torque ? cv::getTextSize(line2, kFont, fs, text_w_px, &base2) : cv::Size(0, 0);
  const int margin = cvRound(8 * fs);
  const int pad = cvRound(6 * fs) + 2;
  const int bar_w = std::max({t1.width, t2.width, cvRound(130 * fs)});
  const int bar_h = std::max(4, cvRound(10 * fs));
  const int x0 = margin, y0 = margin;
  int y = y0 + pad + t1.height;
  const cv::Point org1(x0 + pad, y);
  y += base1 + pad / 2;
  const cv::Rect2d bar(x0 + pad, y, bar_w, bar_h);
  y += bar_h;
  cv::Point org2;
  if (c.has_torque) {
    y += pad + t2.height;
    org2 = cv::Point(x0 + pad, y);
    y += base2;
  }
  y += pad;
  pt.rect(cv::Rect2d(x0, y0, bar_w + 2 * pad, y - y0), kPanel, -1);
  pt.text(line1, org1, fs, kText, text_w_px);
  if (c.has_torque) pt.text(line2, org2, fs, kText, text_w_px);
  const double fill =
      std::isfinite(f_n) && s.gauge_max_n > 0 ? std::clamp(f_n / s.gauge_max_n, 0.0, 1.0) : 0.0;
  if (c.has_force && fill * bar_w >= 1.0)
    pt.rect(cv::Rect2d(bar.x, bar.y, fill * bar_w, bar.height), kForce, -1);
  pt.rect(bar, kText, 1);
}

}  // namespace

bool overlay_draws_anything(const OverlayContent &content, const OverlayStyle &style,
                            cv::Size frame_px) {
  if (frame_px.width <= 0 || frame_px.height <= 0) return false;
  if (style.draw_force && (content.has_force || content.has_torque)) return true;
  if (style.draw_roi && roi_drawable(content, frame_px)) return true;
  if (style.draw_tracks)
    for (const OverlayTrack &t : content.tracks)
      if (t.status != OverlayTrackStatus::Lost) return true;
  return false;
}

void draw_overlay(const OverlayTarget &target, const OverlayContent &content,
                  const OverlayStyle &style) {
  const cv::Size f = target.frame_px;
  if (f.width <= 0 || f.height <= 0 || target.n_planes == 0) return;
  OverlayStyle s = style;
  s.line_width_px = std::max(1, s.line_width_px);
  if (!std::isfinite(s.track_scale)) s.track_scale = 1.0;
  if (!std::isfinite(s.force_scale_px_per_n)) s.force_scale_px_per_n = 0.0;
  const Painter pt(target);
  // Back to front: the region, the tracks inside it, the force on top.
  if (s.draw_roi && roi_drawable(content, f)) draw_roi(pt, content, s, f);
  if (s.draw_tracks) draw_tracks(pt, content, s);
  if (s.draw_force && (content.has_force || content.has_torque)) draw_force(pt, content, s, f);
}

}  // namespace haptic
