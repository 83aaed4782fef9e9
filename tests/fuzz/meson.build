# tests/fuzz: libFuzzer targets (clang, ASan + UBSan) for the model-file
# reader and the SPIDAR-G IN-packet parser, run briefly on the corpus in the
# tree. Longer runs: tests/fuzz/run.sh SECONDS.
clangxx = find_program('clang++', required : false)
if clangxx.found()
  test('fuzz-short', find_program('run.sh'),
    args : ['15', meson.current_build_dir()],
    suite : 'fuzz', timeout : 300, is_parallel : false)
endif
