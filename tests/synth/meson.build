# tests/synth: the scene generator and its ground truth.
synth_scene_test = executable('synth-scene-test', 'scene_test.cpp',
  dependencies : [haptic_synth_dep, gtest_dep])
test('synth-scene', synth_scene_test, env : test_env, suite : 'synth', timeout : 120)
