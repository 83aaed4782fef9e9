# hapticgain: motion to force and torque, the linear and arctan laws
# (thesis 3.1.4, 3.3.3).
haptic_gain = static_library('hapticgain',
  files('gain_law.cpp'),
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_geometry_dep],
  pic : true)
haptic_gain_dep = declare_dependency(
  link_with : haptic_gain,
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_geometry_dep])
