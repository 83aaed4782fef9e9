// Our files through the MPEG reference software's Encoder and Decoder
// (MPEGGroup/HapticReferenceSoftware, built outside this tree), for a 10 s
// track and one longer than 70 s, both with torque:
//  - our .hjif → Encoder (its .hjif rewrite) and → Encoder -b → .hmpg (its
//    MIHS stream) → Decoder → .hjif, read back with our reader;
//  - our .hmpg → Decoder → .hjif (the reference reads our binary);
//  - our writer with Quantisation::Truncate gives its Encoder's .hmpg byte
//    for byte;
//  - its Encoder's .hmpg read by our reader.
// Every keyframe position exact, every amplitude within one 8-bit step
// (2/255 of full scale). Finds the binaries in $HJIF_REFERENCE_DIR (a cmake
// build tree: source/Encoder/Encoder, source/Decoder/Decoder, or the two side
// by side); without them it says so and exits 77 (skipped).
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hjif/hjif.h"

using namespace haptic::hjif;

namespace {

bool executable(const std::string &p) {
  return access(p.c_str(), X_OK) == 0;
}

std::string find_tool(const std::string &dir, const std::string &name) {
  for (const std::string &p : {dir + "/source/" + name + "/" + name, dir + "/" + name})
    if (executable(p)) return p;
  return "";
}

int run(const std::vector<std::string> &argv, const std::string &log) {
  std::string cmd;
  for (const std::string &a : argv) cmd += "'" + a + "' ";
  cmd += ">>'" + log + "' 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::vector<Sample> track(int64_t duration_ms) {
  std::vector<Sample> s;
  for (int64_t t = 0; t <= duration_ms; t += 40) {
    const double u = double(t) * 1e-3;
    Sample x;
    x.t_ms = t;
    x.force_n = {{3.9 * std::cos(u), 3.9 * std::sin(1.3 * u), -2.0 * std::sin(0.4 * u)}};
    x.torque_nm = {{0.0, 0.1, 0.45 * std::cos(2.0 * u)}};
    s.push_back(x);
  }
  return s;
}

// Compares a's and b's keyframes, perception by perception, channel by
// channel, on the absolute time line; returns the failures.
int compare(const Experience &a, const Experience &b, const char *what, double *worst_steps) {
  int bad = 0;
  if (a.perceptions.size() != b.perceptions.size()) {
    std::printf("%s: %zu perceptions, expected %zu\n", what, b.perceptions.size(),
                a.perceptions.size());
    return 1;
  }
  for (size_t p = 0; p < a.perceptions.size(); ++p) {
    const auto &pa = a.perceptions[p], &pb = b.perceptions[p];
    if (pa.channels.size() != pb.channels.size()) {
      std::printf("%s: perception %zu has %zu channels, expected %zu\n", what, p,
                  pb.channels.size(), pa.channels.size());
      return bad + 1;
    }
    for (size_t c = 0; c < pa.channels.size(); ++c) {
      std::vector<std::pair<int64_t, double>> ka, kb;
      for (const auto *ch : {&pa.channels[c], &pb.channels[c]})
        for (const Band &band : ch->bands)
          for (const Effect &f : band.effects)
            for (const Keyframe &k : f.keyframes)
              (ch == &pa.channels[c] ? ka : kb)
                  .emplace_back(int64_t(f.position) + k.relative_position, k.amplitude);
      if (ka.size() != kb.size()) {
        std::printf("%s: perception %zu channel %zu: %zu keyframes, expected %zu\n", what, p, c,
                    kb.size(), ka.size());
        ++bad;
        continue;
      }
      for (size_t i = 0; i < ka.size(); ++i) {
        if (ka[i].first != kb[i].first) {
          if (bad++ < 5)
            std::printf("%s: perception %zu channel %zu keyframe %zu at %lld ms, expected %lld\n",
                        what, p, c, i, (long long)kb[i].first, (long long)ka[i].first);
        }
        const double steps = std::abs(ka[i].second - kb[i].second) / (2.0 / 255.0);
        *worst_steps = std::max(*worst_steps, steps);
        if (steps > 1.0 && bad++ < 5)
          std::printf("%s: perception %zu channel %zu keyframe %zu amplitude %.6f, expected %.6f\n",
                      what, p, c, i, kb[i].second, ka[i].second);
      }
    }
  }
  return bad;
}

}  // namespace

int main() {
  const char *dir = std::getenv("HJIF_REFERENCE_DIR");
  const std::string enc = dir ? find_tool(dir, "Encoder") : "";
  const std::string dec = dir ? find_tool(dir, "Decoder") : "";
  if (enc.empty() || dec.empty()) {
    std::printf(
        "reference round trip skipped: set HJIF_REFERENCE_DIR to a build of "
        "MPEGGroup/HapticReferenceSoftware (its Encoder and Decoder)%s\n",
        dir ? " — none found there" : "");
    return 77;
  }
  const std::string tmp = ::getenv("TMPDIR") ? ::getenv("TMPDIR") : "/tmp";
  const std::string log = tmp + "/hjif-reference-" + std::to_string(getpid()) + ".log";
  int failures = 0;
  for (int64_t ms : {10000, 75000}) {
    TrackOptions o;
    o.fmax_n = 4.0;
    o.tau_max_nm = 0.5;
    o.torque = true;
    const Experience ours = from_track(track(ms), o);
    const std::string base = tmp + "/hjif-ref-" + std::to_string(ms);
    std::string err;
    if (!write_file(base + ".hjif", ours, &err)) {
      std::printf("%s\n", err.c_str());
      return 1;
    }
    struct Step {
      const char *what;
      std::vector<std::string> enc_args, dec_args;
      std::string out;
    };
    const std::vector<Step> steps = {{"Encoder .hjif -> .hjif",
                                      {enc, "-f", base + ".hjif", "-o", base + ".re.hjif"},
                                      {},
                                      base + ".re.hjif"},
                                     {"Encoder -b .hjif -> .hmpg, Decoder .hmpg -> .hjif",
                                      {enc, "-f", base + ".hjif", "-o", base + ".hmpg", "-b"},
                                      {dec, "-f", base + ".hmpg", "-o", base + ".back.hjif"},
                                      base + ".back.hjif"},
                                     {"our .hmpg, Decoder .hmpg -> .hjif",
                                      {},
                                      {dec, "-f", base + ".ours.hmpg", "-o", base + ".ours.hjif"},
                                      base + ".ours.hjif"}};
    if (!write_file(base + ".ours.hmpg", ours, &err)) {
      std::printf("%s\n", err.c_str());
      return 1;
    }
    for (const Step &s : steps) {
      std::remove(s.out.c_str());
      int rc = s.enc_args.empty() ? 0 : run(s.enc_args, log);
      // Its Encoder leaves the exit code at -1 (255) after encoding a .hjif
      // input (main.cpp sets it only for the other input formats); its
      // failures are 1 (EXIT_FAILURE). 255 with the output written is success.
      const std::string encoded = s.dec_args.empty() ? s.out : s.dec_args[2];
      if (rc == 255 && access(encoded.c_str(), R_OK) == 0) rc = 0;
      if (rc == 0 && !s.dec_args.empty()) rc = run(s.dec_args, log);
      Experience back;
      if (rc != 0 || !read_file(s.out, &back, &err)) {
        std::printf("%lld ms, %s: FAILED (exit %d; %s; log %s)\n", (long long)ms, s.what, rc,
                    rc ? "" : err.c_str(), log.c_str());
        ++failures;
        continue;
      }
      double worst = 0.0;
      const int bad = compare(ours, back, s.what, &worst);
      std::printf("%lld ms, %s: %s, worst amplitude error %.3f steps of 2/255\n", (long long)ms,
                  s.what, bad ? "FAILED" : "ok, positions exact", worst);
      failures += bad;
    }
    // Our writer with the reference's quantisation: its Encoder's bytes exactly.
    {
      std::string mine, theirs_bytes;
      FILE *f = std::fopen((base + ".hmpg").c_str(), "rb");
      if (f) {
        char buf[65536];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) theirs_bytes.append(buf, n);
        std::fclose(f);
      }
      if (!write_hmpg(ours, &mine, &err, Quantisation::Truncate)) {
        std::printf("%s\n", err.c_str());
        return 1;
      }
      size_t first = 0;
      while (first < mine.size() && first < theirs_bytes.size() &&
             mine[first] == theirs_bytes[first])
        ++first;
      const bool same = mine == theirs_bytes;
      std::printf("%lld ms, our .hmpg (Quantisation::Truncate) vs the Encoder's (%zu bytes): %s",
                  (long long)ms, theirs_bytes.size(),
                  same ? "byte for byte identical\n" : "FAILED");
      if (!same) {
        std::printf(", first difference at byte %zu (ours %zu bytes)\n", first, mine.size());
        ++failures;
      }
    }
    // The reference Encoder's .hmpg read by our reader.
    Experience theirs;
    double worst = 0.0;
    if (!read_file(base + ".hmpg", &theirs, &err)) {
      std::printf("%lld ms, our reader of the Encoder's .hmpg: FAILED (%s)\n", (long long)ms,
                  err.c_str());
      ++failures;
    } else {
      const int bad = compare(ours, theirs, "our reader of the Encoder's .hmpg", &worst);
      std::printf(
          "%lld ms, our reader of the Encoder's .hmpg: %s, worst amplitude error %.3f "
          "steps of 2/255\n",
          (long long)ms, bad ? "FAILED" : "ok, positions exact", worst);
      failures += bad;
    }
  }
  return failures ? 1 : 0;
}
