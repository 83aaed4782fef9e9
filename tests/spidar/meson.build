# tests/spidar: SPIDAR-G library tests (no GStreamer).
spidar_unit_tests = {
  'protocol' : 'test_protocol.cpp',
  'kinematics' : 'test_kinematics.cpp',
  'tension' : 'test_tension_distribution.cpp',
  'sim' : 'test_sim_controller.cpp',
  'device' : 'test_device.cpp',
}
foreach name, src : spidar_unit_tests
  exe = executable('test-spidar-' + name, src,
    dependencies : [haptic_spidar_dep, gtest_dep])
  test('spidar-' + name, exe, env : test_env, timeout : 60, suite : 'spidar')
endforeach

# Real-time tests of the servo against the simulated controller.
test('spidar-servo',
  executable('test-spidar-servo', 'test_servo.cpp', dependencies : [haptic_spidar_dep, gtest_dep]),
  env : test_env, timeout : 120, suite : 'spidar', is_parallel : false)

# The libusb transport against a umockdev-emulated SH4 amp, run under
# umockdev-wrapper (it preloads the library that redirects /sys and /dev).
umockdev_wrapper = find_program('umockdev-wrapper', required : false)
if umockdev_dep.found() and umockdev_wrapper.found()
  spidar_usb_test = executable('test-spidar-usb', 'test_usb_transport.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_spidar_dep, gtest_dep, umockdev_dep])
  test('spidar-usb', umockdev_wrapper, args : [spidar_usb_test],
    env : test_env, timeout : 120, suite : 'spidar', is_parallel : false)
endif
