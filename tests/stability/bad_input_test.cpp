// Stability catalogue, bad-input room: caps that are not video, a
// truncated and a corrupt file, malformed model files, hapticplay arguments.
// What the user needs: the pipeline ends (EOS or ERROR, never a hang: every
// run has a bus timeout), the error message names the problem, whatever was
// felt before is finite and within fmax, and the tool exits non-zero.
// (Leaks: the ASan run, tests/run.sh --sanitize, runs this suite too.)
//
// usage: stability-bad-input HAPTICGEN HAPTICPLAY
#include <glib/gstdio.h>

#include <fstream>
#include <random>
#include <sstream>

#include "stability_util.h"

namespace {

stability::GstOnce gst_once;
std::string g_hapticgen, g_hapticplay;

std::string temp_path(const std::string &name) {
  return ::testing::TempDir() + "stability_bad_" + name;
}

std::string write_text(const std::string &name, const std::string &text) {
  const std::string p = temp_path(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string read_bytes(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A 2DOF test video: the pan, rightwards.
const std::string &pan_file() {
  static const std::string path = [] {
    const std::string p = temp_path("pan.webm");
    const std::string cmd =
        g_hapticgen + " -q --scene pan --size 320x240 --frames 60 --velocity 150,0 -o " + p;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return p;
  }();
  return path;
}

stability::RunEnd run_launch(const std::string &desc, GstClockTime timeout = 30 * GST_SECOND) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
  stability::RunEnd r;
  if (!pipe) {
    r.ended = true;
    r.error = err ? err->message : "parse failed";
    if (err) g_error_free(err);
    return r;
  }
  if (err) g_error_free(err);
  r = stability::run_to_end(pipe, timeout);
  gst_object_unref(pipe);
  return r;
}

struct Rows {
  int n = 0, rightwards = 0;
};

// The force CSV of spidarsink: every row finite and within fmax.
Rows check_force_csv(const std::string &path, double fmax_n) {
  Rows r;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    double f[6];
    for (double &v : f) {
      std::getline(ss, cell, ',');
      v = std::strtod(cell.c_str(), nullptr);
      EXPECT_TRUE(std::isfinite(v)) << line;
    }
    EXPECT_LE(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), fmax_n + 1e-6) << line;
    r.rightwards += f[0] > 0.3;
    ++r.n;
  }
  return r;
}

// The 2DOF chain from `file` to spidarsink device=record.
stability::RunEnd play_2dof(const std::string &file, const std::string &csv) {
  return run_launch("filesrc location=" + file +
                    " ! decodebin ! featuretrack ! flowvelocity ! gaincontrol fmax=2 ! "
                    "spidarsink sync=false device=record location=" +
                    csv);
}

struct Exit {
  int code = -1;
  std::string output;
};

Exit run_tool(const std::vector<std::string> &argv) {
  std::vector<gchar *> args;
  for (const std::string &a : argv) args.push_back(const_cast<gchar *>(a.c_str()));
  args.push_back(nullptr);
  gchar *out = nullptr, *err = nullptr;
  gint status = 0;
  GError *error = nullptr;
  Exit e;
  if (!g_spawn_sync(nullptr, args.data(), nullptr, G_SPAWN_DEFAULT, nullptr, nullptr, &out, &err,
                    &status, &error)) {
    e.output = error->message;
    g_error_free(error);
    return e;
  }
  e.output = std::string(out ? out : "") + (err ? err : "");
  g_free(out);
  g_free(err);
  e.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return e;
}

}  // namespace

// Audio (and bytes) offered to each element: negotiation fails, the pipeline
// stops with an error saying so, nothing hangs.
TEST(BadInput, NotVideoCaps) {
  const std::string csv = temp_path("notvideo.csv");
  const std::string model = write_text("good.yml",
                                       "model_points: [[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0, "
                                       "0, 0.05]]\nimage_points: [[320, 240], [360, 240], [320, "
                                       "200], [330, 250]]\n");
  const char *const elements[] = {"featuretrack", "flowvelocity",
                                  "gaincontrol",  "hapticoverlay",
                                  "posit-pose",   "spidarsink device=record location="};  // + csv
  for (const char *caps : {"audio/x-raw,format=S16LE,rate=48000,channels=1,layout=interleaved",
                           "application/octet-stream"}) {
    for (const char *el : elements) {
      std::string element = el;
      if (element.rfind("spidarsink", 0) == 0) element += csv;
      if (element.rfind("posit-pose", 0) == 0) element += model;
      SCOPED_TRACE(std::string(caps) + " into " + element);
      const bool sink = element.rfind("spidarsink", 0) == 0;
      const std::string desc = std::string("audiotestsrc num-buffers=5 ! capsfilter caps=\"") +
                               caps + "\" ! " + element + (sink ? "" : " ! fakesink");
      // Linking fails at parse time or negotiation fails at run time: both say so.
      const stability::RunEnd end = run_launch(desc, 10 * GST_SECOND);
      EXPECT_TRUE(end.ended) << "no EOS or ERROR within 10 s";
      EXPECT_FALSE(end.eos) << "not-video caps were accepted";
      EXPECT_TRUE(end.error.find("not-negotiated") != std::string::npos ||
                  end.error.find("could not link") != std::string::npos ||
                  end.error.find("link") != std::string::npos)
          << end.error;
    }
  }
  g_unlink(csv.c_str());
  g_unlink(model.c_str());
}

// The file cut at 40 %: what was there is felt (rightwards, finite, within
// fmax), then the pipeline ends.
TEST(BadInput, TruncatedFile) {
  const std::string bytes = read_bytes(pan_file());
  ASSERT_GT(bytes.size(), 1000u);
  const std::string cut = write_text("truncated.webm", bytes.substr(0, bytes.size() * 4 / 10));
  const std::string csv = temp_path("truncated.csv");
  const stability::RunEnd end = play_2dof(cut, csv);
  EXPECT_TRUE(end.ended) << "no EOS or ERROR within 30 s";
  if (!end.eos) {
    EXPECT_FALSE(end.error.empty());
  }
  const Rows rows = check_force_csv(csv, 2.0);
  EXPECT_GT(rows.n, 5) << "nothing of the file before the cut was felt";
  EXPECT_GT(rows.rightwards, rows.n / 2);
  g_unlink(cut.c_str());
  g_unlink(csv.c_str());
}

// Corruption: random bytes over the middle of the file (decoded around, felt
// where decodable, ends); a file of random bytes and an empty file (an error
// saying the stream's type is not known).
TEST(BadInput, CorruptFile) {
  std::string bytes = read_bytes(pan_file());
  std::mt19937 rng(7);
  for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 4096 && i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(rng());
  const std::string damaged = write_text("damaged.webm", bytes);
  const std::string csv = temp_path("damaged.csv");
  stability::RunEnd end = play_2dof(damaged, csv);
  EXPECT_TRUE(end.ended) << "no EOS or ERROR within 30 s";
  const Rows rows = check_force_csv(csv, 2.0);
  EXPECT_GT(rows.n, 5);

  std::string noise(64 * 1024, '\0');
  for (char &c : noise) c = static_cast<char>(rng());
  for (const std::string &content : {noise, std::string()}) {
    const std::string junk = write_text("junk.webm", content);
    end = play_2dof(junk, csv);
    EXPECT_TRUE(end.ended);
    EXPECT_FALSE(end.eos) << "junk played to EOS";
    EXPECT_NE(end.error.find("type"), std::string::npos) << end.error;
    g_unlink(junk.c_str());
  }
  g_unlink(damaged.c_str());
  g_unlink(csv.c_str());
}

// Model files that cannot be used stop featuretrack and posit-pose at start
// with an error naming the file's problem (and the field).
TEST(BadInput, MalformedModelFile) {
  const struct {
    const char *name, *text, *want;
  } cases[] = {
      {"syntax.yml", "%YAML:1.0\nmodel_points: [[0, 0\n  image: {{{\n", "model"},
      {"three.yml",
       "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nimage_points: [[1, 2], [1, 2], [1, 2]]\n",
       "model_points: has 3 points"},
      {"nan.yml",
       "model_points: [[0, 0, 0], [1, 0, .nan], [0, 1, 0], [0, 0, 1]]\n"
       "image_points: [[1, 2], [1, 2], [1, 2], [1, 2]]\n",
       "model_points: row 1 is not finite"},
      {"rows.yml",
       "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
       "image_points: [[1, 2], [1, 2], [1, 2], [1, 2], [3, 4]]\n",
       "image_points: has 5 rows"},
      {"binary.yml",
       "\x7f"
       "ELF\x02\x01\x01\x00\x00\x00\xff\xfe",
       "model"},
      {"empty.yml", "", "model"},
  };
  for (const char *element : {"featuretrack", "posit-pose"}) {
    for (const auto &c : cases) {
      SCOPED_TRACE(std::string(element) + " " + c.name);
      const std::string path = write_text(c.name, c.text);
      const stability::RunEnd end =
          run_launch(std::string("videotestsrc num-buffers=3 ! video/x-raw,format=GRAY8 ! ") +
                         element + " model-file=" + path + " ! fakesink",
                     10 * GST_SECOND);
      EXPECT_TRUE(end.ended);
      EXPECT_FALSE(end.eos);
      EXPECT_NE(end.error.find(c.want), std::string::npos) << end.error;
      g_unlink(path.c_str());
    }
    const stability::RunEnd end =
        run_launch(std::string("videotestsrc num-buffers=3 ! video/x-raw,format=GRAY8 ! ") +
                       element + " model-file=/nonexistent/cube.yml ! fakesink",
                   10 * GST_SECOND);
    EXPECT_FALSE(end.eos);
    EXPECT_NE(end.error.find("/nonexistent/cube.yml"), std::string::npos) << end.error;
  }
}

// hapticplay with arguments it cannot use: exit code 2 and a line naming the
// argument; a file that is not a video: exit code 2 and a sentence saying so.
TEST(BadInput, HapticplayArguments) {
  ASSERT_FALSE(g_hapticplay.empty());
  const std::string &pan = pan_file();
  const struct {
    std::vector<std::string> args;
    const char *want;
  } cases[] = {
      {{}, "which video"},
      {{pan, "--scene", "4dof"}, "2dof, 3dof or 6dof"},
      {{pan, "--law", "cubic"}, "arctan or linear"},
      {{pan, "--fmax", "-1"}, "--fmax"},
      {{pan, "--fmax", "nan"}, "--fmax"},
      {{pan, "--fmax", "1e999"}, "--fmax"},
      {{pan, "--fmax"}, "needs a value"},
      {{pan, "--alpha", "x"}, "--alpha"},
      {{pan, "--device", "falcon"}, "sim, usb or record"},
      {{pan, "--device", "record:"}, "needs a file name"},
      {{pan, "--bogus"}, "unknown option"},
      {{pan, pan}, "one file at a time"},
      {{temp_path("missing.webm")}, "cannot read"},
      {{pan, "--scene", "6dof"}, "needs --model"},
      {{pan, "--scene", "3dof", "--roi", "0.5"}, "X,Y"},
      {{pan, "--scene", "3dof", "--roi", "2,2"}, "--roi"},
  };
  for (const auto &c : cases) {
    std::vector<std::string> argv = {g_hapticplay};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    std::string shown;
    for (const std::string &a : c.args) shown += a + " ";
    SCOPED_TRACE(shown);
    const Exit e = run_tool(argv);
    EXPECT_EQ(e.code, 2) << e.output;
    EXPECT_NE(e.output.find(c.want), std::string::npos) << e.output;
  }
  const std::string junk = write_text("notvideo.webm", "not a video at all");
  const Exit e = run_tool({g_hapticplay, junk, "--fast", "--no-video", "-q", "--device",
                           "record:" + temp_path("play.csv")});
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("is not a video file"), std::string::npos) << e.output;
  g_unlink(junk.c_str());
  g_unlink(temp_path("play.csv").c_str());
}

// Writes what `desc` (ending in "filesink location=") produces to `name`.
std::string encode(const std::string &name, const std::string &desc) {
  const std::string path = temp_path(name);
  const stability::RunEnd end = run_launch(desc + path, 30 * GST_SECOND);
  EXPECT_TRUE(end.eos) << desc << ": " << end.error;
  return path;
}

// Files that yield no video frame: hapticplay exits 2 with a sentence saying
// what was wrong (GStreamer's typefinding, decodebin's pads, its missing-plugin
// messages), in both its pipelines, never 0 with "0 frames rendered".
TEST(BadInput, HapticplayFileWithoutVideoFrameExitsTwoSayingWhy) {
  ASSERT_FALSE(g_hapticplay.empty());
  std::mt19937 rng(11);
  std::string noise(8 * 1024, '\0');
  for (char &c : noise) c = static_cast<char>(rng());
  const std::string truncated = read_bytes(pan_file()).substr(0, 2000);
  const std::string audio_only =
      encode("audio.wav", "audiotestsrc num-buffers=20 ! wavenc ! filesink location=");
  // DivX 5 in AVI: the container is known, a decoder for the video is not,
  // so decodebin posts missing-plugin. gst-libav's avdec_mpeg4 would decode
  // it (the report installs gst-libav for the opencv-doc clips): the tools
  // run with its rank at NONE, which decodebin does not pick (GStreamer's
  // GST_PLUGIN_FEATURE_RANK, read by gst_init).
  g_setenv("GST_PLUGIN_FEATURE_RANK", "avdec_mpeg4:NONE", TRUE);
  const std::string undecodable = encode(
      "divx.avi",
      "videotestsrc num-buffers=10 ! video/x-raw,width=64,height=48,framerate=10/1 ! jpegenc ! "
      "capssetter join=false replace=true "
      "caps=\"video/x-divx,divxversion=5,width=64,height=48,framerate=10/1\" ! avimux ! "
      "filesink location=");
  const struct {
    std::string path;
    const char *want;
  } cases[] = {
      {write_text("garbage.webm", noise), "is not a video file"},
      {write_text("empty.webm", ""), "is not a video file"},
      {write_text("text.webm", "just some words, no video\n"), "is not a video file"},
      {::testing::TempDir(), "is a directory, not a video file"},
      {write_text("cut2000.webm", truncated), "could not decode a video frame"},
      {audio_only, "has no video stream"},
      {undecodable, "could not decode"},
  };
  const std::string csv = temp_path("novideo.csv");
  for (const auto &c : cases) {
    for (const bool playbin : {false, true}) {
      SCOPED_TRACE(c.path + (playbin ? " --playbin" : ""));
      std::vector<std::string> argv = {g_hapticplay, c.path,     "--fast",
                                       "--no-video", "--device", "record:" + csv};
      if (playbin) argv.push_back("--playbin");
      const Exit e = run_tool(argv);
      EXPECT_EQ(e.code, 2) << e.output;
      EXPECT_NE(e.output.find(c.want), std::string::npos) << e.output;
      EXPECT_EQ(e.output.find("frames rendered"), std::string::npos) << e.output;
      if (c.path == undecodable) {
        EXPECT_NE(e.output.find("plugin is missing"), std::string::npos) << e.output;
      }
    }
    if (c.path != ::testing::TempDir()) g_unlink(c.path.c_str());
  }
  g_unlink(csv.c_str());
  g_unsetenv("GST_PLUGIN_FEATURE_RANK");
}

int main(int argc, char **argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 2) {
    g_hapticgen = argv[1];
    g_hapticplay = argv[2];
  }
  const int rc = RUN_ALL_TESTS();
  g_unlink(temp_path("pan.webm").c_str());
  return rc;
}
