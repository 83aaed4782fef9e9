# tests/elements: each element (and the metadata library) under GstHarness
# and in small pipelines, against the plugin in the build tree.
foreach t : ['featuretrack', 'featuretrack_region', 'flowvelocity', 'gaincontrol', 'spidarsink',
           'hapticoverlay', 'hapticmeta', 'hapticsink', 'mutable_properties', 'hapticaudio',
           'hjif']
  exe = executable('elements-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, hapticmeta_dep,
                    haptic_synth_dep, gtest_dep])
  test('elements-' + t, exe, env : test_env, suite : 'elements', timeout : 180,
    depends : gsthaptic)
endforeach

# The uninstalled .pc: a C program that reads a meta, and one that includes
# gsthapticsink.h, built against it alone (gst/libs/gst/haptic/README.md).
test('elements-pkgconfig', find_program('bash'),
  args : [files('pkgconfig_test.sh'), meson.project_build_root()],
  suite : 'elements', timeout : 120, depends : hapticmeta_lib)

# The posit-pose element, compiled into its test and registered statically,
# with a registry and plugin path of its own.
pose_gst_env = environment()
pose_gst_env.set('GST_PLUGIN_PATH_1_0', '')
pose_gst_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
pose_gst_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'registry.bin')
exe = executable('elements-positpose',
  'positpose_test.cpp', meson.project_source_root() / 'gst/elements/gstpositpose.cpp',
  include_directories : [include_directories('../../gst/elements'), tests_common_inc],
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, gstcheck_dep, hapticmeta_dep, haptic_pose_dep,
                  haptic_motion_dep, haptic_features_dep, haptic_synth_dep, gtest_dep])
test('elements-positpose', exe, env : pose_gst_env, suite : 'elements', timeout : 120)

# evdevffsink against a umockdev-emulated force-feedback node, under
# umockdev-wrapper (tests/common/fake_evdev_ff.h); G_SLICE empty as in
# tests/unit/spidar.
if umockdev_dep.found() and find_program('umockdev-wrapper', required : false).found()
  evdev_env = environment()
  evdev_env.set('GST_PLUGIN_PATH_1_0', meson.project_build_root() / 'gst' / 'elements')
  evdev_env.append('GST_PLUGIN_PATH_1_0', gst_dep.get_variable('pluginsdir'))
  evdev_env.set('GST_REGISTRY_1_0', meson.project_build_root() / 'tests' / 'registry.bin')
  evdev_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
  evdev_env.set('G_SLICE', '')
  exe = executable('elements-evdevffsink', 'evdevffsink_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [gst_dep, gstapp_dep, hapticmeta_dep, gtest_dep, umockdev_dep])
  test('elements-evdevffsink', find_program('umockdev-wrapper'), args : [exe], env : evdev_env,
    suite : 'elements', timeout : 180, depends : gsthaptic, is_parallel : false)
endif
