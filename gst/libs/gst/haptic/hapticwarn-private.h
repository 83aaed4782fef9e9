/* Not installed: shared by the library and the plugin of this tree only. */
/* One warning per cause until the stream starts anew: the elements' way of
 * saying "this is wrong with your pipeline or your video" without posting
 * it on every frame. Re-arm on start, flush and caps change (or when the
 * cause goes away, so that it is said again when it comes back). */
#pragma once

#include <gst/gst.h>

class GstHapticWarnOnce {
 public:
  /* TRUE the first time after arm(): post the warning then. */
  bool first() {
    if (said_) return false;
    said_ = true;
    return true;
  }
  void arm() { said_ = false; }
  bool said() const { return said_; }

 private:
  bool said_ = false;
};

/* GST_ELEMENT_WARNING(el, domain, code, text, debug), once per arming of latch. */
#define GST_HAPTIC_WARN_ONCE(latch, el, domain, code, text, debug)           \
  G_STMT_START {                                                             \
    if ((latch).first()) GST_ELEMENT_WARNING(el, domain, code, text, debug); \
  }                                                                          \
  G_STMT_END
