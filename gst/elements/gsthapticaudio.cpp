/**
 * SECTION:element-hapticaudio
 * @title: hapticaudio
 *
 * Turns the #GstHapticForceMeta of each buffer (video buffers from
 * gaincontrol) into audio for actuators an audio output drives: bass
 * shakers, voice coils, haptic vests. A sine carrier of `frequency` Hz
 * whose amplitude follows |F| / `fmax` (src/audio/carrier.h):
 * channels=1 the magnitude; 2 left or right by the sign of fx; 3 one
 * channel per axis (|fx|, |fy|, |fz|).
 *
 * Each input buffer [PTS, PTS + duration) becomes the audio of that span,
 * its amplitude ramped linearly from the previous frame's to this one's (no
 * step, so no click); the audio's timestamps are a sample count from the
 * first buffer's PTS, so they run on without a gap and stay on the video's
 * times (a sink syncing both keeps them in step). A buffer without a force
 * meta is felt as no force. EOS ends with a 10 ms fade to silence; a flush
 * (seek) restarts from silence.
 *
 * An element, not a #GstHapticSink: it outputs a stream (audio/x-raw, any
 * rate, F32LE or S16LE, interleaved) for an audio sink downstream to
 * render, where a haptic sink is the end of the chain; the sink pad takes
 * any caps and never reads pixels. src/audio/README.md says why the default
 * frequency is 40 Hz.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=300 ! featuretrack \
 *     ! flowvelocity ! gaincontrol ! hapticaudio ! audioconvert ! autoaudiosink
 * ]|
 */
#include "gsthapticaudio.h"

#include <gst/audio/audio.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "audio/carrier.h"

GST_DEBUG_CATEGORY_STATIC(gst_haptic_audio_debug);
#define GST_CAT_DEFAULT gst_haptic_audio_debug

namespace audio = haptic::audio;

enum { PROP_0, PROP_FREQUENCY, PROP_FMAX, PROP_CHANNELS };

constexpr double kDefaultFrequencyHz = 40.0;
constexpr double kDefaultFmaxN = 1.0;
constexpr int kDefaultChannels = 1;
constexpr GstClockTime kFadeNs = 10 * GST_MSECOND;      /* EOS fade to silence */
constexpr GstClockTime kMaxChunkNs = 100 * GST_MSECOND; /* longest output buffer */
constexpr GstClockTime kDefaultFrameNs = 40 * GST_MSECOND;

/* Streaming state, owned by the streaming thread (reset under the stream
 * lock on flush-stop). */
struct AudioState {
  GstAudioInfo info;
  bool negotiated = false;
  std::unique_ptr<audio::CarrierSynth> synth;
  GstBufferPool *pool = nullptr;
  int max_chunk_frames = 0;
  bool started = false;     /* base_ts is set */
  GstClockTime base_ts = 0; /* PTS of the first buffer since start or flush */
  guint64 next_sample = 0;  /* samples pushed since base_ts */
  GstClockTime last_pts = GST_CLOCK_TIME_NONE;
  GstClockTime last_duration = kDefaultFrameNs;
  bool discont = true;
};

struct _GstHapticAudio {
  GstElement parent;
  GstPad *sinkpad, *srcpad;
  /* Properties, under the object lock. */
  double frequency_hz;
  double fmax_n;
  int channels;
  AudioState *state;
};

G_DEFINE_TYPE(GstHapticAudio, gst_haptic_audio, GST_TYPE_ELEMENT)
GST_ELEMENT_REGISTER_DEFINE(hapticaudio, "hapticaudio", GST_RANK_NONE, GST_TYPE_HAPTIC_AUDIO)

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("audio/x-raw, format = (string) { F32LE, S16LE }, rate = (int) [ 1, MAX ], "
                    "channels = (int) [ 1, 3 ], layout = (string) interleaved"));

static void release_pool(AudioState &st) {
  if (st.pool) {
    gst_buffer_pool_set_active(st.pool, FALSE);
    gst_object_unref(st.pool);
    st.pool = nullptr;
  }
}

/* Silence from here: the next buffer starts a new time base. */
static void reset_stream(AudioState &st) {
  if (st.synth) st.synth->reset();
  st.started = false;
  st.next_sample = 0;
  st.last_pts = GST_CLOCK_TIME_NONE;
  st.last_duration = kDefaultFrameNs;
  st.discont = true;
}

/* Our caps: the channels property, the rate and format downstream prefers
 * (48 kHz F32LE when it has no preference). */
static gboolean negotiate(GstHapticAudio *self) {
  AudioState &st = *self->state;
  GST_OBJECT_LOCK(self);
  const int channels = self->channels;
  const double frequency = self->frequency_hz;
  GST_OBJECT_UNLOCK(self);
  GstCaps *want = gst_caps_new_simple("audio/x-raw", "channels", G_TYPE_INT, channels, "layout",
                                      G_TYPE_STRING, "interleaved", nullptr);
  if (channels > 1)
    gst_caps_set_simple(want, "channel-mask", GST_TYPE_BITMASK,
                        channels == 2 ? static_cast<guint64>(0x3) : static_cast<guint64>(0),
                        nullptr);
  GstCaps *templ = gst_pad_get_pad_template_caps(self->srcpad);
  GstCaps *ours = gst_caps_intersect(templ, want);
  gst_caps_unref(templ);
  gst_caps_unref(want);
  GstCaps *peer = gst_pad_peer_query_caps(self->srcpad, ours);
  gst_caps_unref(ours);
  if (gst_caps_is_empty(peer)) {
    gst_caps_unref(peer);
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION,
                      ("Downstream takes no %d-channel F32LE or S16LE audio", channels),
                      ("add audioconvert after hapticaudio, or set channels"));
    return FALSE;
  }
  peer = gst_caps_truncate(peer);
  peer = gst_caps_make_writable(peer);
  GstStructure *s = gst_caps_get_structure(peer, 0);
  gst_structure_fixate_field_nearest_int(s, "rate", 48000);
  gst_structure_fixate_field_string(s, "format", "F32LE");
  peer = gst_caps_fixate(peer);
  GstAudioInfo info;
  if (!gst_audio_info_from_caps(&info, peer) || !gst_pad_set_caps(self->srcpad, peer)) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Could not set audio caps"),
                      ("%" GST_PTR_FORMAT, peer));
    gst_caps_unref(peer);
    return FALSE;
  }
  st.info = info;
  st.synth = std::make_unique<audio::CarrierSynth>(GST_AUDIO_INFO_RATE(&info), channels, frequency);
  st.max_chunk_frames = static_cast<int>(std::max<guint64>(
      1, gst_util_uint64_scale(kMaxChunkNs, GST_AUDIO_INFO_RATE(&info), GST_SECOND)));
  release_pool(st);
  st.pool = gst_buffer_pool_new();
  GstStructure *config = gst_buffer_pool_get_config(st.pool);
  gst_buffer_pool_config_set_params(
      config, peer, static_cast<guint>(st.max_chunk_frames) * GST_AUDIO_INFO_BPF(&info), 2, 0);
  gst_buffer_pool_set_config(st.pool, config);
  gst_buffer_pool_set_active(st.pool, TRUE);
  gst_caps_unref(peer);
  reset_stream(st);
  st.negotiated = true;
  return TRUE;
}

/* Push the samples [next_sample, end_sample), ramping to `target` at the
 * end, in chunks of at most kMaxChunkNs. */
static GstFlowReturn render_until(GstHapticAudio *self, guint64 end_sample,
                                  const double target[3]) {
  AudioState &st = *self->state;
  audio::CarrierSynth &synth = *st.synth;
  const int rate = GST_AUDIO_INFO_RATE(&st.info);
  const int bpf = GST_AUDIO_INFO_BPF(&st.info);
  const bool f32 = GST_AUDIO_INFO_FORMAT(&st.info) == GST_AUDIO_FORMAT_F32LE;
  const guint64 total = end_sample > st.next_sample ? end_sample - st.next_sample : 0;
  double start[3];
  for (int c = 0; c < 3; ++c) start[c] = c < synth.channels() ? synth.amplitude(c) : 0.0;
  guint64 done = 0;
  while (done < total) {
    const int n = static_cast<int>(std::min<guint64>(total - done, st.max_chunk_frames));
    done += n;
    double chunk_target[3];
    const double frac = static_cast<double>(done) / total;
    for (int c = 0; c < 3; ++c) chunk_target[c] = start[c] + (target[c] - start[c]) * frac;
    GstBuffer *buf = nullptr;
    if (gst_buffer_pool_acquire_buffer(st.pool, &buf, nullptr) != GST_FLOW_OK)
      return GST_FLOW_FLUSHING;
    gst_buffer_resize(buf, 0, static_cast<gssize>(n) * bpf);
    GstMapInfo map;
    gst_buffer_map(buf, &map, GST_MAP_WRITE);
    if (f32)
      synth.render_f32(reinterpret_cast<float *>(map.data), n, chunk_target);
    else
      synth.render_s16(reinterpret_cast<int16_t *>(map.data), n, chunk_target);
    gst_buffer_unmap(buf, &map);
    const guint64 s0 = st.next_sample, s1 = st.next_sample + n;
    GST_BUFFER_PTS(buf) = st.base_ts + gst_util_uint64_scale_int_round(s0, GST_SECOND, rate);
    GST_BUFFER_DURATION(buf) =
        st.base_ts + gst_util_uint64_scale_int_round(s1, GST_SECOND, rate) - GST_BUFFER_PTS(buf);
    GST_BUFFER_OFFSET(buf) = s0;
    GST_BUFFER_OFFSET_END(buf) = s1;
    if (st.discont) {
      GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
      st.discont = false;
    }
    st.next_sample = s1;
    const GstFlowReturn ret = gst_pad_push(self->srcpad, buf);
    if (ret != GST_FLOW_OK) return ret;
  }
  return GST_FLOW_OK;
}

/* The force of a buffer, valid components only, non-finite as 0. */
static void force_of(GstBuffer *buf, double f[3]) {
  f[0] = f[1] = f[2] = 0;
  const GstHapticForceMeta *m = gst_buffer_get_haptic_force_meta(buf);
  if (!m) return;
  for (int i = 0; i < 3; ++i)
    if ((m->valid & (GST_HAPTIC_DOF_X << i)) && std::isfinite(m->force[i])) f[i] = m->force[i];
}

static GstFlowReturn gst_haptic_audio_chain(GstPad *, GstObject *parent, GstBuffer *buf) {
  GstHapticAudio *self = GST_HAPTIC_AUDIO(parent);
  AudioState &st = *self->state;
  if ((!st.negotiated || gst_pad_check_reconfigure(self->srcpad)) && !negotiate(self)) {
    gst_buffer_unref(buf);
    return GST_FLOW_NOT_NEGOTIATED;
  }
  GST_OBJECT_LOCK(self);
  const double fmax = self->fmax_n;
  const double frequency = self->frequency_hz;
  GST_OBJECT_UNLOCK(self);
  st.synth->set_frequency(frequency);
  double f[3], target[3];
  force_of(buf, f);
  audio::channel_amplitudes(f, fmax, st.synth->channels(), target);

  GstClockTime pts = GST_BUFFER_PTS(buf);
  if (!GST_CLOCK_TIME_IS_VALID(pts))
    pts = GST_CLOCK_TIME_IS_VALID(st.last_pts) ? st.last_pts + st.last_duration : 0;
  GstClockTime duration = GST_BUFFER_DURATION(buf);
  if (!GST_CLOCK_TIME_IS_VALID(duration) || duration == 0) duration = st.last_duration;
  gst_buffer_unref(buf);
  if (!st.started) {
    st.base_ts = pts;
    st.next_sample = 0;
    st.started = true;
  }
  st.last_pts = pts;
  st.last_duration = duration;
  if (pts + duration <= st.base_ts) return GST_FLOW_OK;
  const int rate = GST_AUDIO_INFO_RATE(&st.info);
  const guint64 end =
      gst_util_uint64_scale_int_round(pts + duration - st.base_ts, rate, GST_SECOND);
  return render_until(self, end, target);
}

static gboolean gst_haptic_audio_sink_event(GstPad *pad, GstObject *parent, GstEvent *event) {
  GstHapticAudio *self = GST_HAPTIC_AUDIO(parent);
  AudioState &st = *self->state;
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_CAPS:
      /* The input's caps are not ours: the audio caps go out with the first
       * buffer (negotiate()). */
      gst_event_unref(event);
      return TRUE;
    case GST_EVENT_SEGMENT:
      /* Caps go before the segment: negotiate now if not yet. */
      if (!st.negotiated && !negotiate(self)) {
        gst_event_unref(event);
        return FALSE;
      }
      return gst_pad_push_event(self->srcpad, event);
    case GST_EVENT_FLUSH_STOP:
      reset_stream(st);
      return gst_pad_push_event(self->srcpad, event);
    case GST_EVENT_EOS:
      if (st.negotiated && st.started) {
        const double zero[3] = {0, 0, 0};
        const guint64 fade =
            gst_util_uint64_scale_int_round(kFadeNs, GST_AUDIO_INFO_RATE(&st.info), GST_SECOND);
        render_until(self, st.next_sample + fade, zero);
      }
      return gst_pad_push_event(self->srcpad, event);
    default:
      break;
  }
  return gst_pad_event_default(pad, parent, event);
}

static gboolean gst_haptic_audio_sink_query(GstPad *pad, GstObject *parent, GstQuery *query) {
  switch (GST_QUERY_TYPE(query)) {
    case GST_QUERY_CAPS: {
      GstCaps *filter = nullptr;
      gst_query_parse_caps(query, &filter);
      GstCaps *any = gst_caps_new_any();
      if (filter) {
        gst_query_set_caps_result(query, filter);
      } else {
        gst_query_set_caps_result(query, any);
      }
      gst_caps_unref(any);
      return TRUE;
    }
    case GST_QUERY_ACCEPT_CAPS:
      gst_query_set_accept_caps_result(query, TRUE);
      return TRUE;
    case GST_QUERY_ALLOCATION:
      /* Pixels are never read: video meta is fine. */
      gst_query_add_allocation_meta(query, GST_VIDEO_META_API_TYPE, nullptr);
      return TRUE;
    default:
      break;
  }
  return gst_pad_query_default(pad, parent, query);
}

static GstStateChangeReturn gst_haptic_audio_change_state(GstElement *element,
                                                          GstStateChange transition) {
  GstHapticAudio *self = GST_HAPTIC_AUDIO(element);
  const GstStateChangeReturn ret =
      GST_ELEMENT_CLASS(gst_haptic_audio_parent_class)->change_state(element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) {
    AudioState &st = *self->state;
    release_pool(st);
    st.negotiated = false;
    st.synth.reset();
    reset_stream(st);
  }
  return ret;
}

static void gst_haptic_audio_set_property(GObject *object, guint prop_id, const GValue *value,
                                          GParamSpec *pspec) {
  GstHapticAudio *self = GST_HAPTIC_AUDIO(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_FREQUENCY:
      self->frequency_hz = g_value_get_double(value);
      break;
    case PROP_FMAX:
      self->fmax_n = g_value_get_double(value);
      break;
    case PROP_CHANNELS:
      self->channels = g_value_get_int(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_haptic_audio_get_property(GObject *object, guint prop_id, GValue *value,
                                          GParamSpec *pspec) {
  GstHapticAudio *self = GST_HAPTIC_AUDIO(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_FREQUENCY:
      g_value_set_double(value, self->frequency_hz);
      break;
    case PROP_FMAX:
      g_value_set_double(value, self->fmax_n);
      break;
    case PROP_CHANNELS:
      g_value_set_int(value, self->channels);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_haptic_audio_finalize(GObject *object) {
  GstHapticAudio *self = GST_HAPTIC_AUDIO(object);
  release_pool(*self->state);
  delete self->state;
  G_OBJECT_CLASS(gst_haptic_audio_parent_class)->finalize(object);
}

static void gst_haptic_audio_class_init(GstHapticAudioClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  gobject_class->set_property = gst_haptic_audio_set_property;
  gobject_class->get_property = gst_haptic_audio_get_property;
  gobject_class->finalize = gst_haptic_audio_finalize;
  element_class->change_state = gst_haptic_audio_change_state;

  const auto playing = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                GST_PARAM_MUTABLE_PLAYING);
  const auto ready = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_READY);
  g_object_class_install_property(
      gobject_class, PROP_FREQUENCY,
      g_param_spec_double("frequency", "Frequency",
                          "Carrier frequency (Hz); 40: in the band of bass shakers and below the "
                          "resonance of voice coils (src/audio/README.md)",
                          1.0, 2000.0, kDefaultFrequencyHz, playing));
  g_object_class_install_property(
      gobject_class, PROP_FMAX,
      g_param_spec_double("fmax", "Force max", "Force (N) that gives full scale; more saturates",
                          1e-6, 1e6, kDefaultFmaxN, playing));
  g_object_class_install_property(
      gobject_class, PROP_CHANNELS,
      g_param_spec_int("channels", "Channels",
                       "1: |F|; 2: left/right by the sign of fx; 3: |fx|, |fy|, |fz|", 1, 3,
                       kDefaultChannels, ready));

  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(
      element_class, "Haptic audio", "Filter/Converter/Audio/Haptic",
      "Renders haptic force metadata as audio for bass shakers and voice coils",
      "gst-haptic developers");
  GST_DEBUG_CATEGORY_INIT(gst_haptic_audio_debug, "hapticaudio", 0, "force to audio");
}

static void gst_haptic_audio_init(GstHapticAudio *self) {
  self->frequency_hz = kDefaultFrequencyHz;
  self->fmax_n = kDefaultFmaxN;
  self->channels = kDefaultChannels;
  self->state = new AudioState();
  self->sinkpad = gst_pad_new_from_static_template(&sink_template, "sink");
  gst_pad_set_chain_function(self->sinkpad, gst_haptic_audio_chain);
  gst_pad_set_event_function(self->sinkpad, gst_haptic_audio_sink_event);
  gst_pad_set_query_function(self->sinkpad, gst_haptic_audio_sink_query);
  gst_element_add_pad(GST_ELEMENT(self), self->sinkpad);
  self->srcpad = gst_pad_new_from_static_template(&src_template, "src");
  gst_pad_use_fixed_caps(self->srcpad);
  gst_element_add_pad(GST_ELEMENT(self), self->srcpad);
}
