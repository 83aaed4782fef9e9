# src/evdev: Linux input force feedback (joysticks, wheels, gamepads) on the
# evdev API, and the thread that updates one effect at a bounded rate.
haptic_evdev = static_library('hapticevdev',
  files('ff_device.cpp', 'ff_effect.cpp', 'ff_renderer.cpp'),
  include_directories : core_inc,
  dependencies : [threads_dep],
  pic : true)

haptic_evdev_dep = declare_dependency(
  link_with : haptic_evdev,
  include_directories : core_inc,
  dependencies : [threads_dep])
