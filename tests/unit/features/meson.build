# tests/unit/features: Shi-Tomasi and the tracker (src/features), no GStreamer.
foreach t : ['feature_tracker', 'luma', 'lk_pyramid'] + (sanitized ? [] : ['steady_state_alloc'])
  exe = executable('unit-features-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_features_dep, haptic_motion_dep, haptic_gain_dep, haptic_synth_dep,
                    gtest_dep])
  test('unit-features-' + t, exe, env : test_env, suite : ['unit', 'features'], timeout : 120)
endforeach
