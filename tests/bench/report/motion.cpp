// Section 1: motion estimation, error against run time.
//
// Generated scenes with exact ground truth (src/synth) at 640×480 and
// 1280×720; for each, the velocity of a region, as the user feels it:
//   pan (and its noisy, blurred and relit variants)  the whole frame (2DOF)
//   objects                                          the selected object's box (3DOF)
//   rotate, zoom                                     a fixed off-centre square (3DOF)
// Methods: pyramidal LK (FeatureTracker + FlowVelocity, as featuretrack !
// flowvelocity run, with flowvelocity's default estimator; the label ends in
// "mean" for the thesis's mean, measured at the default setting with both
// windows) over a grid of max-features × win-size × pyramid-levels ×
// re-detection threshold (min-features), and the dense flows OpenCV ships
// (DIS presets, Farneback), whose region velocity is the mean flow over the
// region. Error per frame: |V − V_true| / |V_true| and the angle between V
// and V_true; a frame without an estimate counts as relative error 1 and
// 180°. Run time: ms per frame (estimate and region velocity) over a timing
// set (LK: the first frames of pan, objects and rotate, one per kind of
// region; dense: pan, as its cost does not depend on content), median of
// runs with min–max, one thread and OpenCV's default threads.
//
// Real textures (with --clips, opencv-doc's examples/data): photographs
// (baboon.jpg: fur, fruits.jpg: smooth with flat areas, building.jpg:
// repeated structure) as the plane of pan, rotate and zoom scenes
// (synth/texture_warp.h, the same truth), and a pan with sensor noise (read
// σ = 2, shot 0.3 per grey level) and motion blur (shutter 0.5); quick: baboon,
// pan and rotate. 640×480 only; the same methods, the same error measure.
//
// Writes motion_configs.csv (one row per method and size, Pareto flags),
// motion_scenes.csv (error per scene), motion_summary.csv and, with real
// textures, motion_texture.csv (per method, pooled over the photo scenes,
// with its own front) and motion_texture_scenes.csv.
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "features/feature_tracker.h"
#include "motion/flow_velocity.h"
#include "report_util.h"
#include "synth/scene.h"
#include "synth/texture_warp.h"

namespace synth = haptic::synth;

namespace report {
namespace {

constexpr double kPi = 3.14159265358979323846;

enum class RegionKind { Full, Object, OffCentre };

struct SceneCase {
  std::string name;
  synth::SceneParams params;
  RegionKind region;
};

// One scene rendered once: frames, the region per frame, its true velocity.
struct Prepared {
  std::string name;
  std::vector<cv::Mat> frames;
  std::vector<cv::Rect> roi;
  std::vector<cv::Vec2d> truth_px_s;
  std::vector<double> dt_s;  // from frame i-1 to i (from the PTS, as the elements do)
  std::vector<int64_t> dt_ns;
};

std::vector<SceneCase> scene_cases(int w, int h) {
  std::vector<SceneCase> cases;
  const auto pan = synth::default_scene(synth::SceneKind::Pan, w, h);
  cases.push_back({"pan", pan, RegionKind::Full});
  cases.push_back({"objects", synth::default_objects_scene(w, h), RegionKind::Object});
  cases.push_back(
      {"rotate", synth::default_scene(synth::SceneKind::Rotate, w, h), RegionKind::OffCentre});
  cases.push_back(
      {"zoom", synth::default_scene(synth::SceneKind::Zoom, w, h), RegionKind::OffCentre});
  for (const double sigma : {2.0, 4.0, 8.0}) {
    auto p = pan;
    p.noise_sigma = sigma;
    p.seed = 7;
    cases.push_back({"pan-noise" + std::to_string(static_cast<int>(sigma)), p, RegionKind::Full});
  }
  auto blur = pan;
  blur.blur_sigma_px = 2.0;
  cases.push_back({"pan-blur2", blur, RegionKind::Full});
  auto light = pan;
  light.illumination_per_s = 60.0;  // 2 grey levels a frame at 30 fps
  cases.push_back({"pan-light60", light, RegionKind::Full});
  return cases;
}

template <class Renderer>
Prepared prepare_with(const Renderer &scene, const SceneCase &c, int n_frames) {
  const synth::SceneParams &p = c.params;
  Prepared out;
  out.name = c.name;
  const cv::Rect full(0, 0, p.width_px, p.height_px);
  // 3DOF with roi-mode=fixed: a square of 0.3 of the smaller side, centred
  // at (0.7, 0.35), where rotation and zoom move the region as a whole.
  const cv::Rect off = haptic::square_roi(full.size(), 0.7, 0.35, 0.3);
  for (int i = 0; i < n_frames; ++i) {
    cv::Mat f;
    scene.render_gray(i, f);
    out.frames.push_back(f);
    const synth::FrameTruth t = scene.truth(i);
    cv::Rect roi = full;
    cv::Vec2d v;
    if (c.region == RegionKind::Object) {
      const synth::ObjectTruth &o = t.objects.at(1);
      roi = cv::Rect(cv::Point(cvRound(o.box_px.x), cvRound(o.box_px.y)),
                     cv::Size(cvRound(o.box_px.width), cvRound(o.box_px.height))) &
            full;
      v = o.velocity_px_s;
    } else {
      if (c.region == RegionKind::OffCentre) roi = off;
      v = scene.region_velocity(cv::Rect2d(roi), i, 2.0);
    }
    out.roi.push_back(roi);
    out.truth_px_s.push_back(v);
    const int64_t dt = i > 0 ? scene.pts_ns(i) - scene.pts_ns(i - 1) : 0;
    out.dt_ns.push_back(dt);
    out.dt_s.push_back(static_cast<double>(dt) * 1e-9);
  }
  return out;
}

Prepared prepare(const SceneCase &c, int n_frames) {
  SceneCase cc = c;
  cc.params.n_frames = n_frames;
  return prepare_with(synth::SceneRenderer(cc.params), cc, n_frames);
}

// A photograph as the plane (pan / rotate / zoom), with the same truth.
Prepared prepare_texture(const cv::Mat &photo, const SceneCase &c, double shot, double shutter,
                         int n_frames) {
  synth::TextureWarpParams tp;
  tp.scene = c.params;
  tp.scene.n_frames = n_frames;
  tp.shot_noise = shot;
  tp.shutter = shutter;
  SceneCase cc = c;
  cc.params = tp.scene;
  return prepare_with(synth::TextureWarpRenderer(photo, tp), cc, n_frames);
}

// The photo scenes of the real-texture set (see the top of this file).
std::vector<Prepared> texture_scenes(const Options &o, int w, int h, int n_frames) {
  std::vector<Prepared> out;
  if (o.clips_dir.empty()) return out;
  const std::vector<std::string> photos =
      o.quick ? std::vector<std::string>{"baboon.jpg"}
              : std::vector<std::string>{"baboon.jpg", "fruits.jpg", "building.jpg"};
  for (const std::string &name : photos) {
    const cv::Mat photo = load_image_bgr(o.clips_dir + "/" + name);
    if (photo.empty()) {
      std::fprintf(stderr, "motion: %s/%s does not load: no real texture from it\n",
                   o.clips_dir.c_str(), name.c_str());
      continue;
    }
    const std::string stem = name.substr(0, name.find('.'));
    const auto pan = synth::default_scene(synth::SceneKind::Pan, w, h);
    out.push_back(prepare_texture(photo, {stem + " pan", pan, RegionKind::Full}, 0, 0, n_frames));
    out.push_back(
        prepare_texture(photo,
                        {stem + " rotate", synth::default_scene(synth::SceneKind::Rotate, w, h),
                         RegionKind::OffCentre},
                        0, 0, n_frames));
    if (o.quick) continue;
    out.push_back(prepare_texture(
        photo,
        {stem + " zoom", synth::default_scene(synth::SceneKind::Zoom, w, h), RegionKind::OffCentre},
        0, 0, n_frames));
    auto real = pan;
    real.noise_sigma = 2.0;
    real.seed = 7;
    out.push_back(
        prepare_texture(photo, {stem + " pan-sensor", real, RegionKind::Full}, 0.3, 0.5, n_frames));
  }
  return out;
}

struct Method {
  enum Kind { Lk, Dis, Farneback } kind = Lk;
  haptic::TrackerParams lk;
  haptic::FlowVelocitySettings velocity;  // flowvelocity's defaults unless the label says
  int dis_preset = 0;
  std::string label;
};

// Runs one method over the scenes `which`. frames_per_scene < 0: all. Errors are
// appended when rel/ang are given; returns the ms per frame of the pass
// (frames 0 and 1 of each scene warm up and are not timed).
class Runner {
 public:
  double run(const Method &m, const std::vector<Prepared> &scenes, const std::vector<size_t> &which,
             int frames_per_scene, std::vector<std::vector<double>> *rel,
             std::vector<std::vector<double>> *ang) {
    double total_ms = 0.0;
    int timed = 0;
    for (const size_t s : which) {
      const Prepared &sc = scenes[s];
      const int n = frames_per_scene < 0
                        ? static_cast<int>(sc.frames.size())
                        : std::min<int>(frames_per_scene + 2, static_cast<int>(sc.frames.size()));
      tracker_.reset();
      if (m.kind == Method::Dis) dis_ = cv::DISOpticalFlow::create(m.dis_preset);
      for (int i = 0; i < n; ++i) {
        const auto t0 = Clock::now();
        bool valid = false;
        cv::Vec2d v(0, 0);
        if (m.kind == Method::Lk) {
          const auto &tracks = tracker_.process(sc.frames[size_t(i)], sc.roi[size_t(i)], m.lk);
          samples_.clear();
          for (const auto &t : tracks)
            if (t.status == haptic::TrackStatus::Tracked) samples_.push_back({t.prev_px, t.cur_px});
          if (i > 0) {
            const auto r = fv_.estimate(samples_, sc.dt_ns[size_t(i)], m.velocity);
            valid = r.valid && r.n_moved > 0;
            v = r.velocity_px_s;
          }
        } else if (i > 0) {
          // Backward flow (frame i to i-1) is defined on frame i's pixels,
          // where the region is: its negation is the chord displacement.
          if (m.kind == Method::Dis)
            dis_->calc(sc.frames[size_t(i)], sc.frames[size_t(i) - 1], flow_);
          else
            cv::calcOpticalFlowFarneback(sc.frames[size_t(i)], sc.frames[size_t(i) - 1], flow_, 0.5,
                                         3, 15, 3, 5, 1.2, 0);
          const cv::Scalar mean = cv::mean(flow_(sc.roi[size_t(i)]));
          v = cv::Vec2d(-mean[0], -mean[1]) / sc.dt_s[size_t(i)];
          valid = std::isfinite(v[0]) && std::isfinite(v[1]);
        }
        const auto t1 = Clock::now();
        if (i >= 2) {
          total_ms += elapsed_ms(t0, t1);
          ++timed;
        }
        if (i == 0 || !rel) continue;
        const cv::Vec2d truth = sc.truth_px_s[size_t(i)];
        const double speed = cv::norm(truth);
        if (speed < 1e-9) continue;
        if (!valid) {
          (*rel)[s].push_back(1.0);
          (*ang)[s].push_back(180.0);
          continue;
        }
        (*rel)[s].push_back(cv::norm(v - truth) / speed);
        const double vn = cv::norm(v);
        const double c = vn > 0 ? std::clamp(v.dot(truth) / (vn * speed), -1.0, 1.0) : -1.0;
        (*ang)[s].push_back(std::acos(c) * 180.0 / kPi);
      }
    }
    return timed ? total_ms / timed : 0.0;
  }

 private:
  haptic::FeatureTracker tracker_;
  haptic::FlowVelocity fv_;
  std::vector<haptic::MotionSample> samples_;
  cv::Ptr<cv::DISOpticalFlow> dis_;
  cv::Mat flow_;
};

struct Result {
  std::string size;
  Method method;
  double rel_median = 0, rel_p95 = 0, ang_median = 0, ang_p95 = 0;
  int failures = 0, frames = 0;
  Spread ms_1t, ms_mt;
  bool front_median = false, front_p95 = false;
  std::vector<std::vector<double>> rel, ang;  // per scene
  // Real textures (640×480 only): per photo scene, pooled, its own front.
  std::vector<std::vector<double>> tex_rel, tex_ang;
  double tex_median = 0, tex_p95 = 0, tex_ang_median = 0;
  int tex_failures = 0, tex_frames = 0;
  bool tex_front = false;
};

// Pareto front on (ms one thread, error): no other point is at least as
// good in both and better in one.
void mark_front(std::vector<Result *> &rs, bool p95) {
  for (Result *a : rs) {
    bool dominated = false;
    const double ea = p95 ? a->rel_p95 : a->rel_median;
    for (const Result *b : rs) {
      const double eb = p95 ? b->rel_p95 : b->rel_median;
      if (b != a && b->ms_1t.median <= a->ms_1t.median && eb <= ea &&
          (b->ms_1t.median < a->ms_1t.median || eb < ea)) {
        dominated = true;
        break;
      }
    }
    (p95 ? a->front_p95 : a->front_median) = !dominated;
  }
}

const char *kind_name(const Method &m) {
  return m.kind == Method::Lk ? "lk" : m.kind == Method::Dis ? "dis" : "farneback";
}

}  // namespace

int run_motion(const Options &o) {
  // The grid: LK settings as featuretrack's properties.
  const std::vector<int> max_features =
      o.quick ? std::vector<int>{100, 200} : std::vector<int>{50, 100, 200, 400};
  const std::vector<int> win_sizes =
      o.quick ? std::vector<int>{11, 21} : std::vector<int>{11, 21, 31};
  const std::vector<int> levels = o.quick ? std::vector<int>{3} : std::vector<int>{1, 3};
  const std::vector<double> redetect =
      o.quick ? std::vector<double>{0.5} : std::vector<double>{0.25, 0.5, 0.9};
  const std::vector<cv::Size> sizes =
      o.quick ? std::vector<cv::Size>{{640, 480}} : std::vector<cv::Size>{{640, 480}, {1280, 720}};
  const int n_frames = o.quick ? 8 : 12;      // per scene, for the errors
  const int timing_frames = o.quick ? 2 : 4;  // per scene and timing run, after 2 warm-up frames
  const int runs = 3;
  const int default_threads = cv::getNumThreads();

  std::vector<Method> methods;
  for (int f : max_features)
    for (int w : win_sizes)
      for (int l : levels)
        for (double r : redetect) {
          Method m;
          m.kind = Method::Lk;
          m.lk.detect.max_corners = f;
          m.lk.min_features = std::max(1, static_cast<int>(std::lround(r * f)));
          m.lk.win_size_px = w;
          m.lk.pyramid_levels = l;
          m.label = "lk f" + std::to_string(f) + " w" + std::to_string(w) + " l" +
                    std::to_string(l) + " m" + std::to_string(m.lk.min_features);
          methods.push_back(m);
        }
  // The thesis's mean (eq. (2)/(10)) beside flowvelocity's default estimator,
  // for the default max-features, levels and re-detection at both windows.
  if (haptic::FlowVelocitySettings().estimator != haptic::VelocityEstimator::Mean) {
    const haptic::TrackerParams d;
    for (int w : {11, 21}) {
      Method m;
      m.kind = Method::Lk;
      m.lk = d;
      m.lk.win_size_px = w;
      m.velocity.estimator = haptic::VelocityEstimator::Mean;
      m.label = "lk f" + std::to_string(d.detect.max_corners) + " w" + std::to_string(w) + " l" +
                std::to_string(d.pyramid_levels) + " m" + std::to_string(d.min_features) + " mean";
      methods.push_back(m);
    }
  }
  const struct {
    int preset;
    const char *name;
  } presets[] = {{cv::DISOpticalFlow::PRESET_ULTRAFAST, "dis ultrafast"},
                 {cv::DISOpticalFlow::PRESET_FAST, "dis fast"},
                 {cv::DISOpticalFlow::PRESET_MEDIUM, "dis medium"}};
  for (const auto &p : presets) {
    Method m;
    m.kind = Method::Dis;
    m.dis_preset = p.preset;
    m.label = p.name;
    methods.push_back(m);
  }
  {
    Method m;
    m.kind = Method::Farneback;
    m.label = "farneback";
    methods.push_back(m);
  }

  std::vector<Result> results;
  std::vector<std::string> scene_names, tex_names;
  Runner runner;
  for (const cv::Size &size : sizes) {
    const std::string size_name = std::to_string(size.width) + "x" + std::to_string(size.height);
    std::fprintf(stderr, "motion %s: rendering scenes\n", size_name.c_str());
    std::vector<Prepared> scenes;
    for (const SceneCase &c : scene_cases(size.width, size.height))
      if (!o.quick || c.name == "pan" || c.name == "objects" || c.name == "rotate" ||
          c.name == "zoom" || c.name == "pan-noise8")
        scenes.push_back(prepare(c, n_frames));
    std::vector<size_t> every(scenes.size());
    for (size_t s = 0; s < scenes.size(); ++s) every[s] = s;
    std::vector<Prepared> textures;
    if (size.width == 640) textures = texture_scenes(o, size.width, size.height, n_frames);
    std::vector<size_t> every_tex(textures.size());
    for (size_t s = 0; s < textures.size(); ++s) every_tex[s] = s;
    if (size.width == 640) {
      tex_names.clear();
      for (const auto &t : textures) tex_names.push_back(t.name);
    }
    // Timing sets: LK on the three kinds of region (whole frame, object box,
    // fixed square: pan, objects, rotate); a dense flow costs the same on
    // any content (the whole frame), timed on pan.
    const std::vector<size_t> lk_timing = {0, 1, 2}, dense_timing = {0};
    scene_names.clear();
    for (const auto &s : scenes) scene_names.push_back(s.name);
    std::fprintf(stderr, "motion %s: %zu methods × %zu scenes\n", size_name.c_str(), methods.size(),
                 scenes.size());
    for (const Method &m : methods) {
      Result r;
      r.size = size_name;
      r.method = m;
      r.rel.assign(scenes.size(), {});
      r.ang.assign(scenes.size(), {});
      cv::setNumThreads(1);
      runner.run(m, scenes, every, -1, &r.rel, &r.ang);
      if (!textures.empty()) {
        r.tex_rel.assign(textures.size(), {});
        r.tex_ang.assign(textures.size(), {});
        runner.run(m, textures, every_tex, -1, &r.tex_rel, &r.tex_ang);
        std::vector<double> tr, ta;
        for (size_t s = 0; s < textures.size(); ++s) {
          tr.insert(tr.end(), r.tex_rel[s].begin(), r.tex_rel[s].end());
          ta.insert(ta.end(), r.tex_ang[s].begin(), r.tex_ang[s].end());
          for (const double a : r.tex_ang[s]) r.tex_failures += a >= 180.0;
        }
        r.tex_frames = static_cast<int>(tr.size());
        r.tex_median = quantile(tr, 0.5);
        r.tex_p95 = quantile(tr, 0.95);
        r.tex_ang_median = quantile(ta, 0.5);
      }
      const std::vector<size_t> &timing = m.kind == Method::Lk ? lk_timing : dense_timing;
      std::vector<double> t1, tm;
      for (int k = 0; k < runs; ++k) {
        cv::setNumThreads(1);
        t1.push_back(runner.run(m, scenes, timing, timing_frames, nullptr, nullptr));
        cv::setNumThreads(default_threads);
        tm.push_back(runner.run(m, scenes, timing, timing_frames, nullptr, nullptr));
      }
      r.ms_1t = spread(t1);
      r.ms_mt = spread(tm);
      std::vector<double> all_rel, all_ang;
      for (size_t s = 0; s < scenes.size(); ++s) {
        all_rel.insert(all_rel.end(), r.rel[s].begin(), r.rel[s].end());
        all_ang.insert(all_ang.end(), r.ang[s].begin(), r.ang[s].end());
        for (size_t k = 0; k < r.ang[s].size(); ++k) r.failures += r.ang[s][k] >= 180.0;
      }
      r.frames = static_cast<int>(all_rel.size());
      r.rel_median = quantile(all_rel, 0.5);
      r.rel_p95 = quantile(all_rel, 0.95);
      r.ang_median = quantile(all_ang, 0.5);
      r.ang_p95 = quantile(all_ang, 0.95);
      results.push_back(std::move(r));
    }
  }
  cv::setNumThreads(default_threads);
  for (const cv::Size &size : sizes) {
    const std::string size_name = std::to_string(size.width) + "x" + std::to_string(size.height);
    std::vector<Result *> group;
    for (Result &r : results)
      if (r.size == size_name) group.push_back(&r);
    mark_front(group, false);
    mark_front(group, true);
  }
  // The front on the real textures: the same timing, the photo scenes' error.
  {
    std::vector<Result *> tex;
    for (Result &r : results)
      if (!r.tex_rel.empty()) tex.push_back(&r);
    for (Result *a : tex) {
      bool dominated = false;
      for (const Result *b : tex)
        if (b != a && b->ms_1t.median <= a->ms_1t.median && b->tex_median <= a->tex_median &&
            (b->ms_1t.median < a->ms_1t.median || b->tex_median < a->tex_median))
          dominated = true;
      a->tex_front = !dominated;
    }
  }
  const auto is_default_lk = [](const Method &m) {
    const haptic::TrackerParams d;
    return m.kind == Method::Lk &&
           m.velocity.estimator == haptic::FlowVelocitySettings().estimator &&
           m.lk.detect.max_corners == d.detect.max_corners && m.lk.win_size_px == d.win_size_px &&
           m.lk.pyramid_levels == d.pyramid_levels && m.lk.min_features == d.min_features;
  };
  if (!tex_names.empty()) {
    Csv tex(o.out_dir + "/motion_texture.csv",
            "size,method,label,max_features,win_size_px,pyramid_levels,min_features,"
            "rel_err_median,rel_err_p95,ang_err_median_deg,no_estimate,frames,ms_1thread_median,"
            "front_median,generated_rel_err_median,generated_front_median,is_default");
    Csv tex_scenes(o.out_dir + "/motion_texture_scenes.csv",
                   "size,label,scene,rel_err_median,rel_err_p95,ang_err_median_deg,front_median,"
                   "is_default");
    for (const Result &r : results) {
      if (r.tex_rel.empty()) continue;
      const bool lk = r.method.kind == Method::Lk;
      std::fprintf(tex.file(), "%s,%s,%s,%d,%d,%d,%d,%.4f,%.4f,%.3f,%d,%d,%.3f,%d,%.4f,%d,%d\n",
                   r.size.c_str(), kind_name(r.method), r.method.label.c_str(),
                   lk ? r.method.lk.detect.max_corners : 0, lk ? r.method.lk.win_size_px : 0,
                   lk ? r.method.lk.pyramid_levels : 0, lk ? r.method.lk.min_features : 0,
                   r.tex_median, r.tex_p95, r.tex_ang_median, r.tex_failures, r.tex_frames,
                   r.ms_1t.median, r.tex_front ? 1 : 0, r.rel_median, r.front_median ? 1 : 0,
                   is_default_lk(r.method) ? 1 : 0);
      for (size_t s = 0; s < r.tex_rel.size(); ++s)
        std::fprintf(tex_scenes.file(), "%s,%s,%s,%.4f,%.4f,%.3f,%d,%d\n", r.size.c_str(),
                     r.method.label.c_str(), tex_names[s].c_str(), quantile(r.tex_rel[s], 0.5),
                     quantile(r.tex_rel[s], 0.95), quantile(r.tex_ang[s], 0.5), r.tex_front ? 1 : 0,
                     is_default_lk(r.method) ? 1 : 0);
    }
  }

  Csv configs(o.out_dir + "/motion_configs.csv",
              "size,method,label,max_features,win_size_px,pyramid_levels,min_features,"
              "rel_err_median,rel_err_p95,ang_err_median_deg,ang_err_p95_deg,no_estimate,frames,"
              "ms_1thread_median,ms_1thread_min,ms_1thread_max,ms_threads_median,"
              "ms_threads_min,ms_threads_max,front_median,front_p95");
  for (const Result &r : results) {
    const bool lk = r.method.kind == Method::Lk;
    std::fprintf(configs.file(),
                 "%s,%s,%s,%d,%d,%d,%d,%.4f,%.4f,%.3f,%.3f,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,"
                 "%d\n",
                 r.size.c_str(), kind_name(r.method), r.method.label.c_str(),
                 lk ? r.method.lk.detect.max_corners : 0, lk ? r.method.lk.win_size_px : 0,
                 lk ? r.method.lk.pyramid_levels : 0, lk ? r.method.lk.min_features : 0,
                 r.rel_median, r.rel_p95, r.ang_median, r.ang_p95, r.failures, r.frames,
                 r.ms_1t.median, r.ms_1t.min, r.ms_1t.max, r.ms_mt.median, r.ms_mt.min, r.ms_mt.max,
                 r.front_median ? 1 : 0, r.front_p95 ? 1 : 0);
  }

  // Per scene: every method (the report shows the front, the default and
  // the dense methods).
  Csv per_scene(o.out_dir + "/motion_scenes.csv",
                "size,label,scene,rel_err_median,rel_err_p95,ang_err_median_deg,front_median,"
                "is_default");
  for (const Result &r : results) {
    const bool is_default = is_default_lk(r.method);
    for (size_t s = 0; s < r.rel.size(); ++s)
      std::fprintf(per_scene.file(), "%s,%s,%s,%.4f,%.4f,%.3f,%d,%d\n", r.size.c_str(),
                   r.method.label.c_str(), scene_names[s].c_str(), quantile(r.rel[s], 0.5),
                   quantile(r.rel[s], 0.95), quantile(r.ang[s], 0.5), r.front_median ? 1 : 0,
                   is_default ? 1 : 0);
  }

  // Summary: per size, the element's default, the fastest and the most
  // accurate LK on the front, and each dense method.
  Csv summary(o.out_dir + "/motion_summary.csv",
              "size,what,label,rel_err_median,rel_err_p95,ang_err_median_deg,ms_1thread_median,"
              "ms_1thread_min,ms_1thread_max,ms_threads_median,on_front");
  auto line = [&](const Result &r, const char *what) {
    std::fprintf(summary.file(), "%s,%s,%s,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%s\n", r.size.c_str(),
                 what, r.method.label.c_str(), r.rel_median, r.rel_p95, r.ang_median,
                 r.ms_1t.median, r.ms_1t.min, r.ms_1t.max, r.ms_mt.median,
                 r.front_median ? "yes" : "no");
  };
  for (const cv::Size &size : sizes) {
    const std::string size_name = std::to_string(size.width) + "x" + std::to_string(size.height);
    const Result *def = nullptr, *fast = nullptr, *best = nullptr, *other = nullptr;
    for (const Result &r : results) {
      if (r.size != size_name || r.method.kind != Method::Lk) continue;
      const auto &p = r.method.lk;
      if (is_default_lk(r.method)) def = &r;
      const haptic::TrackerParams d;
      if (r.method.velocity.estimator == haptic::FlowVelocitySettings().estimator &&
          p.detect.max_corners == d.detect.max_corners && p.pyramid_levels == d.pyramid_levels &&
          p.min_features == d.min_features && p.win_size_px == (d.win_size_px == 21 ? 11 : 21))
        other = &r;
      if (!r.front_median) continue;
      if (!fast || r.ms_1t.median < fast->ms_1t.median) fast = &r;
      if (!best || r.rel_median < best->rel_median) best = &r;
    }
    if (def) line(*def, "featuretrack default");
    if (other) line(*other, "the default with the other win-size (11 / 21)");
    if (fast) line(*fast, "fastest LK on the front");
    if (best) line(*best, "most accurate LK on the front");
    for (const Result &r : results)
      if (r.size == size_name && r.method.kind != Method::Lk) line(r, "dense");
  }
  return 0;
}

}  // namespace report
