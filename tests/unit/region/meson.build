# tests/unit/region: the pointer's region (eq. (8a)/(8b)) and the region
# selector (src/region), no GStreamer.
foreach t : ['pointer_region', 'region_selector']
  exe = executable('unit-region-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_region_dep, gtest_dep])
  test('unit-region-' + t, exe, env : test_env, suite : ['unit', 'region'], timeout : 60)
endforeach
