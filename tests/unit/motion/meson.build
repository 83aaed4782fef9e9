# tests/unit/motion: Δt from time stamps and the region velocity (src/motion), no GStreamer.
foreach t : ['frame_clock', 'flow_velocity']
  exe = executable('unit-motion-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_motion_dep, haptic_synth_dep, gtest_dep])
  test('unit-motion-' + t, exe, env : test_env, suite : ['unit', 'motion'], timeout : 120)
endforeach
