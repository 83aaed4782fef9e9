# tests/pose: the 6DOF pose stage (src/pose) against the synthetic cube's truth.
foreach t : ['euler', 'posit', 'pose_estimator', 'pose_velocity', 'model_file']
  exe = executable('pose-' + t, t + '_test.cpp',
    dependencies : [haptic_pose_dep, haptic_synth_dep, gtest_dep])
  test('pose-' + t, exe, env : test_env, suite : 'pose', timeout : 120)
endforeach
