// FfDevice and FfRenderer against a force-feedback node emulated under
// umockdev (tests/common/fake_evdev_ff.h): capabilities, one effect id
// uploaded and updated, play, stop and erase, gain and autocentre restored,
// discovery, unplug, and the update rate. Permission denied is the kernel's
// own answer on a real file the process may not open.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "evdev/ff_device.h"
#include "evdev/ff_renderer.h"
#include "fake_evdev_ff.h"

namespace evdev = haptic::evdev;
using evdev::fake::FakeFf;
using evdev::fake::FakeFfTestbed;

namespace {

class FfDeviceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bed_ = std::make_unique<FakeFfTestbed>();
    if (!FakeFfTestbed::available()) GTEST_SKIP() << "not under umockdev-wrapper";
  }
  std::unique_ptr<FakeFfTestbed> bed_;
};

// Waits up to 2 s for `pred`.
template <typename P>
bool eventually(P pred) {
  for (int i = 0; i < 200; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

}  // namespace

TEST_F(FfDeviceTest, CapabilitiesOneIdPlayStopEraseRestore) {
  FakeFf fake;
  const std::string node = bed_->add(5, &fake);
  evdev::FfError error;
  {
    auto dev = evdev::FfDevice::open(node, &error);
    ASSERT_TRUE(dev) << error.message;
    EXPECT_TRUE(dev->caps().constant);
    EXPECT_TRUE(dev->caps().rumble);
    EXPECT_EQ(dev->caps().max_effects, 16);
    EXPECT_EQ(dev->caps().name, fake.name);
    ASSERT_TRUE(dev->set_gain(0x8000, &error)) << error.message;
    ASSERT_TRUE(dev->set_autocenter(0, &error)) << error.message;
    ASSERT_TRUE(dev->upload(evdev::constant_effect(0.5, 0, 1), &error)) << error.message;
    const int id = dev->effect_id();
    EXPECT_GE(id, 0);
    ASSERT_TRUE(dev->upload(evdev::constant_effect(0, 0.7, 1), &error)) << error.message;
    EXPECT_EQ(dev->effect_id(), id);  // updated in place
    ASSERT_TRUE(dev->play(true, &error));
    fake.with([&](FakeFf &f) {
      EXPECT_EQ(f.uploads.size(), 2u);
      EXPECT_EQ(f.effects.size(), 1u);
      EXPECT_EQ(f.playing.count(id), 1u);
      EXPECT_EQ(f.effects[id].direction, 0x8000);
      EXPECT_EQ(f.gains.back(), 0x8000);
      EXPECT_EQ(f.autocenters.back(), 0);
      return 0;
    });
    ASSERT_TRUE(dev->play(false, &error));
    EXPECT_TRUE(fake.with([](FakeFf &f) { return f.playing.empty(); }));
  }  // the destructor erases and restores
  fake.with([](FakeFf &f) {
    EXPECT_TRUE(f.effects.empty());
    EXPECT_EQ(f.erased, 1);
    EXPECT_EQ(f.gains.back(), 0xFFFF);
    EXPECT_EQ(f.autocenters.back(), 0xFFFF);
    return 0;
  });
}

TEST_F(FfDeviceTest, AutoPrefersConstantThenRumbleAndMatchesName) {
  FakeFf rumble_pad, stick;
  rumble_pad.constant = false;
  rumble_pad.name = "Fake Rumble Pad";
  stick.name = "Fake Force Stick";
  bed_->add(3, &rumble_pad);
  bed_->add(7, &stick);
  evdev::FfError error;
  EXPECT_EQ(evdev::find_ff_device("", &error), "/dev/input/event7");
  EXPECT_EQ(evdev::find_ff_device("rumble", &error), "/dev/input/event3");
  EXPECT_EQ(evdev::find_ff_device("wheel", &error), "");
  EXPECT_NE(error.message.find("whose name contains 'wheel'"), std::string::npos) << error.message;
}

TEST_F(FfDeviceTest, UnplugAnswersEnodev) {
  FakeFf fake;
  const std::string node = bed_->add(5, &fake);
  evdev::FfError error;
  auto dev = evdev::FfDevice::open(node, &error);
  ASSERT_TRUE(dev);
  ASSERT_TRUE(dev->upload(evdev::constant_effect(0.5, 0, 1), &error));
  fake.unplugged = true;
  EXPECT_FALSE(dev->upload(evdev::constant_effect(0.6, 0, 1), &error));
  EXPECT_EQ(error.err, ENODEV);
  EXPECT_NE(error.message.find("unplugged"), std::string::npos) << error.message;
  EXPECT_TRUE(dev->failed_unplugged());
}

// The renderer: uploads at most update_rate_hz, the newest target wins, a
// zero target stops at once, stop() erases and restores.
TEST_F(FfDeviceTest, RendererBoundsTheUpdateRateAndStopsClean) {
  FakeFf fake;
  const std::string node = bed_->add(5, &fake);
  evdev::FfError error;
  auto dev = evdev::FfDevice::open(node, &error);
  ASSERT_TRUE(dev);
  evdev::FfRendererConfig cfg;
  cfg.update_rate_hz = 50;
  cfg.fmax_n = 2.0;
  evdev::FfRenderer r(std::move(dev), cfg);
  ASSERT_TRUE(r.start(&error)) << error.message;
  const auto t0 = std::chrono::steady_clock::now();
  // 1 kHz of distinct targets for 0.5 s.
  double f[3] = {0, 0, 0};
  for (int i = 0; i < 500; ++i) {
    f[0] = 1.5 * std::cos(i * 0.05);
    f[1] = 1.5 * std::sin(i * 0.05);
    r.set_target(f, i * 1000000LL);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The last target arrives.
  ASSERT_TRUE(eventually([&] {
    return fake.with([&](FakeFf &x) {
      return !x.uploads.empty() &&
             x.uploads.back().effect.direction == evdev::direction_word(f[0], f[1]);
    });
  }));
  // The node logs an upload before the worker counts it: wait for both.
  const size_t n = fake.with([](FakeFf &x) { return x.uploads.size(); });
  ASSERT_TRUE(eventually([&] { return r.stats().uploads == n; }));
  const evdev::FfStats st = r.stats();
  std::printf("50 Hz limit: %zu uploads in %.3f s, min interval %.3f ms\n", n, elapsed_s,
              st.min_upload_interval_ns * 1e-6);
  EXPECT_LE(static_cast<double>(n), elapsed_s * 50 + 2);
  EXPECT_GE(st.min_upload_interval_ns, 20000000);
  EXPECT_GT(n, 10u);  // it does update
  EXPECT_TRUE(fake.with([](FakeFf &x) { return x.playing.size() == 1; }));
  // Zero: stopped at once, still uploaded.
  const double zero[3] = {0, 0, 0};
  r.set_target(zero, 600000000LL);
  ASSERT_TRUE(eventually([&] { return fake.with([](FakeFf &x) { return x.playing.empty(); }); }));
  EXPECT_EQ(fake.with([](FakeFf &x) { return x.effects.size(); }), 1u);
  r.stop();
  fake.with([](FakeFf &x) {
    EXPECT_TRUE(x.effects.empty());
    EXPECT_TRUE(x.playing.empty());
    EXPECT_EQ(x.autocenters.front(), 0);
    EXPECT_EQ(x.autocenters.back(), 0xFFFF);
    return 0;
  });
}

// Rumble: the strong motor is |F|/fmax, the weak one follows fast changes.
TEST_F(FfDeviceTest, RumbleStrongIsMagnitudeWeakIsChange) {
  FakeFf fake;
  fake.constant = false;
  const std::string node = bed_->add(5, &fake);
  evdev::FfError error;
  auto dev = evdev::FfDevice::open(node, &error);
  ASSERT_TRUE(dev);
  evdev::FfRendererConfig cfg;
  cfg.mode = evdev::FfMode::kRumble;
  evdev::FfRenderer r(std::move(dev), cfg);
  ASSERT_TRUE(r.start(&error));
  const double a[3] = {0.3, 0.4, 0};  // |F| 0.5 N
  r.set_target(a, 0);
  ASSERT_TRUE(eventually([&] { return fake.with([](FakeFf &x) { return !x.uploads.empty(); }); }));
  fake.with([](FakeFf &x) {
    EXPECT_EQ(x.uploads.back().effect.u.rumble.strong_magnitude, std::lround(0.5 * 65535));
    EXPECT_EQ(x.uploads.back().effect.u.rumble.weak_magnitude, 0);
    return 0;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const double b[3] = {0.6, 0.8, 0};  // |F| 1 N, 0.5 N more in 40 ms: faster than fmax/0.1 s
  r.set_target(b, 40000000);
  ASSERT_TRUE(
      eventually([&] { return fake.with([](FakeFf &x) { return x.uploads.size() == 2; }); }));
  fake.with([](FakeFf &x) {
    EXPECT_EQ(x.uploads.back().effect.u.rumble.strong_magnitude, 65535);
    EXPECT_EQ(x.uploads.back().effect.u.rumble.weak_magnitude, 65535);
    return 0;
  });
}

// EACCES is the kernel's on a node this process may not open; the sentence
// names the input group and the uaccess rule.
TEST(FfDevicePermission, EaccesNamesTheFix) {
  char path[] = "/tmp/ff_eacces_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  ASSERT_EQ(chmod(path, 0), 0);
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(pipefd[0]);
    // Root passes any mode: drop to nobody first.
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
    evdev::FfError error;
    auto dev = evdev::FfDevice::open(path, &error);
    const std::string out = std::to_string(error.err) + "|" + error.message;
    if (write(pipefd[1], out.data(), out.size()) < 0) _exit(4);
    _exit(dev ? 1 : 0);
  }
  close(pipefd[1]);
  std::string got;
  char buf[1024];
  ssize_t n;
  while ((n = read(pipefd[0], buf, sizeof buf)) > 0) got.append(buf, static_cast<size_t>(n));
  close(pipefd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  unlink(path);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << got;
  EXPECT_EQ(got.substr(0, got.find('|')), std::to_string(EACCES)) << got;
  EXPECT_NE(got.find("'input' group"), std::string::npos) << got;
  EXPECT_NE(got.find("uaccess"), std::string::npos) << got;
}
