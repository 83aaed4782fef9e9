# bench-soak: the 2DOF pipeline looped on a generated file for 10 minutes,
# RSS and servo stats sampled every 10 s. Not in CI:
#   meson test -C build --benchmark --suite soak -v
# or, for another length: build/tests/bench/soak/bench-soak build/gst/tools/hapticgen --minutes 2
bench_soak = executable('bench-soak', 'soak.cpp', dependencies : [gst_dep])
benchmark('bench-soak', bench_soak, args : [hapticgen], env : test_env, suite : 'soak',
  depends : [gsthaptic, hapticgen], timeout : 900)
