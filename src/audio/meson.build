# src/audio: force to a carrier's envelope, for actuators driven by audio.
haptic_audio = static_library('hapticaudio',
  files('carrier.cpp'),
  include_directories : core_inc,
  pic : true)

haptic_audio_dep = declare_dependency(
  link_with : haptic_audio,
  include_directories : core_inc)
