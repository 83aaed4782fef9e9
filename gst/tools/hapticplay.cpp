// hapticplay: plays a video and renders its motion on a SPIDAR-G (or the
// simulated one), showing position and the live force in the terminal.
//
//   hapticplay sample.webm                                  2DOF passive
//   hapticplay objects.webm --scene 3dof                    3DOF active, pointer region
//   hapticplay cube.webm --scene 6dof --model cube.yml      force and torque
//   hapticplay sample.webm --law linear --device record:force.csv --no-video
//   hapticplay sample.webm --playbin                        the chain as playbin's video-filter
//
// Each scene is one row of kScenes (thesis ch. 3): its elements, and which
// options set which of their properties. The pipeline, the playbin filter,
// the help text and pipelines/*.sh all come from that table. hapticplay sets a
// property only when the user gave it; every other value is the element's own
// default (the help reads it from the element's GParamSpec).
//
// Ctrl-C brings the force to zero before it exits. --print-pipeline shows the
// gst-launch-1.0 description instead of playing; --print-filter the video-filter
// for a playbin player.
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/pbutils/missing-plugins.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

namespace {

// --- the table ------------------------------------------------------------

// An option that sets a property of an element. The property's type, range,
// choices and default are the element's (its GParamSpec); `choices` narrows an
// enum to what the scene can use.
struct PropertyOption {
  const char *flag;
  const char *property;  // several, comma-separated: the value is a comma list of as many
  const char *arg;       // the value's name in the help
  const char *what;      // help text
  const char *choices;   // for an enum: the nicks allowed, '|'-separated; nullptr: all
};

const PropertyOption kOptions[] = {
    {"--law", "method", "LAW", "gain law: arctan eq. (7), linear eq. (3)-(5)", nullptr},
    {"--fmax", "fmax", "N", "largest force (N)", nullptr},
    {"--alpha", "alpha", "A", "arctan slope for force", nullptr},
    {"--beta", "beta", "B", "arctan slope for torque", nullptr},
    {"--tau-max", "tau-max", "NM", "largest torque (N·m)", nullptr},
    {"--roi-mode", "roi-mode", "MODE",
     "where the region comes from: pointer = the grip of the device (z sets the size), "
     "navigation = the mouse on the video window (wheel for the size), fixed = --roi, "
     "lock = picked once, then follows the object",
     "pointer|navigation|fixed|lock"},
    {"--roi", "roi-x,roi-y,roi-size", "X,Y[,SIZE]",
     "region centre as fractions of width and height, side as a fraction of the smaller "
     "dimension",
     nullptr},
    {"--model", "model-file", "FILE.yml",
     "model points and their first-frame image points (required; hapticgen --scene cube "
     "--model writes one)",
     nullptr},
    {"--method", "method", "METHOD", "pose method (posit is the thesis's)", nullptr},
    {"--record", "location", "FILE.csv", "also write the rendered forces to FILE.csv", nullptr},
    {"--sim-hand", "sim-hand", "FILE.csv",
     "sim: rows t_s,x_m,y_m,z_m move the simulated hand (and so the grip, the pointer of "
     "--roi-mode pointer)",
     nullptr},
};

// One element of a scene's chain and the options that set its properties.
struct Stage {
  const char *factory;
  std::vector<const char *> flags;
};

struct Scene {
  const char *name;
  const char *felt;          // help text
  std::vector<Stage> chain;  // from the decoder to the gain law
  // A region (thesis 3.2): featuretrack's roi-mode is always set (its default,
  // full, is the 2DOF scene), and the video comes after the analysis so that
  // the video sink's mouse and spidarsink's pointer events reach featuretrack.
  bool region;
  bool torque;  // a pose: torque as well as force
};

const std::vector<const char *> kGain2 = {"--law", "--fmax", "--alpha"};
const std::vector<const char *> kGain6 = {"--law", "--fmax", "--alpha", "--beta", "--tau-max"};

const Scene kScenes[] = {
    {"2dof",
     "mean motion of the whole frame (thesis 3.1)",
     {{"featuretrack", {}}, {"flowvelocity", {}}, {"gaincontrol", kGain2}},
     /*region=*/false,
     /*torque=*/false},
    {"3dof",
     "motion of the object in a square region (thesis 3.2)",
     {{"featuretrack", {"--roi-mode", "--roi"}}, {"flowvelocity", {}}, {"gaincontrol", kGain2}},
     /*region=*/true,
     /*torque=*/false},
    {"6dof",
     "translation and rotation of a modelled object as force and torque (thesis 3.3)",
     {{"featuretrack", {"--model"}},
      {"posit-pose", {"--model", "--method"}},
      {"gaincontrol", kGain6}},
     /*region=*/false,
     /*torque=*/true},
};

// Every scene ends in the device; --device (sim|usb|record:FILE) sets its
// device and location.
const Stage kSink = {"spidarsink", {"--record", "--sim-hand"}};

// hapticplay's one default of its own: the simulated SPIDAR-G. spidarsink's
// device=auto would take a SPIDAR-G on USB when one is attached, and a player
// does not pull on a user's strings unless asked (--device usb).
const char kDefaultDevice[] = "sim";

const PropertyOption *find_option(const std::string &flag) {
  for (const PropertyOption &o : kOptions)
    if (flag == o.flag) return &o;
  return nullptr;
}

const Scene *find_scene(const std::string &name) {
  for (const Scene &s : kScenes)
    if (name == s.name) return &s;
  return nullptr;
}

// The first stage of `scene` (or the sink) that `flag` sets, or nullptr.
const Stage *stage_of(const Scene &scene, const std::string &flag) {
  for (const Stage &st : scene.chain)
    for (const char *f : st.flags)
      if (flag == f) return &st;
  for (const char *f : kSink.flags)
    if (flag == f) return &kSink;
  return nullptr;
}

std::vector<std::string> split(const std::string &text, char sep) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t at = text.find(sep, start);
    parts.push_back(text.substr(start, at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

// "a, b or c"
std::string either(const std::vector<std::string> &choices) {
  std::string s;
  for (size_t i = 0; i < choices.size(); ++i)
    s += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  return s;
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// --- the elements' own properties ------------------------------------------

[[noreturn]] void plugin_missing() {
  const char *path = std::getenv("GST_PLUGIN_PATH");
  std::fprintf(stderr,
               "hapticplay: the gst-haptic plugin is not found (GST_PLUGIN_PATH=%s); "
               "source pipelines/env.sh or meson install\n",
               path ? path : "");
  std::exit(1);
}

// The GParamSpec of factory's property; the class stays referenced for the
// life of the process. nullptr when the factory is not in the registry.
GParamSpec *property_spec(const char *factory, const char *property) {
  GstElementFactory *f = gst_element_factory_find(factory);
  if (!f) return nullptr;
  GstPluginFeature *loaded = gst_plugin_feature_load(GST_PLUGIN_FEATURE(f));
  gst_object_unref(f);
  if (!loaded) return nullptr;
  const GType t = gst_element_factory_get_element_type(GST_ELEMENT_FACTORY(loaded));
  gst_object_unref(loaded);
  if (t == G_TYPE_INVALID) return nullptr;
  return g_object_class_find_property(G_OBJECT_CLASS(g_type_class_ref(t)), property);
}

// An enum's nicks, its default first (so "arctan or linear" reads as the choice
// it is), narrowed to `allowed` when given.
std::vector<std::string> enum_choices(GParamSpec *ps, const char *allowed) {
  std::vector<std::string> out;
  if (allowed) return split(allowed, '|');
  GEnumClass *e = G_PARAM_SPEC_ENUM(ps)->enum_class;
  const GEnumValue *def = g_enum_get_value(e, G_PARAM_SPEC_ENUM(ps)->default_value);
  if (def) out.push_back(def->value_nick);
  for (guint i = 0; i < e->n_values; ++i)
    if (!def || e->values[i].value != def->value) out.push_back(e->values[i].value_nick);
  return out;
}

// The default of a property as gst-inspect-1.0 would show it, or "" if none.
std::string default_text(GParamSpec *ps) {
  if (!ps) return "";
  if (G_IS_PARAM_SPEC_DOUBLE(ps)) return number(G_PARAM_SPEC_DOUBLE(ps)->default_value);
  if (G_IS_PARAM_SPEC_ENUM(ps)) {
    const GEnumValue *v =
        g_enum_get_value(G_PARAM_SPEC_ENUM(ps)->enum_class, G_PARAM_SPEC_ENUM(ps)->default_value);
    return v ? v->value_nick : "";
  }
  return "";
}

// --- options ------------------------------------------------------------------

[[noreturn]] void usage_error(const std::string &msg) {
  std::fprintf(stderr, "hapticplay: %s\n(run hapticplay --help for the options)\n", msg.c_str());
  std::exit(2);
}

// A property the user set: it goes into the description as property=value.
struct Setting {
  std::string flag, property, value;
  bool is_string = false;
};

struct Options {
  std::string file;
  const Scene *scene = &kScenes[0];
  std::vector<Setting> settings;
  std::string device = kDefaultDevice;
  std::string device_location;  // record:FILE
  std::string evdev_node;       // evdev[:NODE]: the event node, or auto
  std::string roi_mode;         // 3dof: the one chosen (given, or by the device)
  bool video = true;
  bool overlay = false;
  bool fast = false;
  bool quiet = false;
  bool print_pipeline = false;
  bool print_filter = false;
  bool playbin = false;
  std::string export_location;  // --export F.hjif|F.hmpg: also write the track (hjifsink)
  std::string track_location;   // --track F.hjif|F.hmpg: play it instead of analysing (hjifsrc)

  const Setting *given(const char *flag) const {
    for (const Setting &s : settings)
      if (s.flag == flag) return &s;
    return nullptr;
  }
};

double parse_number(const std::string &flag, const std::string &text, double lo, double hi) {
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno || end == text.c_str() || *end || !std::isfinite(v) || v < lo || v > hi)
    usage_error(flag + " wants a number in [" + number(lo) + ", " + number(hi) + "], not '" + text +
                "'");
  return v;
}

// Checks `text` against the property's GParamSpec and returns the setting.
Setting parse_setting(const PropertyOption &opt, const char *factory, const std::string &property,
                      const std::string &label, const std::string &text) {
  GParamSpec *ps = property_spec(factory, property.c_str());
  if (!ps) plugin_missing();
  Setting s{opt.flag, property, text};
  if (G_IS_PARAM_SPEC_DOUBLE(ps)) {
    const GParamSpecDouble *d = G_PARAM_SPEC_DOUBLE(ps);
    s.value = number(parse_number(label, text, d->minimum, d->maximum));
  } else if (G_IS_PARAM_SPEC_ENUM(ps)) {
    const std::vector<std::string> choices = enum_choices(ps, opt.choices);
    if (std::find(choices.begin(), choices.end(), text) == choices.end())
      usage_error(label + " is " + either(choices) + ", not '" + text + "'");
  } else if (G_IS_PARAM_SPEC_STRING(ps)) {
    if (text.empty()) usage_error(label + " needs a file name");
    s.is_string = true;
  }
  return s;
}

void add_settings(Options &o, const PropertyOption &opt, const Stage &stage,
                  const std::string &text) {
  const std::vector<std::string> props = split(opt.property, ',');
  if (props.size() == 1) {
    o.settings.push_back(parse_setting(opt, stage.factory, props[0], opt.flag, text));
    return;
  }
  // --roi X,Y[,SIZE]: the first two are needed, the rest optional.
  const std::vector<std::string> parts = split(text, ',');
  const std::vector<std::string> names = split(std::string(opt.arg), ',');
  if (parts.size() < 2 || parts.size() > props.size())
    usage_error(std::string(opt.flag) + " is " + opt.arg + " (fractions of the frame), not '" +
                text + "'");
  static const char *const kLabel[] = {" X", " Y", " SIZE"};
  for (size_t i = 0; i < parts.size(); ++i)
    o.settings.push_back(parse_setting(opt, stage.factory, props[i],
                                       std::string(opt.flag) + (i < 3 ? kLabel[i] : ""), parts[i]));
}

std::vector<std::string> scene_names() {
  std::vector<std::string> names;
  for (const Scene &s : kScenes) names.push_back(s.name);
  return names;
}

// The scenes that take `flag`: "--scene 6dof", "--scene 2dof, 3dof or 6dof".
std::string scenes_taking(const std::string &flag) {
  std::vector<std::string> names;
  for (const Scene &s : kScenes)
    if (stage_of(s, flag)) names.push_back(s.name);
  return "--scene " + either(names);
}

void print_help() {
  std::string names;
  for (const std::string &n : scene_names()) names += (names.empty() ? "" : "|") + n;
  std::printf(
      "usage: hapticplay FILE [options]\n"
      "\n"
      "Plays FILE and renders the motion in it as force on a SPIDAR-G.\n"
      "\n"
      "  --scene %s  what is felt (default %s):\n",
      names.c_str(), kScenes[0].name);
  for (const Scene &s : kScenes) {
    std::string chain;
    for (const Stage &st : s.chain) chain += std::string(chain.empty() ? "" : " ! ") + st.factory;
    std::printf("      %s  %s\n            %s ! spidarsink\n", s.name, s.felt, chain.c_str());
  }
  std::printf(
      "  --device sim|usb|record:FILE.csv\n"
      "                       the simulated SPIDAR-G (default: a player does not drive\n"
      "                       hardware unasked), the SPIDAR-G on USB, or no device and\n"
      "                       the forces written to FILE.csv\n"
      "  --device evdev[:/dev/input/eventN]\n"
      "                       a force-feedback joystick, wheel or gamepad (evdevffsink;\n"
      "                       without a node the first with force feedback)\n"
      "  --device audio       a carrier for bass shakers and voice coils on the sound\n"
      "                       output (hapticaudio ! autoaudiosink)\n"
      "\n"
      "Options of the elements; unset, each is the element's default (gst-inspect-1.0):\n");
  for (const PropertyOption &opt : kOptions) {
    const Stage *stage = nullptr;
    for (const Scene &s : kScenes)
      if (!stage) stage = stage_of(s, opt.flag);
    const std::string first_prop = split(opt.property, ',')[0];
    GParamSpec *ps = stage ? property_spec(stage->factory, first_prop.c_str()) : nullptr;
    std::string arg = opt.arg;
    if (ps && G_IS_PARAM_SPEC_ENUM(ps)) {
      arg.clear();
      for (const std::string &c : enum_choices(ps, opt.choices))
        arg += (arg.empty() ? "" : "|") + c;
    }
    // Every element the option sets: --model is featuretrack's and posit-pose's.
    std::string where;
    for (const Scene &s : kScenes)
      for (const Stage &st : s.chain)
        for (const char *f : st.flags)
          if (std::string(f) == opt.flag && where.find(st.factory) == std::string::npos)
            where += std::string(where.empty() ? "" : ", ") + st.factory;
    if (where.empty() && stage) where = stage->factory;
    where += std::string(" ") + opt.property;
    std::string def;
    if (std::string(opt.flag) == "--roi-mode")
      def = "pointer with sim and usb, fixed with record:";
    else if (std::string(opt.flag) == "--roi")
      for (const std::string &p : split(opt.property, ','))
        def += (def.empty() ? "" : ",") + default_text(property_spec(stage->factory, p.c_str()));
    else
      def = default_text(ps);
    std::printf("  %s %s\n      %s; %s%s%s; %s\n", opt.flag, arg.c_str(), opt.what, where.c_str(),
                def.empty() ? "" : ", default ", def.c_str(), scenes_taking(opt.flag).c_str());
  }
  std::printf(
      "\n"
      "  --overlay            draw tracks, region and force on the video (hapticoverlay)\n"
      "  --no-video           do not show the video (default when there is no display)\n"
      "  --fast               do not wait for the clock: process as fast as possible\n"
      "  --playbin            play through playbin, the chain as its video-filter\n"
      "  --export F.hjif      also write the felt force as an MPEG-I Haptics track (.hjif or "
      ".hmpg)\n"
      "  --track F.hjif       play the video with a recorded track (hjifsrc) instead of analysing "
      "it\n"
      "  --print-pipeline     print the gst-launch-1.0 description and exit (no file is opened)\n"
      "  --print-filter       print the chain as a playbin video-filter and exit\n"
      "  -q, --quiet          no progress line\n"
      "  -h, --help           this text\n"
      "\n"
      "Exit status: 0 played to the end, 1 the pipeline failed, 2 bad arguments or a file\n"
      "that yields no video frame, 130 interrupted.\n");
}

// `what` names the file in the sentence ("the model "), `kind` what it must be.
void require_file(const std::string &what, const std::string &kind, const std::string &path) {
  struct stat st;
  if (access(path.c_str(), R_OK) != 0 || stat(path.c_str(), &st) != 0)
    usage_error("cannot read " + what + "'" + path + "': " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) usage_error("'" + path + "' is a directory, not " + kind);
}

Options parse_args(int argc, char **argv) {
  Options o;
  const char *display = std::getenv("DISPLAY");
  const char *wayland = std::getenv("WAYLAND_DISPLAY");
  o.video = (display && *display) || (wayland && *wayland);
  bool no_video = false;
  std::vector<std::pair<std::string, std::string>> element_args;  // flag, value
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      print_help();
      std::exit(0);
    } else if (a == "--scene") {
      const std::string name = value();
      o.scene = find_scene(name);
      if (!o.scene) usage_error("--scene is " + either(scene_names()) + ", not '" + name + "'");
    } else if (a == "--device") {
      o.device = value();
      if (o.device.rfind("record:", 0) == 0) {
        o.device_location = o.device.substr(7);
        o.device = "record";
        if (o.device_location.empty()) usage_error("--device record:FILE.csv needs a file name");
      } else if (o.device == "evdev" || o.device.rfind("evdev:", 0) == 0) {
        o.evdev_node = o.device.size() > 6 ? o.device.substr(6) : "auto";
        o.device = "evdev";
      } else if (o.device != "sim" && o.device != "usb" && o.device != "audio") {
        usage_error(
            "--device is sim, usb or record:FILE.csv (a SPIDAR-G), evdev[:/dev/input/eventN] "
            "or audio, not '" +
            o.device + "'");
      }
    } else if (a == "--overlay") {
      o.overlay = true;
    } else if (a == "--no-video") {
      no_video = true;
    } else if (a == "--fast") {
      o.fast = true;
    } else if (a == "--playbin") {
      o.playbin = true;
    } else if (a == "--print-pipeline") {
      o.print_pipeline = true;
    } else if (a == "--print-filter") {
      o.print_filter = true;
    } else if (a == "-q" || a == "--quiet") {
      o.quiet = true;
    } else if (a == "--export" || a == "--track") {
      const std::string f = value();
      std::string ext = f.size() >= 5 ? f.substr(f.size() - 5) : "";
      for (char &c : ext) c = g_ascii_tolower(c);
      if (ext != ".hjif" && ext != ".hmpg")
        usage_error(a + " wants a file ending in .hjif (JSON) or .hmpg (binary), not '" + f + "'");
      (a == "--export" ? o.export_location : o.track_location) = f;
    } else if (a == "--taumax") {
      usage_error("--taumax is spelled --tau-max (gaincontrol's tau-max)");
    } else if (find_option(a)) {
      element_args.emplace_back(a, value());
    } else if (!a.empty() && a[0] == '-') {
      usage_error("unknown option " + a);
    } else if (o.file.empty()) {
      o.file = a;
    } else {
      usage_error("one file at a time (got '" + o.file + "' and '" + a + "')");
    }
  }
  if (no_video) o.video = false;
  const Scene &scene = *o.scene;

  // What belongs to which scene: a 2DOF scene has no pose, a 6DOF scene no region.
  for (const auto &[flag, text] : element_args) {
    const Stage *stage = stage_of(scene, flag);
    if (!stage)
      usage_error(flag + " is for " + scenes_taking(flag) + " (this is " + scene.name + ")");
    if (o.given(flag.c_str())) usage_error(flag + " given twice");
    add_settings(o, *find_option(flag), *stage, text);
  }
  if (stage_of(scene, "--model") && !o.given("--model"))
    usage_error("--scene " + std::string(scene.name) +
                " needs --model FILE.yml: the object's model points and where they are in "
                "the first frame (hapticgen --scene cube --model writes one)");
  if (o.device == "record" && o.given("--record"))
    usage_error("--device record:" + o.device_location + " and --record " +
                o.given("--record")->value +
                " both name the one file spidarsink writes; give one of them (--record is "
                "for --device sim|usb)");
  if (o.device == "audio" && o.given("--record"))
    usage_error(
        "--record writes the forces a haptic sink renders; --device audio has none "
        "(use --device record:FILE.csv)");
  if (o.given("--sim-hand") && o.device != "sim")
    usage_error("--sim-hand moves the simulated SPIDAR-G's hand: it wants --device sim");
  if (scene.region) {
    // The region needs a mode (featuretrack's default, full, is the 2DOF scene):
    // the grip where there is a device, else --roi.
    const Setting *mode = o.given("--roi-mode");
    // Only a SPIDAR-G has a grip to point with.
    const bool grip = o.device == "sim" || o.device == "usb";
    o.roi_mode = mode ? mode->value : grip ? "pointer" : "fixed";
    if (o.roi_mode == "pointer" && !grip)
      usage_error("--roi-mode pointer takes the region from the grip, and --device " + o.device +
                  " has none (no device to point with); use --device sim|usb, or --roi-mode "
                  "fixed");
    if (o.roi_mode == "navigation" && !o.video)
      usage_error(
          "--roi-mode navigation takes the region from the mouse on the video window, "
          "and there is none (no display, or --no-video)");
  }

  if (o.file.empty()) usage_error("which video? give a FILE");
  if (!o.track_location.empty() && (!o.export_location.empty() || o.playbin || o.overlay))
    usage_error(
        "--track plays a recorded track instead of the analysis: not with --export, "
        "--playbin or --overlay");
  if (!o.track_location.empty() && !o.print_pipeline && !o.print_filter)
    require_file("the track ", "an MPEG-I Haptics track", o.track_location);
  // Printing opens nothing: the scripts check their options before they make a sample.
  if (!o.print_pipeline && !o.print_filter) {
    require_file("", "a video file", o.file);
    if (const Setting *m = o.given("--model")) require_file("the model ", "a model file", m->value);
    if (const Setting *h = o.given("--sim-hand"))
      require_file("the hand path ", "a hand path (CSV)", h->value);
  }
  return o;
}

// --- the description ----------------------------------------------------------

// gst-launch syntax quoting for a property value.
std::string quoted(const std::string &s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

bool have_element(const char *name) {
  GstElementFactory *f = gst_element_factory_find(name);
  if (f) gst_object_unref(f);
  return f != nullptr;
}

// The checks that need the registry: the plugin and the overlay.
void check_elements(const Options &o) {
  if (!have_element("featuretrack")) plugin_missing();
  if (o.overlay && !have_element("hapticoverlay"))
    usage_error(
        "--overlay needs the hapticoverlay element, which this gst-haptic build does not "
        "have (gst-inspect-1.0 hapticoverlay finds nothing); play without --overlay");
}

// " property=value" for each property of the stage the user set.
std::string properties(const Options &o, const Stage &st) {
  std::string p;
  for (const char *flag : st.flags)
    for (const Setting &s : o.settings)
      if (s.flag == flag) p += " " + s.property + "=" + (s.is_string ? quoted(s.value) : s.value);
  return p;
}

std::string element(const Options &o, const Stage &st) {
  std::string e = st.factory;
  if (o.scene->region && e == "featuretrack") e += " roi-mode=" + o.roi_mode;
  return e + properties(o, st);
}

std::string analysis(const Options &o) {
  std::string a;
  for (const Stage &st : o.scene->chain) a += (a.empty() ? "" : " ! ") + element(o, st);
  return a;
}

std::string sink(const Options &o) {
  // A joystick's full level and the audio's full scale at gaincontrol's fmax.
  const Setting *fmax = o.given("--fmax");
  const std::string full =
      " fmax=" + (fmax ? fmax->value : default_text(property_spec("gaincontrol", "fmax")));
  if (o.device == "evdev")
    return "evdevffsink name=haptic device=" + quoted(o.evdev_node) + full + properties(o, kSink) +
           (o.fast ? " sync=false" : "");
  if (o.device == "audio")
    return "hapticaudio name=haptic" + full + " ! audioconvert ! audioresample ! autoaudiosink" +
           (o.fast ? " sync=false" : "");
  std::string s = "spidarsink name=haptic device=" + o.device;
  if (!o.device_location.empty()) s += " location=" + quoted(o.device_location);
  s += properties(o, kSink) + (o.fast ? " sync=false" : "");
  if (o.export_location.empty()) return s;
  // --export: the forces also go to hjifsink, full scale = gaincontrol's limits.
  auto limit = [&](const char *flag, const char *prop) {
    const Setting *v = o.given(flag);
    return v ? v->value : default_text(property_spec("gaincontrol", prop));
  };
  std::string track =
      "hjifsink location=" + quoted(o.export_location) + " fmax=" + limit("--fmax", "fmax");
  if (o.scene->chain.size() > 0 && stage_of(*o.scene, "--tau-max"))
    track += " tau-max=" + limit("--tau-max", "tau-max");
  return "tee name=hx hx. ! queue ! " + s + " hx. ! queue ! " + track;
}

std::string overlay(const Options &o) {
  // The gauge is full at gaincontrol's fmax: the user's, else the element's default.
  const Setting *fmax = o.given("--fmax");
  return "hapticoverlay gauge-max=" +
         (fmax ? fmax->value : default_text(property_spec("gaincontrol", "fmax")));
}

// The chain as playbin's video-filter. It ends with the tee's video branch
// (tee name=ht ... ht. ! queue): a bin from a description ghosts only its first
// unlinked pads, so that queue (or the overlay after it) is the filter's src.
// The queue before spidarsink keeps preroll from stalling: without it the tee
// blocks in spidarsink's preroll and the video sink never gets its first frame
// (async=false does not help then); with it, spidarsink's default async=true
// prerolls, pauses, seeks and ends.
std::string playbin_filter(const Options &o) {
  return analysis(o) + " ! tee name=ht ht. ! queue ! " + sink(o) + " ht. ! queue" +
         (o.overlay ? " ! " + overlay(o) : "");
}

std::string describe_pipeline(const Options &o) {
  if (o.playbin) {
    gchar *uri = gst_filename_to_uri(o.file.c_str(), nullptr);
    std::string d =
        "playbin uri=" + quoted(uri ? uri : o.file) + " video-filter=" + quoted(playbin_filter(o));
    g_free(uri);
    // --fast: no clock and no audio, as fast as the machine goes.
    if (o.fast) d += " flags=video";
    if (!o.video)
      d += " video-sink=" + quoted(o.fast ? "fakesink sync=false" : "fakesink sync=true");
    return d;
  }
  const std::string sync = o.fast ? " sync=false" : "";
  // fakesink stands in for the display: it keeps time too (its default is sync=false,
  // which would let the video branch run a queue ahead and the position with it).
  std::string video = o.video ? "videoconvert ! autovideosink" : "fakesink";
  video += o.fast ? sync : (o.video ? "" : " sync=true");
  if (o.overlay) video = overlay(o) + " ! " + video;

  const std::string src = "filesrc location=" + quoted(o.file) + " ! decodebin";
  // --track: the picture, and beside it the recorded track on the same clock.
  if (!o.track_location.empty())
    return src + " ! " + (o.video ? video : "fakesink" + (o.fast ? sync : " sync=true")) +
           "  hjifsrc location=" + quoted(o.track_location) + " ! " + sink(o);
  if (!o.video && !o.overlay) return src + " ! " + analysis(o) + " ! " + sink(o);
  // The video after the analysis: the overlay reads its metas, and the region
  // modes get their upstream events (spidarsink's pointer, the sink's mouse).
  if (o.scene->region || o.overlay)
    return src + " ! " + analysis(o) + " ! tee name=t t. ! queue ! " + video + " t. ! queue ! " +
           sink(o);
  // Passive scenes without an overlay: the video does not wait for the analysis.
  return src + " ! tee name=t t. ! queue ! " + video + " t. ! queue ! " + analysis(o) + " ! " +
         sink(o);
}

// --- playing ------------------------------------------------------------------

volatile std::sig_atomic_t interrupted = 0;
void on_sigint(int) {
  interrupted = 1;
}

double norm(const double v[3]) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// What spidarsink rendered, from every buffer that reached it: the force meta
// read the way the sink reads it (valid components, non-finite as zero), so
// the summary is its CSV's.
struct Felt {
  std::mutex lock;
  guint64 frames = 0;
  double max_force_n = 0.0, sum_force_n = 0.0, max_torque_nm = 0.0;

  guint64 count() {
    std::lock_guard<std::mutex> g(lock);
    return frames;
  }
};

GstPadProbeReturn on_sink_buffer(GstPad *, GstPadProbeInfo *info, gpointer data) {
  Felt *felt = static_cast<Felt *>(data);
  double force_n[3] = {0, 0, 0}, torque_nm[3] = {0, 0, 0};
  if (const GstHapticForceMeta *m =
          gst_buffer_get_haptic_force_meta(GST_PAD_PROBE_INFO_BUFFER(info))) {
    for (int i = 0; i < 3; ++i) {
      if ((m->valid & (GST_HAPTIC_DOF_X << i)) && std::isfinite(m->force[i]))
        force_n[i] = m->force[i];
      if ((m->valid & (GST_HAPTIC_DOF_RX << i)) && std::isfinite(m->torque[i]))
        torque_nm[i] = m->torque[i];
    }
  }
  const double f = norm(force_n), t = norm(torque_nm);
  std::lock_guard<std::mutex> g(felt->lock);
  ++felt->frames;
  felt->max_force_n = std::max(felt->max_force_n, f);
  felt->max_torque_nm = std::max(felt->max_torque_nm, t);
  felt->sum_force_n += f;
  return GST_PAD_PROBE_OK;
}

// What decodebin found in the file: its pads' media types, and the decoders
// GStreamer said it is missing.
struct Streams {
  std::mutex lock;
  bool video = false;
  std::vector<std::string> types;
  std::vector<std::string> missing;
};

void on_decoded_pad(GstElement *, GstPad *pad, gpointer data) {
  Streams *streams = static_cast<Streams *>(data);
  GstCaps *caps = gst_pad_get_current_caps(pad);
  if (!caps) caps = gst_pad_query_caps(pad, nullptr);
  const std::string type = caps && !gst_caps_is_empty(caps)
                               ? gst_structure_get_name(gst_caps_get_structure(caps, 0))
                               : "unknown";
  if (caps) gst_caps_unref(caps);
  std::lock_guard<std::mutex> g(streams->lock);
  if (type.rfind("video/", 0) == 0) streams->video = true;
  streams->types.push_back(type);
}

GstElement *find_by_factory(GstBin *bin, const char *factory) {
  GstIterator *it = gst_bin_iterate_recurse(bin);
  GValue v = G_VALUE_INIT;
  GstElement *found = nullptr;
  while (!found && gst_iterator_next(it, &v) == GST_ITERATOR_OK) {
    GstElement *e = GST_ELEMENT(g_value_get_object(&v));
    GstElementFactory *f = gst_element_get_factory(e);
    if (f && std::strcmp(GST_OBJECT_NAME(f), factory) == 0) found = GST_ELEMENT(gst_object_ref(e));
    g_value_reset(&v);
  }
  g_value_unset(&v);
  gst_iterator_free(it);
  return found;
}

// The nick of an element's enum property as it is set.
std::string enum_nick(GstElement *e, const char *property) {
  GParamSpec *ps = g_object_class_find_property(G_OBJECT_GET_CLASS(e), property);
  if (!ps || !G_IS_PARAM_SPEC_ENUM(ps)) return "?";
  gint v = 0;
  g_object_get(e, property, &v, nullptr);
  const GEnumValue *ev = g_enum_get_value(G_PARAM_SPEC_ENUM(ps)->enum_class, v);
  return ev ? ev->value_nick : "?";
}

struct Live {
  double f[3] = {0, 0, 0};
  double t[3] = {0, 0, 0};
  guint64 rendered = 0;
};

Live read_stats(GstElement *sink) {
  Live s;
  GstStructure *st = nullptr;
  if (!g_object_class_find_property(G_OBJECT_GET_CLASS(sink), "stats")) return s;  // hapticaudio
  g_object_get(sink, "stats", &st, nullptr);
  if (!st) return s;
  const char *fn[3] = {"fx", "fy", "fz"}, *tn[3] = {"tx", "ty", "tz"};
  for (int i = 0; i < 3; ++i) {
    gst_structure_get_double(st, fn[i], &s.f[i]);
    gst_structure_get_double(st, tn[i], &s.t[i]);
  }
  gst_structure_get_uint64(st, "rendered", &s.rendered);
  gst_structure_free(st);
  return s;
}

// Seconds, or "--.--" while GStreamer does not know (before preroll, a stream
// without a duration): never a made-up number.
std::string seconds(bool known, gint64 ns) {
  char b[32];
  if (!known || ns < 0) return "--.--";
  std::snprintf(b, sizeof b, "%.2f", ns / 1e9);
  return b;
}

void print_progress(const Options &o, double fmax_n, bool tty, const std::string &pos,
                    const std::string &dur, const Live &s) {
  const double f = norm(s.f);
  const int bar = static_cast<int>(std::lround(20.0 * std::min(1.0, f / std::max(fmax_n, 1e-9))));
  std::printf("%s%7s / %6s s  F = (%+6.3f, %+6.3f, %+6.3f) N  |F| %5.3f N", tty ? "\r" : "",
              pos.c_str(), dur.c_str(), s.f[0], s.f[1], s.f[2], f);
  if (o.scene->torque)
    std::printf("  T = (%+7.4f, %+7.4f, %+7.4f) N·m", s.t[0], s.t[1], s.t[2]);
  else
    std::printf("  [%-20.*s]", bar, "####################");
  std::fputs(tty ? "" : "\n", stdout);
  std::fflush(stdout);
}

// Whether the file has a video stream, as decodebin's pads (or playbin's
// stream count) say; and the media types it has.
bool has_video(const Options &o, GstElement *pipeline, Streams &streams, std::string &types) {
  if (o.playbin) {
    gint n_video = 0, n_audio = 0;
    g_object_get(pipeline, "n-video", &n_video, "n-audio", &n_audio, nullptr);
    types = n_audio > 0 ? "audio" : "";
    return n_video > 0;
  }
  std::lock_guard<std::mutex> g(streams.lock);
  types = either(streams.types);
  return streams.video;
}

// The sentence for a file that yields no video frame.
std::string no_video_reason(const Options &o, GstElement *pipeline, Streams &streams) {
  {
    std::lock_guard<std::mutex> g(streams.lock);
    if (!streams.missing.empty())
      return "could not decode '" + o.file + "': GStreamer has no " + streams.missing[0] +
             " (a plugin is missing)";
  }
  std::string types;
  if (!has_video(o, pipeline, streams, types))
    return "'" + o.file + "' has no video stream" + (types.empty() ? "" : " (only " + types + ")");
  return "could not decode a video frame from '" + o.file + "' (the file is truncated or damaged)";
}

}  // namespace

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  Options o = parse_args(argc, argv);
  check_elements(o);
  if (o.print_filter) {
    std::printf("%s\n", playbin_filter(o).c_str());
    return 0;
  }
  const std::string description = describe_pipeline(o);
  if (o.print_pipeline) {
    std::printf("%s\n", description.c_str());
    return 0;
  }
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch(description.c_str(), &err);
  if (!pipeline || err) {
    std::fprintf(stderr, "hapticplay: could not build the pipeline: %s\n",
                 err ? err->message : "unknown error");
    std::fprintf(stderr, "  (%s)\n", description.c_str());
    if (err) g_error_free(err);
    if (pipeline) gst_object_unref(pipeline);
    return 1;
  }
  // In playbin the chain is the video-filter, added to the pipeline only when
  // the stream is set up: find its elements there.
  GstElement *chain = nullptr;
  if (o.playbin) g_object_get(pipeline, "video-filter", &chain, nullptr);
  GstBin *chain_bin = GST_BIN(chain ? chain : pipeline);
  GstElement *sink = gst_bin_get_by_name(chain_bin, "haptic");
  GstElement *gain = find_by_factory(chain_bin, "gaincontrol");
  Felt felt;
  GstPad *sink_pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(sink_pad, GST_PAD_PROBE_TYPE_BUFFER, on_sink_buffer, &felt, nullptr);
  gst_object_unref(sink_pad);
  Streams streams;
  if (GstElement *decode = o.playbin ? nullptr : find_by_factory(GST_BIN(pipeline), "decodebin")) {
    g_signal_connect(decode, "pad-added", G_CALLBACK(on_decoded_pad), &streams);
    gst_object_unref(decode);
  }
  // The law and its fmax as the element has them: the user's, else its defaults.
  double fmax_n = 0.0;
  g_object_get(gain ? gain : sink, "fmax", &fmax_n, nullptr);  // --track: no gaincontrol

  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  const bool tty = isatty(STDOUT_FILENO) && !o.quiet;
  if (!o.quiet) {
    std::printf("hapticplay: %s, %s scene, %s law, device %s", o.file.c_str(), o.scene->name,
                gain ? enum_nick(gain, "method").c_str() : "recorded", o.device.c_str());
    if (!o.roi_mode.empty()) std::printf(", region %s", o.roi_mode.c_str());
    if (GstElement *pose = find_by_factory(chain_bin, "posit-pose")) {
      std::printf(", pose by %s", enum_nick(pose, "method").c_str());
      gst_object_unref(pose);
    }
    std::printf("%s%s\n", o.overlay ? ", overlay" : "", o.playbin ? ", in playbin" : "");
    std::fflush(stdout);
  }
  // A failure here also posts an error on the bus, which says why.
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipeline);
  int rc = 0;
  std::string input_error;  // a file that yields no video: exit 2 with this
  gint64 last_line_ns = 0;
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered(
        bus, 100 * GST_MSECOND,
        static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_WARNING |
                                    GST_MESSAGE_ELEMENT));
    if (msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ELEMENT) {
      if (gst_is_missing_plugin_message(msg)) {
        gchar *what = gst_missing_plugin_message_get_description(msg);
        std::lock_guard<std::mutex> g(streams.lock);
        streams.missing.push_back(what ? what : "decoder");
        g_free(what);
      }
      gst_message_unref(msg);
      continue;
    }
    if (msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_WARNING) {
      GError *w = nullptr;
      gst_message_parse_warning(msg, &w, nullptr);
      // decodebin could not link a pad of a stream that is not video (the
      // sound of a film: hapticplay plays no sound). Without any video, the
      // file has none to feel.
      const bool unlinked = g_error_matches(w, GST_CORE_ERROR, GST_CORE_ERROR_PAD) ||
                            std::strstr(w->message, "elayed linking") != nullptr;
      bool video_seen;
      {
        std::lock_guard<std::mutex> g(streams.lock);
        video_seen = streams.video;
      }
      if (unlinked && !o.playbin && !video_seen) {
        input_error = no_video_reason(o, pipeline, streams);
      } else if (!unlinked) {
        std::fprintf(stderr, "%shapticplay: warning from %s: %s\n", tty ? "\n" : "",
                     GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), w->message);
      }
      g_error_free(w);
      gst_message_unref(msg);
      if (!input_error.empty()) break;
      continue;
    }
    if (msg && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_error(msg, &e, &dbg);
      bool missing;
      {
        std::lock_guard<std::mutex> g(streams.lock);
        missing = !streams.missing.empty();
      }
      if (g_error_matches(e, GST_STREAM_ERROR, GST_STREAM_ERROR_TYPE_NOT_FOUND))
        input_error = "'" + o.file +
                      "' is not a video file: GStreamer cannot tell what it holds (" + e->message +
                      ")";
      else if (missing || g_error_matches(e, GST_STREAM_ERROR, GST_STREAM_ERROR_CODEC_NOT_FOUND))
        input_error = no_video_reason(o, pipeline, streams);
      else if (g_error_matches(e, GST_STREAM_ERROR, GST_STREAM_ERROR_DECODE) ||
               g_error_matches(e, GST_STREAM_ERROR, GST_STREAM_ERROR_DEMUX))
        input_error = "could not decode '" + o.file + "': " + e->message;
      std::string types;
      if (input_error.empty() && felt.count() == 0 && !has_video(o, pipeline, streams, types))
        input_error = no_video_reason(o, pipeline, streams);
      if (input_error.empty()) {
        std::fprintf(stderr, "%shapticplay: error from %s: %s\n", tty ? "\n" : "",
                     GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), e->message);
        if (dbg) std::fprintf(stderr, "  (%s)\n", dbg);
        rc = 1;
      }
      g_error_free(e);
      g_free(dbg);
      gst_message_unref(msg);
      break;
    }
    if (msg) {  // EOS
      gst_message_unref(msg);
      if (felt.count() == 0) input_error = no_video_reason(o, pipeline, streams);
      break;
    }
    if (interrupted) {
      std::printf("%shapticplay: interrupted, force to zero\n", tty ? "\n" : "");
      rc = 130;
      break;
    }
    const Live s = read_stats(sink);
    gint64 pos = -1, dur = -1;
    const bool pos_known = gst_element_query_position(pipeline, GST_FORMAT_TIME, &pos);
    const bool dur_known = gst_element_query_duration(pipeline, GST_FORMAT_TIME, &dur) && dur > 0;
    const gint64 now = g_get_monotonic_time() * 1000;
    if (!o.quiet && (tty || now - last_line_ns > GST_SECOND)) {
      last_line_ns = now;
      print_progress(o, fmax_n, tty, seconds(pos_known, pos), seconds(dur_known, dur), s);
    }
  }
  // NULL stops the sink, which brings the force to zero first; the probe has
  // seen its last buffer when it returns.
  gst_element_set_state(pipeline, GST_STATE_NULL);
  if (!input_error.empty()) {
    std::fprintf(stderr, "%shapticplay: %s\n", tty ? "\n" : "", input_error.c_str());
    rc = 2;
  }
  const Live end = read_stats(sink);
  if (!o.quiet && rc != 2) {
    std::lock_guard<std::mutex> g(felt.lock);
    std::printf("%shapticplay: %" G_GUINT64_FORMAT " frames rendered, |F| max %.3f N, mean %.3f N",
                tty ? "\n" : "", end.rendered ? end.rendered : felt.frames, felt.max_force_n,
                felt.frames ? felt.sum_force_n / felt.frames : 0.0);
    if (o.scene->torque) std::printf(", |T| max %.4f N·m", felt.max_torque_nm);
    const std::string record = !o.device_location.empty() ? o.device_location
                               : o.given("--record")      ? o.given("--record")->value
                                                          : "";
    std::printf("%s%s\n", record.empty() ? "" : ", forces in ", record.c_str());
  }
  gst_object_unref(bus);
  if (gain) gst_object_unref(gain);
  gst_object_unref(sink);
  if (chain) gst_object_unref(chain);
  gst_object_unref(pipeline);
  return rc;
}
