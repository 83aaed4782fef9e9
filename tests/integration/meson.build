# tests/integration: real pipelines on generated files, and the user scripts.
integration_pipeline = executable('integration-pipeline', 'pipeline_test.cpp',
  include_directories : tests_common_inc,
  dependencies : [gst_dep, hapticmeta_dep, opencv_dep, dependency('gtest', main : false)])
test('integration-pipeline', integration_pipeline, args : [hapticgen], env : test_env,
  suite : 'integration', timeout : 300, depends : [gsthaptic], is_parallel : false)
test('integration-scripts', find_program('scripts_test.sh'),
  args : [meson.project_source_root(), meson.project_build_root()],
  env : test_env, suite : 'integration', timeout : 300,
  depends : [gsthaptic, hapticgen, hapticplay], is_parallel : false)

# hapticgen end to end.
test('integration-hapticgen', find_program('hapticgen_test.sh'), args : [hapticgen],
  env : test_env, suite : 'integration', timeout : 120)

# The same scene at three frame heights feels the same (gaincontrol's reference-height).
integration_resolution = executable('integration-resolution', 'resolution_test.cpp',
  include_directories : tests_common_inc,
  dependencies : [gst_dep, dependency('gtest', main : false)])
test('integration-resolution', integration_resolution, args : [hapticgen], env : test_env,
  suite : 'integration', timeout : 300, depends : [gsthaptic], is_parallel : false)
