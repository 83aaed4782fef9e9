#include "synth/truth_csv.h"

#include <cstdio>

#include <opencv2/calib3d.hpp>

namespace haptic::synth {

namespace {

bool has_plane_rates(SceneKind k) {
  return k == SceneKind::Rotate || k == SceneKind::Zoom;
}

}  // namespace

TruthCsvWriter::TruthCsvWriter(std::ostream &out, SceneKind kind) : out_(out), kind_(kind) {}

std::string TruthCsvWriter::header(SceneKind kind) {
  std::string h = "frame,pts_ns,object,vx_px_s,vy_px_s,x_px,y_px,w_px,h_px";
  if (has_plane_rates(kind)) h += ",rotation_rad_s,zoom_per_s";
  if (kind == SceneKind::Cube)
    h += ",tx_m,ty_m,tz_m,rx_rad,ry_rad,rz_rad,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s";
  return h;
}

void TruthCsvWriter::write_header() {
  out_ << header(kind_) << '\n';
}

void TruthCsvWriter::write(const FrameTruth &f) {
  char buf[512];
  for (const ObjectTruth &o : f.objects) {
    std::snprintf(buf, sizeof buf, "%d,%lld,%d,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f", f.index,
                  static_cast<long long>(f.pts_ns), o.id, o.velocity_px_s[0], o.velocity_px_s[1],
                  o.box_px.x, o.box_px.y, o.box_px.width, o.box_px.height);
    out_ << buf;
    if (has_plane_rates(kind_)) {
      std::snprintf(buf, sizeof buf, ",%.9f,%.9f", o.rotation_rad_s, o.zoom_per_s);
      out_ << buf;
    }
    if (kind_ == SceneKind::Cube) {
      cv::Vec3d rvec;
      cv::Rodrigues(cv::Mat(f.pose.rotation), rvec);
      const cv::Vec3d &t = f.pose.translation_m, &v = f.pose.linear_velocity_m_s,
                      &w = f.pose.angular_velocity_rad_s;
      std::snprintf(buf, sizeof buf, ",%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f",
                    t[0], t[1], t[2], rvec[0], rvec[1], rvec[2], v[0], v[1], v[2], w[0], w[1],
                    w[2]);
      out_ << buf;
    }
    out_ << '\n';
  }
}

}  // namespace haptic::synth
