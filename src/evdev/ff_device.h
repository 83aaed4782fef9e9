// A Linux input force-feedback device (/dev/input/eventN) on the evdev API
// of <linux/input.h>: capability query, one effect uploaded and updated in
// place, play and stop, gain and autocentre. Plain C++ on libc, no
// GStreamer. src/evdev/README.md has the conventions (direction, levels).
#pragma once

#include <linux/input.h>

#include <memory>
#include <string>
#include <vector>

namespace haptic::evdev {

// What a device can do (EVIOCGBIT(EV_FF), EVIOCGEFFECTS, EVIOCGNAME).
struct FfCapabilities {
  bool constant = false;    // FF_CONSTANT
  bool rumble = false;      // FF_RUMBLE
  bool gain = false;        // FF_GAIN
  bool autocenter = false;  // FF_AUTOCENTER
  int max_effects = 0;      // effects playable at once
  std::string name;         // the device's name, e.g. "Logitech G29 Driving Force Racing Wheel"
};

// An error of the device: the sentence for the user and the errno behind it.
struct FfError {
  int err = 0;
  std::string message;
};

// An opened event node with force feedback. Not thread-safe: one thread
// (src/evdev/ff_renderer.h's worker) does all its I/O.
class FfDevice {
 public:
  // Opens `path` read-write and reads its capabilities. nullptr with *error
  // set when it cannot be opened (EACCES names the fix) or has no force
  // feedback.
  static std::unique_ptr<FfDevice> open(const std::string &path, FfError *error);
  ~FfDevice();  // erases the effect, restores gain and autocentre, closes
  FfDevice(const FfDevice &) = delete;
  FfDevice &operator=(const FfDevice &) = delete;

  const std::string &path() const { return path_; }
  const FfCapabilities &caps() const { return caps_; }

  // EVIOCSFF: the first call uploads (id -1, the kernel assigns one), later
  // calls update the same effect by its id. The effect's type must not
  // change between calls.
  bool upload(ff_effect effect, FfError *error);
  // write() of EV_FF <id> 1 / 0: play (repeat once) or stop the effect.
  bool play(bool on, FfError *error);
  // EVIOCRMFF: erase the uploaded effect (stopping it); no-op without one.
  bool erase(FfError *error);
  // FF_GAIN 0..0xFFFF, FF_AUTOCENTER 0..0xFFFF (when the device has them).
  bool set_gain(int gain, FfError *error);
  bool set_autocenter(int strength, FfError *error);
  // Restore what the device had before we touched it, as far as the API
  // lets us (README.md: the kernel has no read-back of gain or autocentre).
  void restore();

  int effect_id() const { return effect_id_; }
  bool playing() const { return playing_; }
  bool failed_unplugged() const { return unplugged_; }

 private:
  FfDevice(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  bool write_event(int code, int value, FfError *error);
  bool fail(const char *what, FfError *error);

  int fd_ = -1;
  std::string path_;
  FfCapabilities caps_;
  int effect_id_ = -1;
  bool playing_ = false;
  bool gain_set_ = false, autocenter_set_ = false;
  bool unplugged_ = false;
};

// The event nodes of the system, /dev/input/event0, event1, ... in number
// order.
std::vector<std::string> list_event_nodes(const std::string &dir = "/dev/input");

// device=auto: the first node (in number order) whose name contains
// `name_match` (case-insensitive; empty: any) and that has FF_CONSTANT, else
// the first such with FF_RUMBLE. Empty with *error set when there is none;
// nodes that could not be opened are named in the error (a permission
// problem is the usual cause).
std::string find_ff_device(const std::string &name_match, FfError *error,
                           const std::string &dir = "/dev/input");

// The sentence for an errno of open(): EACCES names the `input` group and the
// uaccess udev rule.
std::string open_error_message(const std::string &path, int err);

}  // namespace haptic::evdev
