/* GstHapticSink: the base class of the sinks that render GstHapticForceMeta
 * on a force device, as GstAudioSink is the base of the sinks that write
 * audio to a sound device (gst-libs/gst/audio/gstaudiosink.h).
 *
 * The base owns what every force device shares (gst/libs/gst/haptic/README.md,
 * "Writing a sink for your device"):
 *   - the force meta of each buffer, taken at the buffer's time on the
 *     pipeline clock (sync=true by default): only components marked valid,
 *     anything non-finite as 0;
 *   - the device limits `fmax` (N) and `tau-max` (N·m): a larger force or
 *     torque is scaled down, its direction kept;
 *   - zero force on EOS (with sync, once the last frame has ended), on
 *     pause (PLAYING→PAUSED) and on flush;
 *   - `location`: one CSV row per rendered buffer,
 *     `pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm`, the force after the limits,
 *     pts_ns -1 for a buffer without a PTS;
 *   - the read-only `stats` property and an element message
 *     "<element factory>-stats" every `stats-interval` ms;
 *   - the "haptic-pointer" event upstream once per rendered frame, when the
 *     subclass can read a pointer (`pointer` property);
 *   - one element warning per stream when buffers carry no force meta;
 *   - the allocation query: GstVideoMeta is fine, pixels are never read.
 *
 * A subclass opens its device, hands each target to it, optionally reads
 * its pointer and adds its statistics, and closes it.
 */
#ifndef GST_HAPTIC_SINK_H
#define GST_HAPTIC_SINK_H

#include <gst/base/gstbasesink.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>

G_BEGIN_DECLS

#define GST_TYPE_HAPTIC_SINK (gst_haptic_sink_get_type())
G_DECLARE_DERIVABLE_TYPE(GstHapticSink, gst_haptic_sink, GST, HAPTIC_SINK, GstBaseSink)

/**
 * GstHapticSinkClass:
 * @open: Open the device the subclass's settings name. Called from
 *   GstBaseSink.start (READY→PAUSED), on the application's thread. On
 *   failure post GST_ELEMENT_ERROR with a sentence a user can act on and
 *   return FALSE. Name what was opened with gst_haptic_sink_set_device();
 *   gst_haptic_sink_set_device (sink, NULL) says that nothing was opened on
 *   purpose (a record-only mode): the base then needs `location`, renders to
 *   it only and calls none of the other vfuncs until the next open.
 * @set_target: Hand the device its new target: force in N, torque in N·m,
 *   both within the limits and finite; pts the buffer's PTS or
 *   GST_CLOCK_TIME_NONE. Called from the streaming thread once per rendered
 *   buffer, and with zero force (pause, flush, EOS) from whichever thread
 *   brings that about (then with the base's statistics lock held, so that
 *   close() never runs beside it), so it must be thread-safe and must never
 *   block on the device: hand the target to the device's own thread or queue
 *   and return.
 *   Return GST_FLOW_OK, or post GST_ELEMENT_ERROR and return GST_FLOW_ERROR
 *   when the device has failed (unplugged): the stream then ends with that
 *   error.
 * @get_pointer: Optional. Fill @pointer with the device's grip pose
 *   (position m, orientation, workspace m) and return TRUE, or FALSE when
 *   none is known yet. Streaming thread, once per rendered buffer when the
 *   `pointer` property is TRUE; must not block. The base sets the timestamp.
 * @add_stats: Optional. Add the device's fields to @stats (its structure
 *   already holds the base's). Called with the base's statistics lock held,
 *   from any thread (the `stats` property, the streaming thread's stats
 *   message), only while the device is open: read state, do no device I/O.
 * @close: Stop the device, leave it safe (no force) and release it. Called
 *   from GstBaseSink.stop once after each open() that opened a device.
 *   @final_stats already holds the base's fields: add the device's as they
 *   stand after stopping; the `stats` property shows it until the next
 *   start. Return FALSE with GST_ELEMENT_ERROR posted if closing failed.
 */
struct _GstHapticSinkClass {
  GstBaseSinkClass parent_class;

  gboolean (*open)(GstHapticSink *sink);
  GstFlowReturn (*set_target)(GstHapticSink *sink, const gdouble force_n[3],
                              const gdouble torque_nm[3], GstClockTime pts);
  gboolean (*get_pointer)(GstHapticSink *sink, GstHapticPointer *pointer);
  void (*add_stats)(GstHapticSink *sink, GstStructure *stats);
  gboolean (*close)(GstHapticSink *sink, GstStructure *final_stats);

  /*< private >*/
  gpointer _gst_reserved[GST_PADDING];
};

/* From open(): what the device is, for the "device" field of the stats
 * (e.g. "SPIDAR-G on USB 1-4"); NULL: open() opened no device, on purpose. */
void gst_haptic_sink_set_device(GstHapticSink *sink, const gchar *description);

G_END_DECLS

#endif /* GST_HAPTIC_SINK_H */
