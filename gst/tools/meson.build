# hapticgen: synthetic scenes with ground truth as WebM files (src/synth).
hapticgen = executable('hapticgen', 'hapticgen.cpp',
  dependencies : [haptic_synth_dep, gst_dep, gstvideo_dep, dependency('gstreamer-app-1.0')],
  install : true)
