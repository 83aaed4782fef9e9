# src/spidar: SPIDAR-G wire protocol, kinematics, tension distribution,
# transports (libusb, simulated controller) and the 1 kHz servo. No GStreamer.
haptic_spidar_sources = files(
  'frame_preset.cpp',
  'protocol.cpp',
  'kinematics.cpp',
  'tension_distribution.cpp',
  'sim_controller.cpp',
  'shaping.cpp',
  'tick_schedule.cpp',
  'servo_tick.cpp',
  'servo.cpp',
  'usb_transport.cpp',
  'device.cpp',
)

haptic_spidar = static_library('hapticspidar',
  haptic_spidar_sources,
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_geometry_dep, libusb_dep, threads_dep],
  pic : true)

haptic_spidar_dep = declare_dependency(
  link_with : haptic_spidar,
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_geometry_dep, libusb_dep, threads_dep])

# The udev rule that lets the desktop user (uaccess) or the plugdev group open
# the controller without root. udev reads /etc/udev/rules.d and
# <udevdir>/rules.d only: a rule under /usr/local is inert, so say so.
spidar_udev_rules_dir = get_option('udev-rules-dir')
if spidar_udev_rules_dir == ''
  spidar_udev_pc = dependency('udev', required : false)
  if spidar_udev_pc.found()
    spidar_udev_rules_dir = spidar_udev_pc.get_variable(pkgconfig : 'udevdir') / 'rules.d'
  else
    spidar_udev_rules_dir = get_option('prefix') / 'lib' / 'udev' / 'rules.d'
  endif
endif
if not spidar_udev_rules_dir.startswith('/etc/') and not spidar_udev_rules_dir.startswith('/usr/lib/') and not spidar_udev_rules_dir.startswith('/lib/')
  message('70-spidar.rules goes to ' + spidar_udev_rules_dir + ', which udev does not read: ' +
          'copy it to /etc/udev/rules.d (or configure -Dudev-rules-dir=/etc/udev/rules.d)')
endif
spidar_udev_rule = files('70-spidar.rules')
install_data(spidar_udev_rule, install_dir : spidar_udev_rules_dir)
