# libgsthapticmeta-1.0: the metadata API and the GstHapticSink base class,
# installed for apps and other plugins (README.md beside this file).
hapticmeta_headers = files('hapticmeta.h', 'gsthapticsink.h')
# gst/libs, so that <gst/haptic/...> resolves here; the uninstalled .pc takes
# its Cflags from these include directories.
hapticmeta_inc = include_directories('../..')
hapticmeta_lib = shared_library('gsthapticmeta-' + gst_api_version,
  'hapticmeta.cpp',
  'gsthapticsink.cpp',
  include_directories : hapticmeta_inc,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep],
  version : '0.1.0',
  install : true)
install_headers(hapticmeta_headers, subdir : 'gstreamer-' + gst_api_version / 'gst' / 'haptic')

hapticmeta_dep = declare_dependency(
  link_with : hapticmeta_lib,
  include_directories : hapticmeta_inc,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep])

pkg = import('pkgconfig')
pkg.generate(hapticmeta_lib,
  name : 'gst-haptic-meta-' + gst_api_version,
  description : 'gst-haptic metadata (feature tracks, motion, pose, force), the haptic-pointer ' +
    'event and the GstHapticSink base class',
  subdirs : 'gstreamer-' + gst_api_version,
  requires : ['gstreamer-' + gst_api_version, 'gstreamer-base-' + gst_api_version,
              'gstreamer-video-' + gst_api_version])
