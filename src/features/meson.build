# hapticfeatures: Shi-Tomasi corners on kept buffers and the pyramidal
# Lucas-Kanade tracker (thesis 3.1.1, 3.1.2).
haptic_features = static_library('hapticfeatures',
  files('shi_tomasi.cpp', 'feature_tracker.cpp', 'luma.cpp', 'lk_pyramid.cpp'),
  include_directories : core_inc,
  dependencies : [opencv_dep],
  pic : true)
haptic_features_dep = declare_dependency(
  link_with : haptic_features,
  include_directories : core_inc,
  dependencies : [opencv_dep])
