#pragma once

#include <gst/base/gstbasesink.h>

G_BEGIN_DECLS

#define GST_TYPE_SPIDAR_SINK (gst_spidar_sink_get_type())
G_DECLARE_FINAL_TYPE(GstSpidarSink, gst_spidar_sink, GST, SPIDAR_SINK, GstBaseSink)

typedef enum {
  GST_SPIDAR_DEVICE_SIM = 0,    /* simulated SPIDAR-G */
  GST_SPIDAR_DEVICE_RECORD = 1, /* no device: write the forces to location */
} GstSpidarDevice;

GST_ELEMENT_REGISTER_DECLARE(spidarsink);

G_END_DECLS
