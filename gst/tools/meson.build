# hapticgen: synthetic scenes with ground truth as WebM files (src/synth).
hapticgen = executable('hapticgen', 'hapticgen.cpp',
  dependencies : [haptic_synth_dep, gst_dep, gstvideo_dep, dependency('gstreamer-app-1.0')],
  install : true)

# hapticplay: the player (scene, law, device, live force in the terminal).
hapticplay = executable('hapticplay', 'hapticplay.cpp',
  dependencies : [gst_dep],
  install : true)
