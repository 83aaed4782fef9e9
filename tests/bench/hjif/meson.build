# tests/bench/hjif: writing and reading a 2-hour MPEG-I Haptics track.
bench_hjif = executable('bench-hjif', 'hjif_bench.cpp',
  dependencies : [haptic_hjif_dep, nlohmann_json_dep])
benchmark('bench-hjif', bench_hjif, timeout : 300)
