#pragma once

#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_GAIN_CONTROL (gst_gain_control_get_type())
G_DECLARE_FINAL_TYPE(GstGainControl, gst_gain_control, GST, GAIN_CONTROL, GstBaseTransform)

GST_ELEMENT_REGISTER_DECLARE(gaincontrol);

G_END_DECLS
