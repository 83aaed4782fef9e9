# src/spidar: SPIDAR-G wire protocol, kinematics, tension distribution,
# transports (libusb, simulated controller) and the 1 kHz servo. No GStreamer.
haptic_spidar_sources = files(
  'frame_preset.cpp',
  'protocol.cpp',
  'kinematics.cpp',
  'tension_distribution.cpp',
  'sim_controller.cpp',
  'servo.cpp',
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
