# tests/gst: the elements under GstHarness and the metadata API.
gstapp_dep = dependency('gstreamer-app-1.0')
foreach t : ['elements', 'meta', 'spidarsink', 'active', 'overlay']
  exe = executable('gst-' + t, t + '_test.cpp',
    dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, hapticmeta_dep,
                    haptic_synth_dep, gtest_dep])
  test('gst-' + t, exe, env : test_env, suite : 'gst', timeout : 180,
    depends : gsthaptic)
endforeach
