// libFuzzer target: the SPIDAR-G IN packet as the servo meets it. Whatever
// the controller (or a broken cable) sends, parsing, 16→32-bit encoder
// extension and the pose solve must not crash, and the pose stays finite.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "spidar/frame_preset.h"
#include "spidar/kinematics.h"
#include "spidar/protocol.h"

namespace sp = haptic::spidar;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const sp::Kinematics base = [] {
    sp::Kinematics k(sp::g6x3_frame());
    k.calibrate(sp::EncoderCounts{});
    return k;
  }();
  sp::EncoderExtender ext;
  sp::Pose pose;
  // Successive 512-byte packets (the last one zero-padded: a short read).
  for (size_t off = 0; off < size || off == 0; off += sp::kPacketBytes) {
    sp::Packet in{};
    const size_t n = std::min(sp::kPacketBytes, size - std::min(size, off));
    if (n) std::memcpy(in.data(), data + off, n);
    sp::InReport r;
    sp::parse_in(in, &r);
    if (off == 0) ext.reset(r.encoder);
    const sp::EncoderCounts &counts = ext.update(r.encoder);
    sp::StringLengths lengths;
    base.lengths_from_counts(counts, &lengths);
    const sp::PoseSolveResult res = base.solve_pose(lengths, &pose, 2);
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(pose.position_m[i])) __builtin_trap();
    for (int i = 0; i < 9; ++i)
      if (!std::isfinite(pose.orientation.val[i])) __builtin_trap();
    (void)res;
    if (size == 0) break;
  }
  return 0;
}
