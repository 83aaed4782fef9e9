// src/evdev/README.md describes the calls and their order.
#include "evdev/ff_device.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace haptic::evdev {
namespace {

constexpr int kBits = 8 * sizeof(unsigned long);

bool test_bit(const unsigned long *bits, int n) {
  return (bits[n / kBits] >> (n % kBits)) & 1UL;
}

std::string lower(std::string s) {
  for (char &c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The number after "event" in a node name, or -1.
int event_number(const char *name) {
  if (std::strncmp(name, "event", 5) != 0 || !std::isdigit(static_cast<unsigned char>(name[5])))
    return -1;
  return std::atoi(name + 5);
}

}  // namespace

std::string open_error_message(const std::string &path, int err) {
  if (err == EACCES || err == EPERM)
    return "Permission denied opening " + path +
           ": add your user to the 'input' group (sudo usermod -aG input $USER, then log in "
           "again), or give the desktop user access with a udev rule, e.g. "
           "/etc/udev/rules.d/70-ff.rules: SUBSYSTEM==\"input\", KERNEL==\"event*\", "
           "ENV{ID_INPUT_JOYSTICK}==\"1\", TAG+=\"uaccess\"";
  if (err == ENOENT) return "No such input device " + path;
  return "Cannot open " + path + ": " + std::strerror(err);
}

std::unique_ptr<FfDevice> FfDevice::open(const std::string &path, FfError *error) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    *error = {err, open_error_message(path, err)};
    return nullptr;
  }
  std::unique_ptr<FfDevice> dev(new FfDevice(fd, path));
  unsigned long bits[(FF_CNT + kBits - 1) / kBits] = {};
  if (ioctl(fd, EVIOCGBIT(EV_FF, sizeof bits), bits) < 0) {
    const int err = errno;
    *error = {err, path + " has no force feedback (EVIOCGBIT(EV_FF): " + std::strerror(err) + ")"};
    return nullptr;
  }
  FfCapabilities &c = dev->caps_;
  c.constant = test_bit(bits, FF_CONSTANT);
  c.rumble = test_bit(bits, FF_RUMBLE);
  c.gain = test_bit(bits, FF_GAIN);
  c.autocenter = test_bit(bits, FF_AUTOCENTER);
  int n = 0;
  if (ioctl(fd, EVIOCGEFFECTS, &n) == 0) c.max_effects = n;
  char name[256] = {};
  if (ioctl(fd, EVIOCGNAME(sizeof name - 1), name) >= 0) c.name = name;
  if (!c.constant && !c.rumble) {
    *error = {ENOTSUP, path + " (" + c.name + ") has neither FF_CONSTANT nor FF_RUMBLE"};
    return nullptr;
  }
  if (c.max_effects < 1) {
    *error = {ENOTSUP, path + " (" + c.name + ") plays no effect (EVIOCGEFFECTS is 0)"};
    return nullptr;
  }
  return dev;
}

FfDevice::~FfDevice() {
  if (fd_ < 0) return;
  if (!unplugged_) {
    FfError ignored;
    erase(&ignored);
    restore();
  }
  ::close(fd_);
}

bool FfDevice::fail(const char *what, FfError *error) {
  const int err = errno;
  if (err == ENODEV) unplugged_ = true;
  *error = {err, err == ENODEV ? path_ + " was unplugged (" + what + ": ENODEV)"
                               : path_ + ": " + what + ": " + std::strerror(err)};
  return false;
}

bool FfDevice::upload(ff_effect effect, FfError *error) {
  effect.id = static_cast<__s16>(effect_id_);
  if (ioctl(fd_, EVIOCSFF, &effect) < 0) return fail("EVIOCSFF", error);
  effect_id_ = effect.id;
  return true;
}

bool FfDevice::write_event(int code, int value, FfError *error) {
  input_event ev{};
  ev.type = EV_FF;
  ev.code = static_cast<__u16>(code);
  ev.value = value;
  const ssize_t n = ::write(fd_, &ev, sizeof ev);
  if (n != static_cast<ssize_t>(sizeof ev)) {
    if (n >= 0) errno = EIO;
    return fail("write EV_FF", error);
  }
  return true;
}

bool FfDevice::play(bool on, FfError *error) {
  if (effect_id_ < 0) return true;
  if (!write_event(effect_id_, on ? 1 : 0, error)) return false;
  playing_ = on;
  return true;
}

bool FfDevice::erase(FfError *error) {
  if (effect_id_ < 0) return true;
  if (playing_ && !play(false, error)) return false;
  if (ioctl(fd_, EVIOCRMFF, effect_id_) < 0) return fail("EVIOCRMFF", error);
  effect_id_ = -1;
  return true;
}

bool FfDevice::set_gain(int gain, FfError *error) {
  if (!caps_.gain) return true;
  if (!write_event(FF_GAIN, std::clamp(gain, 0, 0xFFFF), error)) return false;
  gain_set_ = true;
  return true;
}

bool FfDevice::set_autocenter(int strength, FfError *error) {
  if (!caps_.autocenter) return true;
  if (!write_event(FF_AUTOCENTER, std::clamp(strength, 0, 0xFFFF), error)) return false;
  autocenter_set_ = true;
  return true;
}

void FfDevice::restore() {
  FfError ignored;
  // The kernel starts every device at full gain (ff-core) and the drivers
  // that centre do so at full strength: that is what we put back.
  if (gain_set_ && write_event(FF_GAIN, 0xFFFF, &ignored)) gain_set_ = false;
  if (autocenter_set_ && write_event(FF_AUTOCENTER, 0xFFFF, &ignored)) autocenter_set_ = false;
}

std::vector<std::string> list_event_nodes(const std::string &dir) {
  std::vector<std::pair<int, std::string>> found;
  if (DIR *d = opendir(dir.c_str())) {
    while (const dirent *e = readdir(d)) {
      const int n = event_number(e->d_name);
      if (n >= 0) found.emplace_back(n, dir + "/" + e->d_name);
    }
    closedir(d);
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto &f : found) out.push_back(std::move(f.second));
  return out;
}

std::string find_ff_device(const std::string &name_match, FfError *error, const std::string &dir) {
  std::string first_rumble, refused;
  int refused_err = 0;
  const std::string want = lower(name_match);
  for (const std::string &node : list_event_nodes(dir)) {
    const int fd = ::open(node.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      if (errno == EACCES || errno == EPERM) {
        refused += (refused.empty() ? "" : ", ") + node;
        refused_err = errno;
      }
      continue;
    }
    unsigned long bits[(FF_CNT + kBits - 1) / kBits] = {};
    char name[256] = {};
    const bool ff = ioctl(fd, EVIOCGBIT(EV_FF, sizeof bits), bits) >= 0;
    ioctl(fd, EVIOCGNAME(sizeof name - 1), name);
    ::close(fd);
    if (!ff || (!want.empty() && lower(name).find(want) == std::string::npos)) continue;
    if (test_bit(bits, FF_CONSTANT)) return node;
    if (test_bit(bits, FF_RUMBLE) && first_rumble.empty()) first_rumble = node;
  }
  if (!first_rumble.empty()) return first_rumble;
  std::string msg = "No force-feedback input device (FF_CONSTANT or FF_RUMBLE) in " + dir;
  if (!name_match.empty()) msg += " whose name contains '" + name_match + "'";
  if (!refused.empty())
    msg += "; permission denied on " + refused + ": " +
           open_error_message("them", refused_err)
               .substr(std::strlen("Permission denied opening them: "));
  *error = {refused.empty() ? ENODEV : refused_err, msg};
  return "";
}

}  // namespace haptic::evdev
