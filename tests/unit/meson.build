# tests/unit/<folder>: each src/ folder's library on its own, no GStreamer.
# unit_tests: folder → [test names]; test <name> is <folder>/<name>_test.cpp,
# linked with that folder's library (and synth for scenes with truth).
unit_tests = {
  'features' : ['feature_tracker'] + (sanitized ? [] : ['steady_state_alloc']),
  'motion' : ['flow_velocity'],
  'gain' : ['gain_law'],
  'pose' : ['euler', 'posit', 'pose_estimator', 'pose_velocity', 'model_file'] +
           (sanitized ? [] : ['steady_state_alloc']),
  'synth' : ['scene', 'cube'],
  'overlay' : ['haptic_overlay'],
}
unit_deps = {
  'features' : [haptic_features_dep, haptic_motion_dep, haptic_gain_dep, haptic_synth_dep],
  'motion' : [haptic_motion_dep, haptic_synth_dep],
  'gain' : [haptic_gain_dep],
  'pose' : [haptic_pose_dep, haptic_synth_dep],
  'synth' : [haptic_synth_dep],
  'overlay' : [haptic_overlay_dep],
}
foreach folder, names : unit_tests
  foreach t : names
    exe = executable('unit-' + folder + '-' + t, folder / t + '_test.cpp',
      include_directories : tests_common_inc,
      dependencies : unit_deps[folder] + [gtest_dep])
    test('unit-' + folder + '-' + t, exe, env : test_env, suite : ['unit', folder],
      timeout : 120)
  endforeach
endforeach

subdir('spidar')
