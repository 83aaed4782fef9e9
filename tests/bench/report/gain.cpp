// Section 4: the gain laws as the element renders them (thesis Fig. 12).
// Buffers carrying a GstHapticMotionMeta of known image velocity go through
// a real gaincontrol (GstHarness, the plugin of this build); the force
// is read back from its GstHapticForceMeta. Nothing here evaluates a formula.
//   arctan, α = 0.001, 0.01, 0.1 s/px: a sweep of vx from −600 to 600 px/s;
//   linear: one buffer at 600 px/s first, so Vmax(T) = 600 px/s (eq. (5)),
//           then the same sweep.
// fmax = 2 N (the element's default). Image x is device x.
//
// Writes gain_curves.csv (one row per velocity, one column per law) and
// gain_points.csv (F/Fmax at 200 and 400 px/s, the thesis's comparison).
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "report_util.h"

namespace report {
namespace {

constexpr double kFmaxN = 2.0;
constexpr double kVmaxPxS = 600.0;

class GainElement {
 public:
  GainElement(const char *method, double alpha) : h_(gst_harness_new("gaincontrol")) {
    if (!h_ || !h_->element) {
      std::fprintf(stderr,
                   "bench-report: the gaincontrol element cannot be made (is the build's "
                   "gst/elements/libgsthaptic.so built?)\n");
      std::exit(1);
    }
    gst_util_set_object_arg(G_OBJECT(h_->element), "method", method);
    g_object_set(h_->element, "alpha", alpha, "fmax", kFmaxN, nullptr);
    // 480 lines: gaincontrol's reference-height, where px/s reach the law unscaled.
    gst_harness_set_src_caps_str(h_,
                                 "video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1");
  }
  ~GainElement() { gst_harness_teardown(h_); }
  GainElement(const GainElement &) = delete;
  GainElement &operator=(const GainElement &) = delete;

  // Force x (N) the element renders for image velocity (vx, 0) px/s.
  double force_x(double vx_px_s) {
    GstBuffer *in = gst_buffer_new_allocate(nullptr, 16 * 16, nullptr);
    GST_BUFFER_PTS(in) = pts_;
    GST_BUFFER_DURATION(in) = 33'333'333;
    pts_ += 33'333'333;
    GstHapticMotionMeta *m = gst_buffer_add_haptic_motion_meta(in);
    m->linear[0] = vx_px_s;
    m->valid = GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y;
    m->units = GST_HAPTIC_UNITS_PIXELS;
    m->n_samples = 100;
    m->dt = 33'333'333;
    GstBuffer *out = gst_harness_push_and_pull(h_, in);
    const GstHapticForceMeta *f = out ? gst_buffer_get_haptic_force_meta(out) : nullptr;
    if (!f || !(f->valid & GST_HAPTIC_DOF_X)) {
      std::fprintf(stderr, "bench-report: gaincontrol gave no force for %.1f px/s\n", vx_px_s);
      std::exit(1);
    }
    const double fx = f->force[0];
    gst_buffer_unref(out);
    return fx;
  }

 private:
  GstHarness *h_;
  GstClockTime pts_ = 0;
};

}  // namespace

int run_gain(const Options &o) {
  struct Curve {
    const char *name, *method;
    double alpha;
  };
  const Curve curves[] = {{"arctan_a0.001", "arctan", 0.001},
                          {"arctan_a0.01", "arctan", 0.01},
                          {"arctan_a0.1", "arctan", 0.1},
                          {"linear_vmax600", "linear", 0.01}};
  std::vector<double> v;
  for (int i = -120; i <= 120; ++i) v.push_back(5.0 * i);
  const double probes[] = {200.0, 400.0};
  std::vector<std::vector<double>> f(std::size(curves));
  std::vector<std::vector<double>> at(std::size(curves));
  for (size_t c = 0; c < std::size(curves); ++c) {
    GainElement el(curves[c].method, curves[c].alpha);
    if (std::string(curves[c].method) == "linear") el.force_x(kVmaxPxS);
    for (double x : v) f[c].push_back(el.force_x(x));
    for (double x : probes) at[c].push_back(el.force_x(x));
  }
  {
    Csv csv(o.out_dir + "/gain_curves.csv",
            "velocity_px_s,arctan_a0.001_n,arctan_a0.01_n,arctan_a0.1_n,linear_vmax600_n");
    for (size_t i = 0; i < v.size(); ++i)
      std::fprintf(csv.file(), "%.1f,%.5f,%.5f,%.5f,%.5f\n", v[i], f[0][i], f[1][i], f[2][i],
                   f[3][i]);
  }
  Csv csv(o.out_dir + "/gain_points.csv",
          "law,alpha_s_px,force_at_200_px_s_n,force_at_400_px_s_n,fraction_of_fmax_at_200,"
          "fraction_of_fmax_at_400");
  for (size_t c = 0; c < std::size(curves); ++c)
    std::fprintf(csv.file(), "%s,%s,%.4f,%.4f,%.3f,%.3f\n", curves[c].name,
                 std::string(curves[c].method) == "linear"
                     ? "-"
                     : std::to_string(curves[c].alpha).substr(0, 5).c_str(),
                 at[c][0], at[c][1], at[c][0] / kFmaxN, at[c][1] / kFmaxN);
  return 0;
}

}  // namespace report
