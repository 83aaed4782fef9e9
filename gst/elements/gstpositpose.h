#pragma once

#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_POSIT_POSE (gst_posit_pose_get_type())
G_DECLARE_FINAL_TYPE(GstPositPose, gst_posit_pose, GST, POSIT_POSE, GstBaseTransform)

typedef enum {
  GST_POSIT_POSE_METHOD_POSIT = 0,
  GST_POSIT_POSE_METHOD_EPNP = 1,
  GST_POSIT_POSE_METHOD_SQPNP = 2,
  GST_POSIT_POSE_METHOD_ITERATIVE = 3,
  GST_POSIT_POSE_METHOD_IPPE = 4,
} GstPositPoseMethod;

typedef enum {
  GST_POSIT_POSE_ANGULAR_RELATIVE = 0,
  GST_POSIT_POSE_ANGULAR_EULER = 1,
} GstPositPoseAngularVelocity;

GST_ELEMENT_REGISTER_DECLARE(positpose);

G_END_DECLS
