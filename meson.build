project('gst-haptic', 'cpp',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0.0',
  default_options : [
    'cpp_std=c++17',
    'warning_level=2',
    'werror=true',
    'buildtype=debugoptimized',
  ])

gst_api_version = '1.0'
cxx = meson.get_compiler('cpp')

# opencv4.pc comes only with libopencv-dev, which pulls in every module (VTK,
# Qt...); the modules we use are enough, found by library name.
opencv_dep = dependency('opencv4', version : '>= 4.5', required : false)
if not opencv_dep.found()
  opencv_libs = []
  foreach m : ['core', 'imgproc', 'video', 'calib3d', 'features2d', 'flann']
    opencv_libs += cxx.find_library('opencv_' + m)
  endforeach
  if not cxx.has_header('opencv2/core.hpp', args : ['-I/usr/include/opencv4'])
    error('OpenCV 4 headers not found: install libopencv-video-dev and libopencv-calib3d-dev')
  endif
  opencv_dep = declare_dependency(dependencies : opencv_libs,
    compile_args : ['-isystem', '/usr/include/opencv4'])
endif
libusb_dep = dependency('libusb-1.0', version : '>= 1.0.22')
threads_dep = dependency('threads')
# The model file reader (src/pose/model_file.cpp): JSON, and YAML through
# libyaml's event parser; both terminate on any input.
nlohmann_json_dep = dependency('nlohmann_json', version : '>= 3.11')
yaml_dep = dependency('yaml-0.1', version : '>= 0.2')
gst_dep = dependency('gstreamer-1.0', version : '>= 1.22')
gstbase_dep = dependency('gstreamer-base-1.0', version : '>= 1.22')
gstvideo_dep = dependency('gstreamer-video-1.0', version : '>= 1.22')
gstaudio_dep = dependency('gstreamer-audio-1.0', version : '>= 1.22')
gstcheck_dep = dependency('gstreamer-check-1.0', version : '>= 1.22', required : get_option('tests'))
gtest_dep = dependency('gtest', main : true, required : get_option('tests'))
umockdev_dep = dependency('umockdev-1.0', required : false)

plugins_install_dir = get_option('libdir') / 'gstreamer-1.0'

subdir('src')
subdir('gst')
if get_option('tests').allowed()
  subdir('tests')
endif
