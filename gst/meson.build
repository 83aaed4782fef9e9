subdir('libs/gst/haptic')
subdir('elements')
if import('fs').exists('tools/meson.build')
  subdir('tools')
endif
