# tests/unit/hjif: MPEG-I Haptics tracks (src/hjif), no GStreamer.
foreach t : ['hjif']
  exe = executable('unit-hjif-' + t, t + '_test.cpp',
    include_directories : tests_common_inc,
    dependencies : [haptic_hjif_dep, gtest_dep])
  test('unit-hjif-' + t, exe, env : test_env, suite : ['unit', 'hjif'], timeout : 120)
endforeach

# Our files through the MPEG reference software's Encoder/Decoder, when
# HJIF_REFERENCE_DIR names a build of it (exit 77, skipped, otherwise).
exe = executable('unit-hjif-reference', 'reference_test.cpp', dependencies : [haptic_hjif_dep])
test('unit-hjif-reference', exe, env : test_env, suite : ['unit', 'hjif'], timeout : 300)
