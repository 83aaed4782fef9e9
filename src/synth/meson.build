# hapticsynth: synthetic scenes with exact ground truth (tests, demo, benchmarks).
# Plain C++ on OpenCV, no GStreamer.
haptic_synth = static_library('hapticsynth',
  files(
    'texture.cpp',
    'scene.cpp',
    'cube.cpp',
    'truth_csv.cpp',
    'textured_box.cpp',
    'texture_warp.cpp',
  ),
  include_directories : core_inc,
  dependencies : [opencv_dep],
  pic : true)

haptic_synth_dep = declare_dependency(
  link_with : haptic_synth,
  include_directories : core_inc,
  dependencies : [opencv_dep])
