# hapticgeometry: rotations (exp/log, nearest rotation, quaternion), the small
# vector facts (finite, clamp by norm) every stage shares, small SPD solves.
haptic_geometry = static_library('hapticgeometry',
  files('rotation.cpp', 'vec.cpp'),
  include_directories : core_inc,
  dependencies : [opencv_dep],
  pic : true)
haptic_geometry_dep = declare_dependency(
  link_with : haptic_geometry,
  include_directories : core_inc,
  dependencies : [opencv_dep])
