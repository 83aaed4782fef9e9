# tests/unit/overlay: the overlay drawing (src/overlay), no GStreamer.
foreach t : ['haptic_overlay']
  exe = executable('unit-overlay-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_overlay_dep, gtest_dep])
  test('unit-overlay-' + t, exe, env : test_env, suite : ['unit', 'overlay'], timeout : 120)
endforeach
