# tests/unit/synth: the scene generator and its ground truth (src/synth), no GStreamer.
foreach t : ['scene', 'cube', 'texture_warp']
  exe = executable('unit-synth-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_synth_dep, gtest_dep])
  test('unit-synth-' + t, exe, env : test_env, suite : ['unit', 'synth'], timeout : 120)
endforeach
