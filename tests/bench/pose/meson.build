# The pose benchmark: meson test -C build --benchmark --suite pose -v
bench_pose = executable('bench-pose', 'pose_bench.cpp',
  dependencies : [haptic_pose_dep, haptic_synth_dep])
benchmark('bench-pose', bench_pose, suite : 'pose', timeout : 600)
