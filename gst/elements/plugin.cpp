/* gst-haptic: feel the motion in a video on a force-feedback device. */
#include <gst/gst.h>

#include "gstfeaturetrack.h"
#include "gstflowvelocity.h"
#include "gstgaincontrol.h"
#include "gsthapticoverlay.h"
#include "gstpositpose.h"
#include "gstspidarsink.h"
#include "gstevdevffsink.h"
#include "gsthapticaudio.h"
#include "gsthjifsink.h"
#include "gsthjifsrc.h"

static gboolean plugin_init(GstPlugin *plugin) {
  gboolean ok = FALSE;
  ok |= GST_ELEMENT_REGISTER(featuretrack, plugin);
  ok |= GST_ELEMENT_REGISTER(flowvelocity, plugin);
  ok |= GST_ELEMENT_REGISTER(gaincontrol, plugin);
  ok |= GST_ELEMENT_REGISTER(hapticoverlay, plugin);
  ok |= GST_ELEMENT_REGISTER(spidarsink, plugin);
  ok |= GST_ELEMENT_REGISTER(positpose, plugin);
  ok |= GST_ELEMENT_REGISTER(evdevffsink, plugin);
  ok |= GST_ELEMENT_REGISTER(hapticaudio, plugin);
  ok |= GST_ELEMENT_REGISTER(hjifsink, plugin);
  ok |= GST_ELEMENT_REGISTER(hjifsrc, plugin);
  return ok;
}

#define PACKAGE "gst-haptic"
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, haptic,
                  "Haptic rendering of the motion in video: featuretrack, flowvelocity, "
                  "posit-pose, gaincontrol, hapticoverlay, spidarsink",
                  plugin_init, "0.1.0", "LGPL", "gst-haptic", "https://github.com/gst-haptic")
