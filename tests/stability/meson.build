# tests/stability: the catalogue of stiff and extreme cases and bad input,
# one test per case, each named for its case. The cases are grouped in four
# rooms, one executable each (two for the device):
#   video      frame sizes, strides and formats, caps changes, time stamps,
#              seeks and scene content, through the 2DOF chain (video_test.cpp)
#   numbers    velocities from 0 to 1e9 px/s, Δt of 1 ns, extreme fmax and
#              alpha, degenerate POSIT point sets, gimbal lock (numbers_test.cpp)
#   device     the 1 kHz servo against a misbehaving simulated SPIDAR-G, the
#              tension QP at its limits (device_test.cpp); short IN packets
#              over USB (device_usb_test.cpp)
#   bad input  caps that are not video, broken video and model files, bad
#              hapticplay arguments (bad_input_test.cpp)
# meson test -C build --suite stability
stability_gst_deps = [gst_dep, gstvideo_dep, dependency('gstreamer-app-1.0'), gstcheck_dep,
                      hapticmeta_dep, haptic_synth_dep, dependency('gtest', main : false)]

stability_video = executable('stability-video', 'video_test.cpp',
  include_directories : tests_common_inc,
  dependencies : stability_gst_deps)
test('stability-video', stability_video, args : [hapticgen], env : test_env,
  suite : 'stability', timeout : 120, depends : [gsthaptic, hapticgen])

stability_numbers = executable('stability-numbers', 'numbers_test.cpp',
  include_directories : tests_common_inc,
  dependencies : stability_gst_deps + [haptic_features_dep, haptic_motion_dep, haptic_gain_dep,
                                        haptic_pose_dep])
test('stability-numbers', stability_numbers, env : test_env,
  suite : 'stability', timeout : 60, depends : [gsthaptic])

stability_device = executable('stability-device', 'device_test.cpp',
  dependencies : [haptic_spidar_dep, gtest_dep])
test('stability-device', stability_device, env : test_env,
  suite : 'stability', timeout : 60, is_parallel : false)

stability_bad_input = executable('stability-bad-input', 'bad_input_test.cpp',
  include_directories : tests_common_inc,
  dependencies : stability_gst_deps)
test('stability-bad-input', stability_bad_input, args : [hapticgen, hapticplay], env : test_env,
  suite : 'stability', timeout : 120, depends : [gsthaptic, hapticgen, hapticplay])

# Short IN packets need a USB transfer: the libusb transport against a
# umockdev-emulated SH4 amp, under umockdev-wrapper (as tests/unit/spidar).
# GLib's slice allocator as usual (G_SLICE empty) even where tests/run.sh
# --sanitize asks for always-malloc: the emulation is GLib's and our code
# here makes no GLib objects, and a whole ASan stack per slice would slow
# the 1 kHz servo below its rate.
if umockdev_dep.found() and find_program('umockdev-wrapper', required : false).found()
  stability_device_usb = executable('stability-device-usb', 'device_usb_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_spidar_dep, gtest_dep, umockdev_dep])
  test('stability-device-usb', find_program('umockdev-wrapper'), args : [stability_device_usb],
    env : {'G_SLICE' : ''}, suite : 'stability', timeout : 60, is_parallel : false)
endif
