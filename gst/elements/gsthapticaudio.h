#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_HAPTIC_AUDIO (gst_haptic_audio_get_type())
G_DECLARE_FINAL_TYPE(GstHapticAudio, gst_haptic_audio, GST, HAPTIC_AUDIO, GstElement)

GST_ELEMENT_REGISTER_DECLARE(hapticaudio);

G_END_DECLS
