// Ground truth as CSV, one row per frame per object (object 0 = background or
// whole plane). The first nine columns are always
//   frame,pts_ns,object,vx_px_s,vy_px_s,x_px,y_px,w_px,h_px
// Rotate and Zoom scenes append   rotation_rad_s,zoom_per_s
// the Cube scene appends          tx_m,ty_m,tz_m,rx_rad,ry_rad,rz_rad,
//                                 vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s
// (pose X_cam = R·X_model + T with R = Rodrigues(rx, ry, rz); velocities over
// [frame-1, frame], angular velocity in the camera frame). Read columns by name.
#pragma once

#include <ostream>
#include <string>

#include "synth/scene.h"

namespace haptic::synth {

class TruthCsvWriter {
 public:
  TruthCsvWriter(std::ostream &out, SceneKind kind);
  void write_header();
  void write(const FrameTruth &truth);
  static std::string header(SceneKind kind);

 private:
  std::ostream &out_;
  SceneKind kind_;
};

}  // namespace haptic::synth
