# tests/bench/report: error against run time for every choice the elements
# offer, and the whole chain. tests/bench/report/report.sh builds,
# runs bench-report, draws the plots (gnuplot) and writes report/REPORT.md.
# the pose section reads photographs to texture its box (cv::imread)
opencv_imgcodecs_dep = meson.get_compiler('cpp').find_library('opencv_imgcodecs')
bench_report = executable('bench-report',
  'main.cpp', 'motion.cpp', 'pose.cpp', 'chain.cpp', 'gain.cpp', 'real.cpp',
  dependencies : [gst_dep, gstcheck_dep, gstapp_dep, gstvideo_dep, hapticmeta_dep, haptic_features_dep, haptic_motion_dep, haptic_gain_dep, haptic_synth_dep,
                  haptic_pose_dep, opencv_imgcodecs_dep])

# The quick report end to end (needs gnuplot: pipelines/setup.sh --tests).
test('report-quick', find_program('report_test.sh'),
  args : [meson.project_build_root(), meson.current_build_dir() / 'quick'],
  env : test_env, suite : 'report', timeout : 300, is_parallel : false,
  depends : [bench_report, gsthaptic, hapticgen, bench_spidar])
