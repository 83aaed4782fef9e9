# hapticgeometry: rotations (log/exp, nearest rotation, quaternion) and the
# small vector helpers pose and spidar share; small SPD solves.
haptic_geometry_dep = declare_dependency(
  include_directories : core_inc,
  dependencies : [opencv_dep])
