# tests/fuzz: libFuzzer targets (clang, ASan + UBSan) for the model-file,
# the MPEG-I Haptics track (hjif) readers and the SPIDAR-G IN-packet parser,
# run briefly on the corpus in the
# tree. Longer runs: tests/fuzz/run.sh SECONDS.
# Defined whether or not clang is installed when the build is configured
# (pipelines/setup.sh --tests installs it later on a machine that ran the demo
# first): run.sh looks for clang++ when it runs, and skips (77) without it.
test('fuzz-short', find_program('run.sh'),
  args : ['15', meson.current_build_dir()],
  suite : 'fuzz', timeout : 300, is_parallel : false)
