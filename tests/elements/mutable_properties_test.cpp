// Every property of the plugin that says it can be changed in PLAYING
// (GST_PARAM_MUTABLE_PLAYING) is changed while frames flow, to its minimum,
// maximum, default and a middle value (every value of an enum, both of a
// boolean), and the stream must go on to EOS without an error message.
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "harness_util.h"
#include "synth/cube.h"
#include "synth/scene.h"

namespace synth = haptic::synth;

namespace {

constexpr int kW = 320, kH = 240;
constexpr int kFramesPerValue = 3;

const synth::SceneParams &cube_scene() {
  static const synth::SceneParams p = [] {
    synth::SceneParams s = synth::default_scene(synth::SceneKind::Cube, kW, kH);
    s.n_frames = 1000;
    return s;
  }();
  return p;
}

std::string model_file() {
  static const std::string path = [] {
    const std::string p = ::testing::TempDir() + "mutable_properties_cube.yml";
    synth::write_model_file(p, synth::CubeModel(cube_scene()).model_file(0));
    return p;
  }();
  return path;
}

// The chain up to and including the element under test, named "e", from an
// appsrc named "src" of the cube scene in GRAY8.
std::string pipeline_for(const std::string &element) {
  const std::string m = model_file();
  const std::string track = "featuretrack";
  const std::string csv = ::testing::TempDir() + "mutable_properties_" + element + ".csv";
  std::string tail;
  if (element == "featuretrack")
    tail = "featuretrack name=e ! fakesink sync=false";
  else if (element == "flowvelocity")
    tail = "featuretrack ! flowvelocity name=e ! fakesink sync=false";
  else if (element == "gaincontrol")
    tail = "featuretrack ! flowvelocity ! gaincontrol name=e ! fakesink sync=false";
  else if (element == "hapticoverlay")
    tail = "featuretrack ! flowvelocity ! gaincontrol ! hapticoverlay name=e ! fakesink sync=false";
  else if (element == "posit-pose")
    tail = "featuretrack model-file=" + m + " ! posit-pose name=e model-file=" + m +
           " ! gaincontrol ! fakesink sync=false";
  else if (element == "spidarsink")
    tail =
        "featuretrack ! flowvelocity ! gaincontrol ! spidarsink name=e sync=false "
        "device=record location=" +
        csv;
  else if (element == "hapticaudio")
    tail = "featuretrack ! flowvelocity ! gaincontrol ! hapticaudio name=e ! fakesink sync=false";
  // evdevffsink needs an event node: its PLAYING properties (gain,
  // update-rate, level-step) are changed in tests/elements/evdevffsink_test.cpp
  // on an emulated one.
  else if (element == "hjifsink")
    tail = "featuretrack ! flowvelocity ! gaincontrol ! hjifsink name=e location=" +
           ::testing::TempDir() + "mutable_properties_hjifsink.hjif";
  return "appsrc name=src format=time caps=" +
         test_util::caps_string(GST_VIDEO_FORMAT_GRAY8, kW, kH) + " ! " + tail;
}

// The values to try for one property: min, max, default, a middle value, or
// every value of an enum, both booleans. Empty: a type not tried (strings,
// boxed), said in the test's output.
std::vector<GValue> values_for(GParamSpec *ps) {
  std::vector<GValue> out;
  auto add = [&](auto setter, GType type, auto v) {
    GValue g = G_VALUE_INIT;
    g_value_init(&g, type);
    setter(&g, v);
    out.push_back(g);
  };
  const GType t = G_PARAM_SPEC_VALUE_TYPE(ps);
  if (G_IS_PARAM_SPEC_INT(ps)) {
    auto *p = G_PARAM_SPEC_INT(ps);
    for (gint v :
         {p->minimum, p->maximum, p->default_value,
          static_cast<gint>(p->minimum + (static_cast<gint64>(p->maximum) - p->minimum) / 2)})
      add(g_value_set_int, t, v);
  } else if (G_IS_PARAM_SPEC_UINT(ps)) {
    auto *p = G_PARAM_SPEC_UINT(ps);
    for (guint v :
         {p->minimum, p->maximum, p->default_value, p->minimum + (p->maximum - p->minimum) / 2})
      add(g_value_set_uint, t, v);
  } else if (G_IS_PARAM_SPEC_DOUBLE(ps)) {
    auto *p = G_PARAM_SPEC_DOUBLE(ps);
    for (double v : {p->minimum, p->maximum, p->default_value, p->minimum / 2 + p->maximum / 2})
      add(g_value_set_double, t, v);
  } else if (G_IS_PARAM_SPEC_BOOLEAN(ps)) {
    for (gboolean v : {gboolean(TRUE), gboolean(FALSE), G_PARAM_SPEC_BOOLEAN(ps)->default_value})
      add(g_value_set_boolean, t, v);
  } else if (G_IS_PARAM_SPEC_ENUM(ps)) {
    GEnumClass *k = G_PARAM_SPEC_ENUM(ps)->enum_class;
    for (guint i = 0; i < k->n_values; ++i) add(g_value_set_enum, t, k->values[i].value);
    add(g_value_set_enum, t, G_PARAM_SPEC_ENUM(ps)->default_value);
  }
  return out;
}

std::string text_of(const GValue *v) {
  gchar *s = g_strdup_value_contents(v);
  std::string r = s;
  g_free(s);
  return r;
}

// Runs the chain of `element`, setting `property` to each of `values` in
// turn while frames flow; returns the error messages (empty: none) and
// whether EOS came.
std::string run_changing(const std::string &element, const char *property,
                         const std::vector<GValue> &values, bool *eos) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(pipeline_for(element).c_str(), &err);
  if (err) {
    std::string m = err->message;
    g_error_free(err);
    return "parse: " + m;
  }
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *e = gst_bin_get_by_name(GST_BIN(pipe), "e");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  synth::SceneRenderer scene(cube_scene());
  cv::Mat gray;
  int frame = 0;
  auto push = [&](int n) {
    for (int k = 0; k < n; ++k, ++frame) {
      scene.render_gray(frame, gray);
      gst_app_src_push_buffer(
          GST_APP_SRC(src),
          test_util::buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, scene.pts_ns(frame),
                                      scene.frame_duration_ns()));
    }
  };
  push(kFramesPerValue);
  for (const GValue &v : values) {
    g_object_set_property(G_OBJECT(e), property, &v);
    push(kFramesPerValue);
  }
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  std::string errors;
  *eos = false;
  GstBus *bus = gst_element_get_bus(pipe);
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered(
        bus, 60 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (!msg) break;
    const bool is_eos = GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS;
    if (!is_eos) {
      GError *e2 = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_error(msg, &e2, &dbg);
      errors += std::string(e2->message) + " (" + (dbg ? dbg : "") + ")\n";
      g_error_free(e2);
      g_free(dbg);
    }
    gst_message_unref(msg);
    if (is_eos) {
      *eos = true;
      break;
    }
    if (!errors.empty()) break;
  }
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(e);
  gst_object_unref(src);
  gst_object_unref(pipe);
  return errors;
}

class MutableProperties : public ::testing::TestWithParam<const char *> {};

TEST_P(MutableProperties, ChangingEachInPlayingKeepsTheStreamGoingToEos) {
  const std::string element = GetParam();
  GstElement *probe = gst_element_factory_make(element.c_str(), nullptr);
  ASSERT_NE(probe, nullptr) << element;
  GObjectClass *klass = G_OBJECT_GET_CLASS(probe);
  guint n = 0;
  GParamSpec **specs = g_object_class_list_properties(klass, &n);
  int tried = 0;
  for (guint i = 0; i < n; ++i) {
    GParamSpec *ps = specs[i];
    if (!(ps->flags & GST_PARAM_MUTABLE_PLAYING) || !(ps->flags & G_PARAM_WRITABLE)) continue;
    std::vector<GValue> values = values_for(ps);
    if (values.empty()) {
      std::printf("%s: %s (%s) not tried\n", element.c_str(), ps->name,
                  g_type_name(G_PARAM_SPEC_VALUE_TYPE(ps)));
      continue;
    }
    std::string tried_values;
    for (const GValue &v : values) tried_values += text_of(&v) + " ";
    bool eos = false;
    const std::string errors = run_changing(element, ps->name, values, &eos);
    EXPECT_EQ(errors, "") << element << " " << ps->name << " = " << tried_values;
    EXPECT_TRUE(eos) << element << " " << ps->name << " = " << tried_values;
    std::printf("%s: %s = %s\n", element.c_str(), ps->name, tried_values.c_str());
    for (GValue &v : values) g_value_unset(&v);
    ++tried;
  }
  g_free(specs);
  gst_object_unref(probe);
  EXPECT_GT(tried, 0) << element << " has no property changeable in PLAYING";
}

// The properties of the track checks, shot cuts and the robust estimator
// are among those tried above: they say "changeable in PLAYING".
TEST(MutablePropertiesList, TrackChecksCutsAndRobustEstimatorAreMutable) {
  const std::vector<std::pair<const char *, const char *>> props = {
      {"featuretrack", "min-eigen"},         {"featuretrack", "max-error"},
      {"featuretrack", "fb-threshold"},      {"featuretrack", "cut-threshold"},
      {"featuretrack", "cut-lost-fraction"}, {"flowvelocity", "estimator"},
      {"flowvelocity", "inlier-threshold"},  {"flowvelocity", "confident-inliers"}};
  for (const auto &[factory, name] : props) {
    GstElement *e = gst_element_factory_make(factory, nullptr);
    ASSERT_NE(e, nullptr) << factory;
    GParamSpec *ps = g_object_class_find_property(G_OBJECT_GET_CLASS(e), name);
    ASSERT_NE(ps, nullptr) << factory << " " << name;
    EXPECT_TRUE(ps->flags & GST_PARAM_MUTABLE_PLAYING) << factory << " " << name;
    gst_object_unref(e);
  }
}

INSTANTIATE_TEST_SUITE_P(Plugin, MutableProperties,
                         ::testing::Values("featuretrack", "flowvelocity", "posit-pose",
                                           "gaincontrol", "hapticoverlay", "spidarsink",
                                           "hapticaudio", "hjifsink"),
                         [](const auto &info) {
                           std::string s = info.param;
                           for (char &c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

}  // namespace
