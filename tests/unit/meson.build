# tests/unit: src/ stages without GStreamer.
# The allocation tests interpose malloc, which a sanitizer's runtime owns.
alloc_tests = get_option('b_sanitize') == 'none' ? ['alloc'] : []
foreach t : ['gain_law', 'flow_velocity', 'tracker'] + alloc_tests
  exe = executable('unit-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_core_dep, haptic_synth_dep, gtest_dep])
  test('unit-' + t, exe, env : test_env, suite : 'unit', timeout : 120)
endforeach
