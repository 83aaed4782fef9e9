#pragma once

#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_FLOW_VELOCITY (gst_flow_velocity_get_type())
G_DECLARE_FINAL_TYPE(GstFlowVelocity, gst_flow_velocity, GST, FLOW_VELOCITY, GstBaseTransform)

typedef enum {
  GST_FLOW_VELOCITY_MEAN = 0,
  GST_FLOW_VELOCITY_MEDIAN = 1,
  GST_FLOW_VELOCITY_ROBUST = 2,
} GstFlowVelocityEstimator;

GST_ELEMENT_REGISTER_DECLARE(flowvelocity);

G_END_DECLS
