#!/usr/bin/env bash
# Builds two small C programs against build/meson-uninstalled/*.pc only, the
# way an app or a third-party plugin would against the installed library:
# one reads a force meta back from a buffer, one subclasses GstHapticSink.
# Usage: pkgconfig_test.sh BUILD_ROOT
set -euo pipefail
build=${1:?build root}
export PKG_CONFIG_PATH="$build/meson-uninstalled"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cflags=$(pkg-config --cflags gst-haptic-meta-1.0)
libs=$(pkg-config --libs gst-haptic-meta-1.0)
libdir=$(pkg-config --variable=libdir gst-haptic-meta-1.0)

cat >"$tmp/meta.c" <<'C'
#include <gst/haptic/hapticmeta.h>
#include <stdio.h>

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  GstBuffer *b = gst_buffer_new();
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(b);
  f->force[1] = 1.5;
  f->valid = GST_HAPTIC_DOF_Y;
  const GstHapticForceMeta *r = gst_buffer_get_haptic_force_meta(b);
  const int ok = r && r->force[1] == 1.5 && r->valid == GST_HAPTIC_DOF_Y;
  printf("force meta read back: %s\n", ok ? "yes" : "no");
  gst_buffer_unref(b);
  return ok ? 0 : 1;
}
C

cat >"$tmp/sink.c" <<'C'
#include <gst/haptic/gsthapticsink.h>
#include <stdio.h>

#define GST_TYPE_NULL_FORCE_SINK (gst_null_force_sink_get_type())
G_DECLARE_FINAL_TYPE(GstNullForceSink, gst_null_force_sink, GST, NULL_FORCE_SINK, GstHapticSink)
struct _GstNullForceSink {
  GstHapticSink parent;
};
G_DEFINE_TYPE(GstNullForceSink, gst_null_force_sink, GST_TYPE_HAPTIC_SINK)

static gboolean null_open(GstHapticSink *sink) {
  gst_haptic_sink_set_device(sink, "nothing");
  return TRUE;
}
static GstFlowReturn null_set_target(GstHapticSink *sink, const gdouble f[3], const gdouble t[3],
                                     GstClockTime pts) {
  (void)sink, (void)f, (void)t, (void)pts;
  return GST_FLOW_OK;
}
static gboolean null_close(GstHapticSink *sink, GstStructure *final_stats) {
  (void)sink, (void)final_stats;
  return TRUE;
}
static void gst_null_force_sink_class_init(GstNullForceSinkClass *klass) {
  GST_HAPTIC_SINK_CLASS(klass)->open = null_open;
  GST_HAPTIC_SINK_CLASS(klass)->set_target = null_set_target;
  GST_HAPTIC_SINK_CLASS(klass)->close = null_close;
}
static void gst_null_force_sink_init(GstNullForceSink *self) { (void)self; }

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  GObject *sink = g_object_new(GST_TYPE_NULL_FORCE_SINK, NULL);
  double fmax = 0;
  g_object_get(sink, "fmax", &fmax, NULL);
  const int ok = GST_IS_BASE_SINK(sink) && fmax > 0;
  printf("GstHapticSink subclass: %s (fmax %g N)\n", ok ? "yes" : "no", fmax);
  gst_object_unref(sink);
  return ok ? 0 : 1;
}
C

for prog in meta sink; do
  # shellcheck disable=SC2086  # the flags are words
  cc -std=c11 -Wall -Wextra -Werror -o "$tmp/$prog" "$tmp/$prog.c" $cflags $libs \
    -Wl,-rpath,"$libdir"
  "$tmp/$prog"
done
