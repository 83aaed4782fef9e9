# tests/unit/spidar: the SPIDAR-G library (no GStreamer).
foreach t : ['protocol', 'kinematics', 'tension_distribution', 'sim_controller', 'device',
             'shaping', 'tick_schedule', 'servo_tick']
  exe = executable('unit-spidar-' + t, t + '_test.cpp',
    dependencies : [haptic_spidar_dep, gtest_dep])
  test('unit-spidar-' + t, exe, env : test_env, timeout : 60, suite : ['unit', 'spidar'])
endforeach

# Real-time tests of the servo against the simulated controller.
test('unit-spidar-servo',
  executable('unit-spidar-servo', 'servo_test.cpp', dependencies : [haptic_spidar_dep, gtest_dep]),
  env : test_env, timeout : 120, suite : ['unit', 'spidar'], is_parallel : false)

# The libusb transport against a umockdev-emulated SH4 amp, run under
# umockdev-wrapper (it preloads the library that redirects /sys and /dev).
umockdev_wrapper = find_program('umockdev-wrapper', required : false)
if umockdev_dep.found() and umockdev_wrapper.found()
  spidar_usb_test = executable('unit-spidar-usb_transport', 'usb_transport_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_spidar_dep, gtest_dep, umockdev_dep])
  # G_SLICE empty: see tests/stability/meson.build, stability-device-usb.
  test('unit-spidar-usb_transport', umockdev_wrapper, args : [spidar_usb_test],
    env : {'G_SLICE' : ''}, timeout : 120, suite : ['unit', 'spidar'], is_parallel : false)
endif
