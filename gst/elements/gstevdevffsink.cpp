/**
 * SECTION:element-evdevffsink
 * @title: evdevffsink
 *
 * Renders the #GstHapticForceMeta of each video buffer on a force-feedback
 * joystick, wheel or gamepad through the Linux input API
 * (/dev/input/eventN). A #GstHapticSink: the base takes the force at the
 * buffer's time, applies fmax, zeroes on EOS, pause and flush, records to
 * `location` and posts the stats (gst/libs/gst/haptic/README.md); this
 * element opens the event node and drives one effect on it.
 *
 * mode=constant sends the force's x and y (device frame x right, y up) as
 * one FF_CONSTANT effect whose direction and level follow it; mode=wheel
 * sends fx on the wheel's axis; mode=rumble puts |F| on the strong motor
 * and its fast changes on the weak one; mode=auto picks constant when the
 * device has FF_CONSTANT, else rumble. The level is |F| / fmax (fmax of the
 * base, N). The direction convention is the kernel's
 * (Documentation/input/ff.rst), src/evdev/README.md.
 *
 * The effect is uploaded once and then updated in place by its id, by a
 * worker thread of its own (src/evdev/ff_renderer.h): at most `update-rate`
 * times a second, only when the level changed by more than `level-step`,
 * and stopped at once when the force goes to zero. Streaming hands the
 * force over under a brief lock and never waits on the device. Autocentre
 * is off while the sink runs; on stop the effect is stopped and erased and
 * gain and autocentre are put back. An unplugged device ends the stream
 * with an element error.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=300 ! featuretrack \
 *     ! flowvelocity ! gaincontrol ! evdevffsink device=/dev/input/event5
 * ]|
 */
#include "gstevdevffsink.h"

#include <cerrno>
#include <memory>
#include <mutex>
#include <string>

#include "evdev/ff_device.h"
#include "evdev/ff_renderer.h"

GST_DEBUG_CATEGORY_STATIC(gst_evdev_ff_sink_debug);
#define GST_CAT_DEFAULT gst_evdev_ff_sink_debug

namespace evdev = haptic::evdev;

enum {
  PROP_0,
  PROP_DEVICE,
  PROP_DEVICE_NAME,
  PROP_MODE,
  PROP_GAIN,
  PROP_UPDATE_RATE,
  PROP_LEVEL_STEP,
};

constexpr const char *kDefaultDevice = "auto";

/* Settings, under the object lock. */
struct EvdevSettings {
  std::string device = kDefaultDevice;
  std::string device_name;
  GstEvdevFfMode mode = GST_EVDEV_FF_MODE_AUTO;
  double gain = evdev::FfRendererConfig{}.gain;
  double update_rate_hz = evdev::FfRendererConfig{}.update_rate_hz;
  int level_step = evdev::FfRendererConfig{}.level_step;
};

struct _GstEvdevFfSink {
  GstHapticSink parent;
  EvdevSettings *settings;
  /* The renderer from open() to close(); `renderer_lock` guards the pointer
   * against set_property (the base keeps set_target inside open..close). */
  std::unique_ptr<evdev::FfRenderer> *renderer;
  std::mutex *renderer_lock;
  evdev::FfMode mode_used;
};

G_DEFINE_TYPE(GstEvdevFfSink, gst_evdev_ff_sink, GST_TYPE_HAPTIC_SINK)
GST_ELEMENT_REGISTER_DEFINE(evdevffsink, "evdevffsink", GST_RANK_NONE, GST_TYPE_EVDEV_FF_SINK)

static GType gst_evdev_ff_mode_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_EVDEV_FF_MODE_AUTO, "constant when the device has FF_CONSTANT, else rumble", "auto"},
      {GST_EVDEV_FF_MODE_CONSTANT, "The 2D force as one FF_CONSTANT (direction and level)",
       "constant"},
      {GST_EVDEV_FF_MODE_RUMBLE, "|F| on the strong motor, its fast changes on the weak one",
       "rumble"},
      {GST_EVDEV_FF_MODE_WHEEL, "fx on the wheel's axis (FF_CONSTANT)", "wheel"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstEvdevFfMode", values));
  return id;
}

static const char *mode_name(evdev::FfMode m) {
  switch (m) {
    case evdev::FfMode::kRumble:
      return "rumble";
    case evdev::FfMode::kWheel:
      return "wheel";
    case evdev::FfMode::kConstant:
      break;
  }
  return "constant";
}

static void gst_evdev_ff_sink_set_property(GObject *object, guint prop_id, const GValue *value,
                                           GParamSpec *pspec) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(object);
  GST_OBJECT_LOCK(self);
  EvdevSettings &s = *self->settings;
  switch (prop_id) {
    case PROP_DEVICE: {
      const gchar *v = g_value_get_string(value);
      s.device = v && *v ? v : kDefaultDevice;
      break;
    }
    case PROP_DEVICE_NAME: {
      const gchar *v = g_value_get_string(value);
      s.device_name = v ? v : "";
      break;
    }
    case PROP_MODE:
      s.mode = static_cast<GstEvdevFfMode>(g_value_get_enum(value));
      break;
    case PROP_GAIN:
      s.gain = g_value_get_double(value);
      break;
    case PROP_UPDATE_RATE:
      s.update_rate_hz = g_value_get_double(value);
      break;
    case PROP_LEVEL_STEP:
      s.level_step = g_value_get_int(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  const EvdevSettings now = s;
  GST_OBJECT_UNLOCK(self);
  /* The ones changeable in PLAYING go to the running renderer (no I/O here:
   * the worker applies them). */
  std::lock_guard<std::mutex> lock(*self->renderer_lock);
  if (evdev::FfRenderer *r = self->renderer->get()) {
    if (prop_id == PROP_GAIN) r->set_gain(now.gain);
    if (prop_id == PROP_UPDATE_RATE) r->set_update_rate(now.update_rate_hz);
    if (prop_id == PROP_LEVEL_STEP) r->set_level_step(now.level_step);
  }
}

static void gst_evdev_ff_sink_get_property(GObject *object, guint prop_id, GValue *value,
                                           GParamSpec *pspec) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(object);
  GST_OBJECT_LOCK(self);
  const EvdevSettings &s = *self->settings;
  switch (prop_id) {
    case PROP_DEVICE:
      g_value_set_string(value, s.device.c_str());
      break;
    case PROP_DEVICE_NAME:
      g_value_set_string(value, s.device_name.empty() ? nullptr : s.device_name.c_str());
      break;
    case PROP_MODE:
      g_value_set_enum(value, s.mode);
      break;
    case PROP_GAIN:
      g_value_set_double(value, s.gain);
      break;
    case PROP_UPDATE_RATE:
      g_value_set_double(value, s.update_rate_hz);
      break;
    case PROP_LEVEL_STEP:
      g_value_set_int(value, s.level_step);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

/* GstHapticSink.open: find or open the node, pick the mode, start the
 * renderer (gain set, autocentre off). */
static gboolean gst_evdev_ff_sink_open(GstHapticSink *sink) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(sink);
  GST_OBJECT_LOCK(self);
  const EvdevSettings s = *self->settings;
  GST_OBJECT_UNLOCK(self);
  double fmax_n = 1;
  g_object_get(self, "fmax", &fmax_n, nullptr);

  evdev::FfError error;
  std::string path = s.device;
  if (path == "auto") {
    path = evdev::find_ff_device(s.device_name, &error);
    if (path.empty()) {
      GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("%s", error.message.c_str()),
                        ("device=auto, device-name='%s'", s.device_name.c_str()));
      return FALSE;
    }
  }
  std::unique_ptr<evdev::FfDevice> dev = evdev::FfDevice::open(path, &error);
  if (!dev) {
    if (error.err == EACCES || error.err == EPERM)
      GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ_WRITE, ("%s", error.message.c_str()),
                        ("open(%s): %s", path.c_str(), g_strerror(error.err)));
    else
      GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ_WRITE, ("%s", error.message.c_str()),
                        ("device=%s", path.c_str()));
    return FALSE;
  }
  const evdev::FfCapabilities caps = dev->caps();
  evdev::FfRendererConfig cfg;
  switch (s.mode) {
    case GST_EVDEV_FF_MODE_AUTO:
      cfg.mode = caps.constant ? evdev::FfMode::kConstant : evdev::FfMode::kRumble;
      break;
    case GST_EVDEV_FF_MODE_CONSTANT:
      cfg.mode = evdev::FfMode::kConstant;
      break;
    case GST_EVDEV_FF_MODE_WHEEL:
      cfg.mode = evdev::FfMode::kWheel;
      break;
    case GST_EVDEV_FF_MODE_RUMBLE:
      cfg.mode = evdev::FfMode::kRumble;
      break;
  }
  const bool wants_constant = cfg.mode != evdev::FfMode::kRumble;
  if ((wants_constant && !caps.constant) || (!wants_constant && !caps.rumble)) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                      ("%s (%s) has no %s effect for mode=%s", path.c_str(), caps.name.c_str(),
                       wants_constant ? "FF_CONSTANT" : "FF_RUMBLE", mode_name(cfg.mode)),
                      ("use mode=auto, or mode=%s", wants_constant ? "rumble" : "constant"));
    return FALSE;
  }
  cfg.fmax_n = fmax_n;
  cfg.gain = s.gain;
  cfg.update_rate_hz = s.update_rate_hz;
  cfg.level_step = s.level_step;
  auto renderer = std::make_unique<evdev::FfRenderer>(std::move(dev), cfg);
  if (!renderer->start(&error)) {
    GST_ELEMENT_ERROR(self, RESOURCE, WRITE, ("%s", error.message.c_str()),
                      ("device=%s", path.c_str()));
    return FALSE;
  }
  self->mode_used = cfg.mode;
  const std::string description = caps.name + " (" + path + ", " + mode_name(cfg.mode) + ")";
  gst_haptic_sink_set_device(sink, description.c_str());
  GST_INFO_OBJECT(self, "opened %s: %d effects, gain %d, autocenter %d", description.c_str(),
                  caps.max_effects, caps.gain, caps.autocenter);
  std::lock_guard<std::mutex> lock(*self->renderer_lock);
  *self->renderer = std::move(renderer);
  return TRUE;
}

/* GstHapticSink.set_target: a hand-off to the worker, never device I/O. */
static GstFlowReturn gst_evdev_ff_sink_set_target(GstHapticSink *sink, const gdouble force_n[3],
                                                  const gdouble *, GstClockTime pts) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(sink);
  evdev::FfRenderer &r = **self->renderer;
  if (const auto failure = r.failure()) {
    if (failure->err == ENODEV)
      GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("%s", failure->message.c_str()),
                        ("%s: %s", r.path().c_str(), g_strerror(failure->err)));
    else
      GST_ELEMENT_ERROR(self, RESOURCE, WRITE, ("%s", failure->message.c_str()),
                        ("%s: %s", r.path().c_str(), g_strerror(failure->err)));
    return GST_FLOW_ERROR;
  }
  r.set_target(force_n, GST_CLOCK_TIME_IS_VALID(pts) ? static_cast<int64_t>(pts) : -1);
  return GST_FLOW_OK;
}

static void add_device_stats(GstStructure *s, const evdev::FfRenderer &r, evdev::FfMode mode) {
  const evdev::FfStats st = r.stats();
  gst_structure_set(s, "path", G_TYPE_STRING, r.path().c_str(), "mode", G_TYPE_STRING,
                    mode_name(mode), "uploads", G_TYPE_UINT64, static_cast<guint64>(st.uploads),
                    "plays", G_TYPE_UINT64, static_cast<guint64>(st.plays), "stops", G_TYPE_UINT64,
                    static_cast<guint64>(st.stops), "small-changes", G_TYPE_UINT64,
                    static_cast<guint64>(st.small_changes), "min-upload-interval-ns", G_TYPE_INT64,
                    static_cast<gint64>(st.min_upload_interval_ns), "level", G_TYPE_INT,
                    st.last_level, "weak-level", G_TYPE_INT, st.last_weak, "direction", G_TYPE_INT,
                    st.last_direction, "effect-id", G_TYPE_INT, st.effect_id, "playing",
                    G_TYPE_BOOLEAN, st.playing, nullptr);
}

static void gst_evdev_ff_sink_add_stats(GstHapticSink *sink, GstStructure *stats) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(sink);
  add_device_stats(stats, **self->renderer, self->mode_used);
}

/* GstHapticSink.close: stop and erase the effect, restore, release. */
static gboolean gst_evdev_ff_sink_close(GstHapticSink *sink, GstStructure *final_stats) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(sink);
  std::unique_ptr<evdev::FfRenderer> r;
  {
    std::lock_guard<std::mutex> lock(*self->renderer_lock);
    r = std::move(*self->renderer);
  }
  r->stop();
  add_device_stats(final_stats, *r, self->mode_used);
  return TRUE;
}

static void gst_evdev_ff_sink_finalize(GObject *object) {
  GstEvdevFfSink *self = GST_EVDEV_FF_SINK(object);
  delete self->renderer; /* a renderer still running stops in its destructor */
  delete self->renderer_lock;
  delete self->settings;
  G_OBJECT_CLASS(gst_evdev_ff_sink_parent_class)->finalize(object);
}

static void gst_evdev_ff_sink_class_init(GstEvdevFfSinkClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstHapticSinkClass *haptic_class = GST_HAPTIC_SINK_CLASS(klass);

  gobject_class->set_property = gst_evdev_ff_sink_set_property;
  gobject_class->get_property = gst_evdev_ff_sink_get_property;
  gobject_class->finalize = gst_evdev_ff_sink_finalize;

  const evdev::FfRendererConfig defaults{};
  const auto ready = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_READY);
  const auto playing = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_DEVICE,
      g_param_spec_string("device", "Device",
                          "Event node (/dev/input/eventN), or auto: the first with FF_CONSTANT, "
                          "else the first with FF_RUMBLE",
                          kDefaultDevice, ready));
  g_object_class_install_property(
      gobject_class, PROP_DEVICE_NAME,
      g_param_spec_string("device-name", "Device name",
                          "device=auto takes only a device whose name contains this "
                          "(case-insensitive; empty: any)",
                          nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_MODE,
      g_param_spec_enum("mode", "Mode", "How the force becomes an effect",
                        gst_evdev_ff_mode_get_type(), GST_EVDEV_FF_MODE_AUTO, ready));
  g_object_class_install_property(
      gobject_class, PROP_GAIN,
      g_param_spec_double("gain", "Gain", "The device's overall gain (FF_GAIN), 0..1", 0.0, 1.0,
                          defaults.gain, playing));
  g_object_class_install_property(
      gobject_class, PROP_UPDATE_RATE,
      g_param_spec_double("update-rate", "Update rate",
                          "Most effect uploads per second (Hz); USB HID devices take about 100",
                          1.0, 1000.0, defaults.update_rate_hz, playing));
  g_object_class_install_property(
      gobject_class, PROP_LEVEL_STEP,
      g_param_spec_int("level-step", "Level step",
                       "A level change must exceed this (16-bit units) to be uploaded", 0, 32767,
                       defaults.level_step, playing));

  gst_element_class_set_static_metadata(element_class, "evdev force-feedback sink",
                                        "Sink/Video/Haptic",
                                        "Renders haptic force metadata on a force-feedback "
                                        "joystick, wheel or gamepad (Linux input)",
                                        "gst-haptic developers");

  haptic_class->open = gst_evdev_ff_sink_open;
  haptic_class->set_target = gst_evdev_ff_sink_set_target;
  haptic_class->add_stats = gst_evdev_ff_sink_add_stats;
  haptic_class->close = gst_evdev_ff_sink_close;

  GST_DEBUG_CATEGORY_INIT(gst_evdev_ff_sink_debug, "evdevffsink", 0, "evdev force-feedback sink");
  gst_type_mark_as_plugin_api(gst_evdev_ff_mode_get_type(), static_cast<GstPluginAPIFlags>(0));
}

static void gst_evdev_ff_sink_init(GstEvdevFfSink *self) {
  self->settings = new EvdevSettings();
  self->renderer = new std::unique_ptr<evdev::FfRenderer>();
  self->renderer_lock = new std::mutex();
  self->mode_used = evdev::FfMode::kConstant;
  /* No torque on these devices; fmax is the force the full level stands for
   * (1 N, the base's: set it to what the scene's forces reach). */
  g_object_set(self, "tau-max", 0.0, nullptr);
}
