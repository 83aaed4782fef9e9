# libgsthaptic.so: the elements, thin wrappers over src/.
gsthaptic = shared_module('gsthaptic',
  'plugin.cpp',
  'gstfeaturetrack.cpp',
  'gstflowvelocity.cpp',
  'gstgaincontrol.cpp',
  'gsthapticoverlay.cpp',
  'gstspidarsink.cpp',
  'gstpositpose.cpp',
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, hapticmeta_dep, haptic_features_dep,
                  haptic_motion_dep, haptic_region_dep, haptic_gain_dep, haptic_spidar_dep,
                  haptic_pose_dep, haptic_overlay_dep],
  install : true,
  install_dir : plugins_install_dir)
