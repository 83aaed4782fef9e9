# libgsthapticmeta-1.0: the metadata API, installed for apps and other plugins.
hapticmeta_headers = files('hapticmeta.h')
hapticmeta_lib = shared_library('gsthapticmeta-' + gst_api_version,
  'hapticmeta.cpp',
  dependencies : [gst_dep, gstvideo_dep],
  version : '0.1.0',
  install : true)
install_headers(hapticmeta_headers, subdir : 'gstreamer-' + gst_api_version / 'gst' / 'haptic')

hapticmeta_dep = declare_dependency(
  link_with : hapticmeta_lib,
  include_directories : include_directories('../..'),
  dependencies : [gst_dep, gstvideo_dep])

pkg = import('pkgconfig')
pkg.generate(hapticmeta_lib,
  name : 'gst-haptic-meta-' + gst_api_version,
  description : 'gst-haptic metadata: feature tracks, motion, force; the haptic-pointer event',
  subdirs : 'gstreamer-' + gst_api_version,
  requires : ['gstreamer-' + gst_api_version, 'gstreamer-video-' + gst_api_version])
