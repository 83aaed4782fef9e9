# tests/unit/audio: the carrier synthesis (no GStreamer).
test('unit-audio-carrier',
  executable('unit-audio-carrier', 'carrier_test.cpp',
    dependencies : [haptic_audio_dep, gtest_dep]),
  env : test_env, timeout : 60, suite : ['unit', 'audio'])
