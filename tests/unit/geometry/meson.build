# tests/unit/geometry: rotations and small vectors (src/geometry), no GStreamer.
foreach t : ['rotation', 'vec']
  exe = executable('unit-geometry-' + t, t + '_test.cpp',
    dependencies : [haptic_geometry_dep, gtest_dep])
  test('unit-geometry-' + t, exe, env : test_env, suite : ['unit', 'geometry'], timeout : 60)
endforeach
