# tests/unit/gain: the gain laws (src/gain), no GStreamer.
foreach t : ['gain_law']
  exe = executable('unit-gain-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_gain_dep, gtest_dep])
  test('unit-gain-' + t, exe, env : test_env, suite : ['unit', 'gain'], timeout : 120)
endforeach
