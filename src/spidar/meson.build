# src/spidar: SPIDAR-G wire protocol, kinematics, tension distribution,
# transports (libusb, simulated controller) and the 1 kHz servo. No GStreamer.
haptic_spidar_sources = files(
  'frame_preset.cpp',
  'protocol.cpp',
  'kinematics.cpp',
  'tension_distribution.cpp',
  'sim_controller.cpp',
  'servo.cpp',
  'usb_transport.cpp',
  'device.cpp',
)

haptic_spidar = static_library('hapticspidar',
  haptic_spidar_sources,
  include_directories : core_inc,
  dependencies : [opencv_dep, libusb_dep, threads_dep],
  pic : true)

haptic_spidar_dep = declare_dependency(
  link_with : haptic_spidar,
  include_directories : core_inc,
  dependencies : [opencv_dep, libusb_dep, threads_dep])

# The udev rule that lets the desktop user (uaccess) or the plugdev group open
# the controller without root.
spidar_udev_rules_dir = get_option('udev-rules-dir')
if spidar_udev_rules_dir == ''
  spidar_udev_rules_dir = get_option('prefix') / 'lib' / 'udev' / 'rules.d'
endif
spidar_udev_rule = files('70-spidar.rules')
install_data(spidar_udev_rule, install_dir : spidar_udev_rules_dir)
