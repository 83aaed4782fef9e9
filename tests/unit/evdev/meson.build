# tests/unit/evdev: the force-feedback library (no GStreamer).
test('unit-evdev-ff_effect',
  executable('unit-evdev-ff_effect', 'ff_effect_test.cpp',
    dependencies : [haptic_evdev_dep, gtest_dep]),
  env : test_env, timeout : 60, suite : ['unit', 'evdev'])

# The device and its renderer against a umockdev-emulated event node, run
# under umockdev-wrapper (tests/common/fake_evdev_ff.h).
umockdev_wrapper = find_program('umockdev-wrapper', required : false)
if umockdev_dep.found() and umockdev_wrapper.found()
  evdev_device_test = executable('unit-evdev-ff_device', 'ff_device_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_evdev_dep, gtest_dep, umockdev_dep])
  test('unit-evdev-ff_device', umockdev_wrapper, args : [evdev_device_test],
    env : {'G_SLICE' : ''}, timeout : 120, suite : ['unit', 'evdev'], is_parallel : false)
endif
