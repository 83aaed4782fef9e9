# tests/unit/pose: the 6DOF pose stage (src/pose) against the synthetic cube's
# truth, no GStreamer.
pose_unit_tests = ['euler', 'posit', 'pose_estimator', 'pose_velocity', 'model_file',
  'one_euro_filter', 'outliers_continuity', 'textured_box', 'track_anchor']
foreach t : pose_unit_tests + (sanitized ? [] : ['steady_state_alloc', 'chain_alloc'])
  exe = executable('unit-pose-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_pose_dep, haptic_synth_dep, gtest_dep])
  test('unit-pose-' + t, exe, env : test_env, suite : ['unit', 'pose'], timeout : 120)
endforeach
