# src/: the thesis's stages as a plain C++ library on OpenCV and libusb.
# No GStreamer here; gst/ wraps it. Three static libraries so that each
# stage builds and tests on its own:
#   hapticcore   features, velocity, gain laws (thesis 3.1, 3.2)
#   hapticspidar SPIDAR-G protocol, kinematics, tension distribution, servo
#   hapticsynth  synthetic scenes with ground truth (tests, demo, benchmarks)
core_inc = include_directories('.')

haptic_core = static_library('hapticcore',
  files(
    'frame_interval.cpp',
    'gain_law.cpp',
    'flow_velocity.cpp',
    'shi_tomasi.cpp',
    'feature_tracker.cpp',
    'pointer_region.cpp',
  ),
  include_directories : core_inc,
  dependencies : [opencv_dep],
  pic : true)

haptic_core_dep = declare_dependency(
  link_with : haptic_core,
  include_directories : core_inc,
  dependencies : [opencv_dep])

subdir('spidar')   # defines haptic_spidar_dep
subdir('synth')    # defines haptic_synth_dep
subdir('pose')    # defines haptic_pose_dep
subdir('overlay')  # defines haptic_overlay_dep
