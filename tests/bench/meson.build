# tests/bench: benchmarks that print numbers (meson test -C build --benchmark -v).
bench_chain = executable('bench-chain', 'chain_bench.cpp',
  dependencies : [gst_dep, gstvideo_dep, gstapp_dep, haptic_features_dep, haptic_motion_dep,
                  haptic_synth_dep])
benchmark('bench-chain', bench_chain, args : [hapticgen], env : test_env,
  depends : [gsthaptic], timeout : 600)

subdir('spidar')
subdir('pose')
subdir('report')
subdir('soak')
subdir('hjif')
