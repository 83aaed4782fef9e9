# tests/synth: the scene generator and its ground truth.
synth_scene_test = executable('synth-scene-test', 'scene_test.cpp',
  dependencies : [haptic_synth_dep, gtest_dep])
test('synth-scene', synth_scene_test, env : test_env, suite : 'synth', timeout : 120)

synth_cube_test = executable('synth-cube-test', 'cube_test.cpp',
  dependencies : [haptic_synth_dep, gtest_dep])
test('synth-cube', synth_cube_test, env : test_env, suite : 'synth', timeout : 120)

# hapticgen end to end (gst/tools is built before tests/).
if is_variable('hapticgen')
  test('synth-hapticgen', find_program('hapticgen_check.sh'), args : [hapticgen],
    env : test_env, suite : 'synth', timeout : 120)
endif
