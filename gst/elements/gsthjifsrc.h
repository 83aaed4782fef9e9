/* hjifsrc: plays an MPEG-I Haptics track (.hjif or .hmpg) as a haptic
 * stream of buffers carrying GstHapticForceMeta (src/hjif/README.md). */
#pragma once

#include <gst/base/gstbasesrc.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_HJIF_SRC (gst_hjif_src_get_type())
G_DECLARE_FINAL_TYPE(GstHjifSrc, gst_hjif_src, GST, HJIF_SRC, GstBaseSrc)

GST_ELEMENT_REGISTER_DECLARE(hjifsrc);

G_END_DECLS
