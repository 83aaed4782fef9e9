# tests/pose: the 6DOF pose stage (src/pose) against the synthetic cube's truth.
# The allocation tests interpose malloc, which a sanitizer's runtime owns.
alloc_tests = get_option('b_sanitize') == 'none' ? ['alloc'] : []
foreach t : ['euler', 'posit', 'pose_estimator', 'pose_velocity', 'model_file'] + alloc_tests
  exe = executable('pose-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_pose_dep, haptic_synth_dep, gtest_dep])
  test('pose-' + t, exe, env : test_env, suite : 'pose', timeout : 120)
endforeach

# The posit-pose element, compiled into its test and registered statically,
# with a registry and plugin path of its own: it runs whether or not the
# plugin already carries the element.
if is_variable('hapticmeta_dep') and gstcheck_dep.found()
  pose_gst_env = environment()
  pose_gst_env.set('GST_PLUGIN_PATH_1_0', '')
  pose_gst_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
  pose_gst_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'registry.bin')
  exe = executable('pose-gst-element',
    'gst_posit_pose_test.cpp', meson.project_source_root() / 'gst/elements/gstpositpose.cpp',
    include_directories : include_directories('../../gst/elements'),
    dependencies : [gst_dep, gstbase_dep, gstcheck_dep, hapticmeta_dep, haptic_pose_dep,
                    haptic_synth_dep, gtest_dep])
  test('pose-gst-element', exe, env : pose_gst_env, suite : 'pose', timeout : 120)
endif

# The pose benchmark (source in tests/bench/pose): meson test --benchmark --suite pose -v
bench_pose = executable('bench-pose', '../bench/pose/pose_bench.cpp',
  dependencies : [haptic_pose_dep, haptic_synth_dep])
benchmark('bench-pose', bench_pose, suite : 'pose', timeout : 600)
