# tests/bench/spidar: QP and pose solve times, servo rate/jitter/latency
# against the simulated controller (meson test -C build --benchmark -v).
bench_spidar = executable('bench-spidar', 'spidar_bench.cpp',
  dependencies : [haptic_spidar_dep])
benchmark('bench-spidar', bench_spidar, args : ['--seconds', '10'], timeout : 120)
