# hapticmotion: the frame clock (Δt from time stamps) and the region velocity
# of eq. (1)/(9), (2)/(10).
haptic_motion = static_library('hapticmotion',
  files('frame_clock.cpp', 'flow_velocity.cpp'),
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_features_dep],
  pic : true)
haptic_motion_dep = declare_dependency(
  link_with : haptic_motion,
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_features_dep])
