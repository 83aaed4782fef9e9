# haptichjif: MPEG-I Haptics (ISO/IEC 23090-31) experiences for force
# tracks, .hjif (JSON, nlohmann/json) and .hmpg (packetised binary).
# Plain C++, no GStreamer, no OpenCV. src/hjif/README.md.
haptic_hjif = static_library('haptichjif',
  files('hjif.cpp', 'hjif_json.cpp', 'hmpg.cpp'),
  include_directories : core_inc,
  dependencies : [nlohmann_json_dep],
  pic : true)

haptic_hjif_dep = declare_dependency(
  link_with : haptic_hjif,
  include_directories : core_inc)
