subdir('libs/gst/haptic')
subdir('elements')
subdir('tools')
