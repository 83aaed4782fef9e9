// Section 5: false force on real footage, where the truth is "nothing should
// be felt": a static region of a static-camera clip, and the hard cuts of a
// film trailer. The 2DOF chain as a user runs it (the plugin of this build):
//   filesrc ! decodebin ! videoconvert ! featuretrack ... ! flowvelocity ... !
//   gaincontrol method=arctan fmax=2 ! fakesink
// with |F| read from each buffer's GstHapticForceMeta at the sink.
//
// Clips (Debian's opencv-doc, examples/data; report.sh finds or fetches them):
//   vtest.avi     768×576, 10 fps, static camera on a street; two fixed
//                 regions nobody enters (measured here: the largest share
//                 of their pixels changing by more than 20 grey levels from
//                 one frame to the next is reported beside the forces)
//   Megamind.avi  a film trailer with hard cuts, whole frame; the cuts are
//                 found here from the luma histogram (64 bins): a frame whose
//                 histogram differs from the previous one's by more than
//                 0.15 (half the L1 distance of the normalised histograms,
//                 0..1) and by more than 3× the largest of the five
//                 differences before it (frames 98, 154 and 200 of its 270;
//                 between shots the difference stays under 0.08)
// Per run: max, p95 and median |F|, the jolt count (frames whose |F| exceeds
// 1.25× the largest of the five before it plus 0.1 N) and, per cut, |F| at
// the cut against the largest of the five frames before and after it.
// Variants: every flowvelocity estimator the element offers (read from its
// enum, so a new one is measured without editing this file), at win-size 21
// and 11, and featuretrack method=dis when the element has it; and "before":
// mean and median with featuretrack's track rejection and cut detection
// switched off (fb-threshold, max-error, cut-threshold, cut-lost-fraction = 0,
// when it has them), the chain as it was without them.
//
// Writes real_clips.csv, real_cuts.csv, real_forces.csv.
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "report_util.h"

namespace report {

// The report's photographs, as pose.cpp reads its own (OpenCV's imgcodecs:
// JPEG and PNG, which is all opencv-doc ships).
cv::Mat load_image_bgr(const std::string &path) {
  return cv::imread(path, cv::IMREAD_COLOR);
}

namespace {

struct Region {
  std::string name;
  double x = 0.5, y = 0.5, size = 0.0;  // featuretrack roi-x, roi-y, roi-size; size 0: full
  cv::Rect rect(cv::Size frame) const {
    if (size <= 0) return {0, 0, frame.width, frame.height};
    const int side = static_cast<int>(std::lround(size * std::min(frame.width, frame.height)));
    return cv::Rect(static_cast<int>(std::lround(x * frame.width - side / 2.0)),
                    static_cast<int>(std::lround(y * frame.height - side / 2.0)), side, side) &
           cv::Rect(0, 0, frame.width, frame.height);
  }
};

struct Clip {
  std::string file;
  std::vector<Region> regions;
  bool cuts = false;
};

// One decode of the clip: frame count, cuts, how static each region is.
struct Scan {
  bool ok = false;
  std::string error;
  int frames = 0;
  cv::Size size;
  std::vector<double> hist_diff;  // per frame (0 for the first)
  std::vector<int> cuts;
  std::vector<double> region_change_max;  // per region: largest share of pixels changing > 20
  std::vector<std::vector<double>> region_change;  // per frame, per region
};

std::string bus_error(GstElement *p) {
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  std::string s;
  if (msg) {
    GError *err = nullptr;
    gst_message_parse_error(msg, &err, nullptr);
    s = err ? err->message : "?";
    g_clear_error(&err);
    gst_message_unref(msg);
  }
  gst_object_unref(bus);
  return s;
}

Scan scan_clip(const std::string &path, const Clip &clip, int max_frames) {
  Scan s;
  GError *error = nullptr;
  GstElement *p = gst_parse_launch(
      "filesrc name=src ! decodebin ! videoconvert ! video/x-raw,format=GRAY8 ! "
      "appsink name=sink sync=false",
      &error);
  if (!p || error) {
    s.error = error ? error->message : "cannot build the decoder";
    g_clear_error(&error);
    return s;
  }
  GstElement *src = gst_bin_get_by_name(GST_BIN(p), "src");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  g_object_set(src, "location", path.c_str(), nullptr);
  gst_element_set_state(p, GST_STATE_PLAYING);
  cv::Mat prev, cur, diff, hist, prev_hist;
  s.region_change_max.assign(clip.regions.size(), 0.0);
  const int channels[] = {0}, bins[] = {64};
  const float range[] = {0, 256};
  const float *ranges[] = {range};
  while (s.frames < max_frames) {
    GstSample *sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 30 * GST_SECOND);
    if (!sample) break;
    GstVideoInfo info;
    GstMapInfo map;
    GstBuffer *buf = gst_sample_get_buffer(sample);
    if (gst_video_info_from_caps(&info, gst_sample_get_caps(sample)) &&
        gst_buffer_map(buf, &map, GST_MAP_READ)) {
      cur = cv::Mat(GST_VIDEO_INFO_HEIGHT(&info), GST_VIDEO_INFO_WIDTH(&info), CV_8UC1, map.data,
                    GST_VIDEO_INFO_PLANE_STRIDE(&info, 0))
                .clone();
      gst_buffer_unmap(buf, &map);
    }
    gst_sample_unref(sample);
    if (cur.empty()) break;
    s.size = cur.size();
    cv::calcHist(&cur, 1, channels, cv::Mat(), hist, 1, bins, ranges);
    hist /= static_cast<double>(cur.total());
    double d = 0.0;
    if (!prev_hist.empty()) d = 0.5 * cv::norm(hist, prev_hist, cv::NORM_L1);
    s.hist_diff.push_back(d);
    s.region_change.emplace_back(clip.regions.size(), 0.0);
    if (!prev.empty()) {
      cv::absdiff(cur, prev, diff);
      for (size_t r = 0; r < clip.regions.size(); ++r) {
        const cv::Rect rc = clip.regions[r].rect(cur.size());
        const double changed = cv::countNonZero(diff(rc) > 20) / static_cast<double>(rc.area());
        s.region_change_max[r] = std::max(s.region_change_max[r], changed);
        s.region_change.back()[r] = changed;
      }
    }
    std::swap(prev, cur);
    cur.release();
    hist.copyTo(prev_hist);
    ++s.frames;
  }
  if (s.frames == 0) s.error = bus_error(p);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(p);
  s.ok = s.frames > 0;
  if (clip.cuts)
    for (int i = 5; i < s.frames; ++i) {
      double before = 0.0;
      for (int k = std::max(1, i - 5); k < i; ++k)
        before = std::max(before, s.hist_diff[size_t(k)]);
      if (s.hist_diff[size_t(i)] > 0.15 && s.hist_diff[size_t(i)] > 3.0 * before)
        s.cuts.push_back(i);
    }
  return s;
}

struct FrameForce {
  double force_n = 0.0;
  int n_samples = -1;  // -1: no motion meta
};

struct ProbeData {
  std::vector<FrameForce> *out;
};

GstPadProbeReturn on_buffer(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *d = static_cast<ProbeData *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  FrameForce f;
  if (const GstHapticForceMeta *m = gst_buffer_get_haptic_force_meta(buf))
    f.force_n = std::hypot(m->force[0], m->force[1]);
  if (const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(buf))
    f.n_samples = static_cast<int>(m->n_samples);
  d->out->push_back(f);
  return GST_PAD_PROBE_OK;
}

// Runs the 2DOF chain on the clip; empty with `error` set when it fails.
std::vector<FrameForce> run_chain(const std::string &path, const std::string &ft,
                                  const std::string &fv, int max_frames, std::string *error) {
  const std::string desc = "filesrc name=src ! decodebin ! videoconvert ! identity eos-after=" +
                           std::to_string(max_frames + 1) + " ! featuretrack " + ft +
                           " ! flowvelocity " + fv +
                           " ! gaincontrol method=arctan fmax=2 ! fakesink name=sink sync=false";
  std::vector<FrameForce> forces;
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  if (!p || err) {
    *error = err ? err->message : "cannot build " + desc;
    g_clear_error(&err);
    if (p) gst_object_unref(p);
    return {};
  }
  GstElement *src = gst_bin_get_by_name(GST_BIN(p), "src");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  g_object_set(src, "location", path.c_str(), nullptr);
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  ProbeData data{&forces};
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, on_buffer, &data, nullptr);
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 600 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  bool ok = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
  if (m && !ok) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    *error = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))) + ": " + (e ? e->message : "?");
    g_clear_error(&e);
  } else if (!m) {
    *error = "no EOS in 600 s";
  }
  if (m) gst_message_unref(m);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pad);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(p);
  if (!ok) forces.clear();
  return forces;
}

// The nicks of an element's enum property, its default first; empty when
// the element or the property is missing.
std::vector<std::string> enum_nicks(const char *factory, const char *property) {
  std::vector<std::string> out;
  GstElement *e = gst_element_factory_make(factory, nullptr);
  if (!e) return out;
  GParamSpec *ps = g_object_class_find_property(G_OBJECT_GET_CLASS(e), property);
  if (ps && G_IS_PARAM_SPEC_ENUM(ps)) {
    GParamSpecEnum *pe = G_PARAM_SPEC_ENUM(ps);
    const GEnumValue *def = g_enum_get_value(pe->enum_class, pe->default_value);
    if (def) out.push_back(def->value_nick);
    for (guint i = 0; i < pe->enum_class->n_values; ++i)
      if (!def || pe->enum_class->values[i].value != def->value)
        out.push_back(pe->enum_class->values[i].value_nick);
  }
  gst_object_unref(e);
  return out;
}

bool has_property(const char *factory, const char *property) {
  GstElement *e = gst_element_factory_make(factory, nullptr);
  if (!e) return false;
  const bool has = g_object_class_find_property(G_OBJECT_GET_CLASS(e), property) != nullptr;
  gst_object_unref(e);
  return has;
}

int default_int(const char *factory, const char *property) {
  GstElement *e = gst_element_factory_make(factory, nullptr);
  if (!e) return 0;
  gint v = 0;
  g_object_get(e, property, &v, nullptr);
  gst_object_unref(e);
  return v;
}

struct Variant {
  std::string label, estimator, method;
  int win_size = 21;
  std::string ft, fv;
};

int jolts(const std::vector<FrameForce> &f, std::vector<int> *where = nullptr) {
  int n = 0;
  for (size_t i = 5; i < f.size(); ++i) {
    double before = 0.0;
    for (size_t k = i - 5; k < i; ++k) before = std::max(before, f[k].force_n);
    if (f[i].force_n > 1.25 * before + 0.1) {
      ++n;
      if (where) where->push_back(static_cast<int>(i));
    }
  }
  return n;
}

}  // namespace

int run_real(const Options &o) {
  if (o.clips_dir.empty()) {
    std::fprintf(stderr, "bench-report real: --clips DIR is required\n");
    return 2;
  }
  std::vector<Clip> clips = {
      {"vtest.avi",
       {{"grass (low texture)", 0.11, 0.87, 0.22}, {"building (textured)", 0.60, 0.10, 0.18}},
       false},
      {"Megamind.avi", {{"whole frame", 0.5, 0.5, 0.0}}, true},
  };
  const int max_frames = o.quick ? 200 : 100000;
  std::vector<std::string> estimators = enum_nicks("flowvelocity", "estimator");
  if (estimators.empty()) {
    std::fprintf(stderr, "bench-report real: flowvelocity has no estimator property\n");
    return 1;
  }
  const std::string default_estimator = estimators.front();
  const int default_win = default_int("featuretrack", "win-size");
  const std::vector<std::string> methods = enum_nicks("featuretrack", "method");
  std::vector<Variant> variants;
  // The chain as it was before featuretrack rejected tracks and detected cuts
  // (LK's own status alone): those properties switched off, in the same run.
  const char *rejection[] = {"fb-threshold", "max-error", "cut-threshold", "cut-lost-fraction"};
  std::string off;
  for (const char *prop : rejection)
    if (has_property("featuretrack", prop)) off += std::string(" ") + prop + "=0";
  if (!off.empty())
    for (const char *est : {"mean", "median"}) {
      if (o.quick && std::string(est) != "mean") continue;
      if (std::find(estimators.begin(), estimators.end(), est) == estimators.end()) continue;
      Variant v;
      v.estimator = est;
      v.method = "before";
      v.win_size = 21;
      v.label = std::string("before: estimator=") + est + " win-size=21 (no rejection or cuts)";
      v.ft = "win-size=21" + off;
      v.fv = std::string("estimator=") + est;
      variants.push_back(v);
    }
  const std::vector<int> wins = o.quick ? std::vector<int>{default_win} : std::vector<int>{21, 11};
  for (const std::string &est : estimators) {
    if (o.quick && est != default_estimator && est != "mean") continue;
    for (int w : wins) {
      Variant v;
      v.estimator = est;
      v.win_size = w;
      v.method = methods.empty() ? "" : methods.front();
      v.label = "estimator=" + est + " win-size=" + std::to_string(w);
      v.ft = "win-size=" + std::to_string(w);
      v.fv = "estimator=" + est;
      variants.push_back(v);
    }
  }
  if (std::find(methods.begin(), methods.end(), "dis") != methods.end()) {
    Variant v;
    v.estimator = default_estimator;
    v.method = "dis";
    v.win_size = 0;
    v.label = "method=dis estimator=" + default_estimator;
    v.ft = "method=dis";
    v.fv = "estimator=" + default_estimator;
    variants.push_back(v);
  }

  Csv summary(o.out_dir + "/real_clips.csv",
              "clip,region,variant,estimator,method,win_size,is_default,frames,region_change_max,"
              "force_max_n,force_p95_n,force_median_n,jolts,jolt_frames,cuts,cut_force_max_n,"
              "cut_around_max_n,jolts_after_cut,min_samples");
  Csv cuts_csv(o.out_dir + "/real_cuts.csv",
               "clip,variant,cut_frame,hist_diff,force_at_cut_n,max_5_before_n,max_5_after_n,"
               "is_jolt");
  Csv per_frame(o.out_dir + "/real_forces.csv", "clip,region,variant,frame,force_n,n_samples");
  Csv scan_csv(o.out_dir + "/real_scan.csv", "clip,frame,hist_diff,cut,region,region_change");
  int rc = 0;
  for (const Clip &clip : clips) {
    const std::string path = o.clips_dir + "/" + clip.file;
    if (!g_file_test(path.c_str(), G_FILE_TEST_IS_REGULAR)) {
      std::fprintf(stderr, "bench-report real: %s is missing: skipped\n", path.c_str());
      continue;
    }
    const Scan scan = scan_clip(path, clip, max_frames);
    if (!scan.ok) {
      std::fprintf(stderr,
                   "bench-report real: %s does not decode (%s): skipped. vtest.avi is DivX 3: "
                   "install gstreamer1.0-libav (pipelines/setup.sh --report)\n",
                   clip.file.c_str(), scan.error.c_str());
      continue;
    }
    for (int i = 0; i < scan.frames; ++i)
      for (size_t r = 0; r < clip.regions.size(); ++r)
        std::fprintf(scan_csv.file(), "%s,%d,%.4f,%d,%s,%.4f\n", clip.file.c_str(), i,
                     scan.hist_diff[size_t(i)],
                     std::find(scan.cuts.begin(), scan.cuts.end(), i) != scan.cuts.end() ? 1 : 0,
                     clip.regions[r].name.c_str(), scan.region_change[size_t(i)][r]);
    std::fprintf(stderr, "real %s: %d frames %dx%d, %zu cuts; %zu regions × %zu variants\n",
                 clip.file.c_str(), scan.frames, scan.size.width, scan.size.height,
                 scan.cuts.size(), clip.regions.size(), variants.size());
    for (size_t r = 0; r < clip.regions.size(); ++r) {
      const Region &reg = clip.regions[r];
      std::string roi = "roi-mode=full";
      if (reg.size > 0) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "roi-mode=fixed roi-x=%.3f roi-y=%.3f roi-size=%.3f", reg.x,
                      reg.y, reg.size);
        roi = buf;
      }
      for (const Variant &v : variants) {
        std::string error;
        const auto f = run_chain(path, roi + " " + v.ft, v.fv, scan.frames, &error);
        if (f.empty()) {
          std::fprintf(stderr, "bench-report real: %s, %s: the chain failed: %s\n",
                       clip.file.c_str(), v.label.c_str(), error.c_str());
          rc = 1;
          continue;
        }
        std::vector<double> mag;
        int min_samples = 1 << 30;
        for (size_t i = 0; i < f.size(); ++i) {
          mag.push_back(f[i].force_n);
          if (f[i].n_samples >= 0 && f[i].force_n > 0.0)
            min_samples = std::min(min_samples, f[i].n_samples);
          std::fprintf(per_frame.file(), "%s,%s,%s,%zu,%.4f,%d\n", clip.file.c_str(),
                       reg.name.c_str(), v.label.c_str(), i, f[i].force_n, f[i].n_samples);
        }
        std::vector<int> where;
        const int nj = jolts(f, &where);
        std::string jolt_frames;
        for (size_t k = 0; k < where.size() && k < 12; ++k)
          jolt_frames += (k ? " " : "") + std::to_string(where[k]);
        if (where.size() > 12) jolt_frames += " ...";
        double cut_max = 0.0, around_max = 0.0;
        int after_cut = 0;  // jolts in the five frames after a cut (the new shot's first force)
        for (const int c : scan.cuts) {
          if (c >= static_cast<int>(f.size())) continue;
          double before = 0.0, after = 0.0;
          for (int k = std::max(0, c - 5); k < c; ++k)
            before = std::max(before, f[size_t(k)].force_n);
          for (int k = c + 1; k <= std::min<int>(c + 5, int(f.size()) - 1); ++k)
            after = std::max(after, f[size_t(k)].force_n);
          const bool jolt = std::find(where.begin(), where.end(), c) != where.end();
          for (const int j : where) after_cut += j > c && j <= c + 5;
          cut_max = std::max(cut_max, f[size_t(c)].force_n);
          around_max = std::max(around_max, before);
          std::fprintf(cuts_csv.file(), "%s,%s,%d,%.3f,%.3f,%.3f,%.3f,%d\n", clip.file.c_str(),
                       v.label.c_str(), c, scan.hist_diff[size_t(c)], f[size_t(c)].force_n, before,
                       after, jolt ? 1 : 0);
        }
        const bool is_default =
            v.estimator == default_estimator && v.win_size == default_win && v.method != "before";
        std::fprintf(summary.file(),
                     "%s,%s,%s,%s,%s,%d,%d,%zu,%.4f,%.3f,%.3f,%.3f,%d,%s,%zu,%.3f,%.3f,%d,%d\n",
                     clip.file.c_str(), reg.name.c_str(), v.label.c_str(), v.estimator.c_str(),
                     v.method.c_str(), v.win_size, is_default ? 1 : 0, f.size(),
                     scan.region_change_max[r], quantile(mag, 1.0), quantile(mag, 0.95),
                     quantile(mag, 0.5), nj, jolt_frames.empty() ? "-" : jolt_frames.c_str(),
                     scan.cuts.size(), cut_max, around_max, after_cut,
                     min_samples == (1 << 30) ? 0 : min_samples);
        std::fprintf(stderr, "real %s %s %s: max %.2f N, %d jolts\n", clip.file.c_str(),
                     reg.name.c_str(), v.label.c_str(), quantile(mag, 1.0), nj);
      }
    }
  }
  return rc;
}

}  // namespace report
