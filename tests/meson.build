# tests/, one axis, by kind: unit/<src folder> (src/ without GStreamer),
# elements/ (one file per element and the metadata library, GstHarness),
# integration/ (real pipelines, the tools and scripts), stability/ (extreme
# cases and bad input), fuzz/ (libFuzzer), bench/ (benchmarks that print
# numbers). Every test file is named <what it tests>_test.<ext>.
# Every test runs against the plugin in the build tree, with its own registry.
test_env = environment()
test_env.set('GST_PLUGIN_PATH_1_0', meson.project_build_root() / 'gst' / 'elements')
test_env.set('GST_REGISTRY_1_0', meson.project_build_root() / 'tests' / 'registry.bin')
test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
test_env.append('GST_PLUGIN_PATH_1_0', gst_dep.get_variable('pluginsdir'))
test_env.set('HAPTIC_BUILD_ROOT', meson.project_build_root())
test_env.set('HAPTIC_SOURCE_ROOT', meson.project_source_root())

tests_common_inc = include_directories('common')
gstapp_dep = dependency('gstreamer-app-1.0')
# The allocation tests interpose malloc, which a sanitizer's runtime owns.
sanitized = get_option('b_sanitize') != 'none'

subdir('unit')
subdir('elements')
subdir('integration')
subdir('stability')
subdir('fuzz')
subdir('bench')
