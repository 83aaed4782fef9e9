# hapticgen: synthetic scenes with ground truth as WebM files (src/synth).
hapticgen = executable('hapticgen', 'hapticgen.cpp',
  dependencies : [haptic_synth_dep, gst_dep, gstvideo_dep, dependency('gstreamer-app-1.0')],
  install : true)

# hapticplay: the player (scene, law, device, live force in the terminal). It
# reads the force meta of every rendered buffer, and GStreamer's missing-plugin
# messages (pbutils) to say why a file gives no video.
hapticplay = executable('hapticplay', 'hapticplay.cpp',
  dependencies : [gst_dep, hapticmeta_dep, dependency('gstreamer-pbutils-1.0')],
  install : true)
