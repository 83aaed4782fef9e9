#pragma once

#include <gst/haptic/gsthapticsink.h>

G_BEGIN_DECLS

#define GST_TYPE_SPIDAR_SINK (gst_spidar_sink_get_type())
G_DECLARE_FINAL_TYPE(GstSpidarSink, gst_spidar_sink, GST, SPIDAR_SINK, GstHapticSink)

typedef enum {
  GST_SPIDAR_DEVICE_AUTO = 0,   /* USB when a SPIDAR-G is attached, else the simulated one */
  GST_SPIDAR_DEVICE_USB = 1,    /* a SPIDAR-G on USB, or an error */
  GST_SPIDAR_DEVICE_SIM = 2,    /* the simulated SPIDAR-G (same wire protocol) */
  GST_SPIDAR_DEVICE_RECORD = 3, /* no device: the forces go to location only */
} GstSpidarDevice;

typedef enum {
  GST_SPIDAR_FRAME_G6X3 = 0,
  GST_SPIDAR_FRAME_X5 = 1,
  GST_SPIDAR_FRAME_X4 = 2,
} GstSpidarFrame;

GST_ELEMENT_REGISTER_DECLARE(spidarsink);

G_END_DECLS
