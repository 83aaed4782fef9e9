/* hjifsink: writes the force (and torque) of a stream as an MPEG-I Haptics
 * track, .hjif or .hmpg by the extension of `location` (src/hjif/README.md). */
#pragma once

#include <gst/haptic/gsthapticsink.h>

G_BEGIN_DECLS

#define GST_TYPE_HJIF_SINK (gst_hjif_sink_get_type())
G_DECLARE_FINAL_TYPE(GstHjifSink, gst_hjif_sink, GST, HJIF_SINK, GstHapticSink)

GST_ELEMENT_REGISTER_DECLARE(hjifsink);

G_END_DECLS
