# tests/overlay: the overlay drawing (src/overlay) without GStreamer.
exe = executable('overlay-draw', 'draw_test.cpp',
  dependencies : [haptic_overlay_dep, gtest_dep])
test('overlay-draw', exe, env : test_env, suite : 'overlay', timeout : 60)
