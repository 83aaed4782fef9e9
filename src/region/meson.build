# hapticregion: where the user points (eq. (8a)/(8b), 3.2.1) and each frame's
# region, one that stays locked on an object among them (5.2).
haptic_region = static_library('hapticregion',
  files('pointer_region.cpp', 'region_selector.cpp'),
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_features_dep],
  pic : true)
haptic_region_dep = declare_dependency(
  link_with : haptic_region,
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_features_dep])
