# tests/bench: benchmarks that print numbers (meson test -C build --benchmark -v).
bench_chain = executable('bench-chain', 'chain_bench.cpp',
  dependencies : [gst_dep, gstvideo_dep, dependency('gstreamer-app-1.0'), haptic_core_dep, haptic_synth_dep])
benchmark('bench-chain', bench_chain, args : [hapticgen], env : test_env,
  depends : [gsthaptic], timeout : 600)

if import('fs').exists('spidar/meson.build')
  subdir('spidar')
endif
subdir('report')
subdir('soak')
