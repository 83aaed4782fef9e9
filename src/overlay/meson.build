# hapticoverlay: tracks, region and force drawn on a frame in place, for the
# hapticoverlay element. Plain C++ on OpenCV, no GStreamer.
haptic_overlay = static_library('hapticoverlay',
  files('haptic_overlay.cpp'),
  include_directories : core_inc,
  dependencies : [opencv_dep],
  pic : true)

haptic_overlay_dep = declare_dependency(
  link_with : haptic_overlay,
  include_directories : core_inc,
  dependencies : [opencv_dep])
