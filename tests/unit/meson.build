# tests/unit: src/ stages without GStreamer.
foreach t : ['gain_law', 'flow_velocity', 'tracker', 'alloc']
  exe = executable('unit-' + t, t + '_test.cpp',
    dependencies : [haptic_core_dep, haptic_synth_dep, gtest_dep])
  test('unit-' + t, exe, env : test_env, suite : 'unit', timeout : 120)
endforeach
