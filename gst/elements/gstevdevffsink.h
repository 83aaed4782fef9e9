#pragma once

#include <gst/haptic/gsthapticsink.h>

G_BEGIN_DECLS

#define GST_TYPE_EVDEV_FF_SINK (gst_evdev_ff_sink_get_type())
G_DECLARE_FINAL_TYPE(GstEvdevFfSink, gst_evdev_ff_sink, GST, EVDEV_FF_SINK, GstHapticSink)

typedef enum {
  GST_EVDEV_FF_MODE_AUTO = 0,     /* constant when the device has FF_CONSTANT, else rumble */
  GST_EVDEV_FF_MODE_CONSTANT = 1, /* the 2D force: one FF_CONSTANT, direction and level */
  GST_EVDEV_FF_MODE_RUMBLE = 2,   /* |F| on the strong motor, its fast changes on the weak */
  GST_EVDEV_FF_MODE_WHEEL = 3,    /* fx on the wheel's axis */
} GstEvdevFfMode;

GST_ELEMENT_REGISTER_DECLARE(evdevffsink);

G_END_DECLS
