# The pose benchmark: meson test -C build --benchmark --suite pose -v
bench_pose = executable('bench-pose', 'pose_bench.cpp',
  dependencies : [haptic_pose_dep, haptic_synth_dep])
benchmark('bench-pose', bench_pose, suite : 'pose', timeout : 600)
# The 6DOF chain in a pipeline against decode-only: meson test -C build --benchmark --suite pose -v
if not sanitized  # it interposes malloc
bench_pose_chain = executable('bench-pose-chain', 'pose_chain_bench.cpp',
  include_directories : tests_common_inc,
  dependencies : [gst_dep, hapticmeta_dep, opencv_dep])
benchmark('bench-pose-chain', bench_pose_chain, args : [hapticgen], suite : 'pose',
  env : test_env, depends : [gsthaptic], timeout : 600)
endif
