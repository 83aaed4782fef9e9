// A force-feedback input device (/dev/input/eventN) emulated under
// umockdev: the sysfs entry and node come from the testbed, and
// "handle-ioctl" / "handle-write" handlers answer the evdev calls a
// force-feedback client makes (EVIOCGBIT(EV_FF), EVIOCGEFFECTS, EVIOCGNAME,
// EVIOCSFF, EVIOCRMFF, and write() of EV_FF play/stop, FF_GAIN,
// FF_AUTOCENTER) the way drivers/input/ff-core.c does: ids assigned on
// upload, an update must name an uploaded id, erase frees it. Every call is
// logged with its time. Knob: unplugged (every call answers ENODEV, as the
// kernel does for a removed device; its effects are gone).
// Include in one test source; run it under umockdev-wrapper.
#pragma once

#include <gtest/gtest.h>
#include <linux/input.h>
#include <sys/ioctl.h>
#include <umockdev.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace haptic::evdev::fake {

struct Upload {
  std::chrono::steady_clock::time_point at;
  ff_effect effect;  // as uploaded, id assigned
};

struct FakeFf {
  std::string name = "Fake Force Joystick";
  bool constant = true, rumble = true, gain = true, autocenter = true;
  int max_effects = 16;

  std::mutex mutex;
  std::vector<Upload> uploads;
  std::map<int, ff_effect> effects;  // uploaded, by id
  std::set<int> playing;             // ids playing
  std::vector<int> gains, autocenters;
  int erased = 0;
  std::atomic<bool> unplugged{false};

  // Under the lock, a copy.
  template <typename F>
  auto with(F f) {
    std::lock_guard<std::mutex> lock(mutex);
    return f(*this);
  }
};

inline unsigned long ioc_base(unsigned long request) {
  return request & ~(static_cast<unsigned long>(_IOC_SIZEMASK) << _IOC_SIZESHIFT);
}

inline void set_bit(uint8_t *bytes, int n) {
  bytes[n / 8] |= static_cast<uint8_t>(1u << (n % 8));
}

inline gboolean on_ioctl(UMockdevIoctlBase *, UMockdevIoctlClient *client, gpointer user_data) {
  auto *dev = static_cast<FakeFf *>(user_data);
  const gulong request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData *arg = umockdev_ioctl_client_get_arg(client);
  auto done = [&](long result, int err) { umockdev_ioctl_client_complete(client, result, err); };
  if (dev->unplugged.load()) {
    done(-1, ENODEV);
    return TRUE;
  }
  const unsigned size = _IOC_SIZE(request);
  if (ioc_base(request) == ioc_base(EVIOCGBIT(EV_FF, 0))) {
    UMockdevIoctlData *d = umockdev_ioctl_data_resolve(arg, 0, size, nullptr);
    auto *bytes = reinterpret_cast<uint8_t *>(d->data);
    std::memset(bytes, 0, size);
    if (size * 8 >= FF_CNT) {
      if (dev->constant) set_bit(bytes, FF_CONSTANT);
      if (dev->rumble) set_bit(bytes, FF_RUMBLE);
      if (dev->gain) set_bit(bytes, FF_GAIN);
      if (dev->autocenter) set_bit(bytes, FF_AUTOCENTER);
    }
    done(static_cast<long>(size), 0);
    g_object_unref(d);
  } else if (ioc_base(request) == ioc_base(EVIOCGNAME(0))) {
    UMockdevIoctlData *d = umockdev_ioctl_data_resolve(arg, 0, size, nullptr);
    const std::size_t n = std::min<std::size_t>(size, dev->name.size() + 1);
    std::memcpy(d->data, dev->name.c_str(), n);
    done(static_cast<long>(n), 0);
    g_object_unref(d);
  } else if (request == EVIOCGEFFECTS) {
    UMockdevIoctlData *d = umockdev_ioctl_data_resolve(arg, 0, sizeof(int), nullptr);
    std::memcpy(d->data, &dev->max_effects, sizeof(int));
    done(0, 0);
    g_object_unref(d);
  } else if (request == EVIOCSFF) {
    UMockdevIoctlData *d = umockdev_ioctl_data_resolve(arg, 0, sizeof(ff_effect), nullptr);
    auto *e = reinterpret_cast<ff_effect *>(d->data);
    std::lock_guard<std::mutex> lock(dev->mutex);
    const bool supported =
        (e->type == FF_CONSTANT && dev->constant) || (e->type == FF_RUMBLE && dev->rumble);
    if (!supported) {
      done(-1, EINVAL);
    } else if (e->id == -1) {
      int id = 0;
      while (dev->effects.count(id)) ++id;
      if (id >= dev->max_effects) {
        done(-1, ENOSPC);
      } else {
        e->id = static_cast<__s16>(id);
        dev->effects[id] = *e;
        dev->uploads.push_back(Upload{std::chrono::steady_clock::now(), *e});
        done(0, 0);
      }
    } else if (!dev->effects.count(e->id) || dev->effects[e->id].type != e->type) {
      done(-1, EINVAL);
    } else {
      dev->effects[e->id] = *e;
      dev->uploads.push_back(Upload{std::chrono::steady_clock::now(), *e});
      done(0, 0);
    }
    g_object_unref(d);
  } else if (request == EVIOCRMFF) {
    int id = 0;
    std::memcpy(&id, arg->data, sizeof id);  // the argument itself, not a pointer
    std::lock_guard<std::mutex> lock(dev->mutex);
    if (!dev->effects.count(id)) {
      done(-1, EINVAL);
    } else {
      dev->effects.erase(id);
      dev->playing.erase(id);
      ++dev->erased;
      done(0, 0);
    }
  } else {
    done(-1, ENOTTY);
  }
  return TRUE;
}

inline gboolean on_write(UMockdevIoctlBase *, UMockdevIoctlClient *client, gpointer user_data) {
  auto *dev = static_cast<FakeFf *>(user_data);
  UMockdevIoctlData *arg = umockdev_ioctl_client_get_arg(client);
  if (dev->unplugged.load()) {
    umockdev_ioctl_client_complete(client, -1, ENODEV);
    return TRUE;
  }
  const std::size_t len = arg->data_len ? arg->data_len : sizeof(input_event);
  long written = 0;
  std::lock_guard<std::mutex> lock(dev->mutex);
  for (std::size_t off = 0; off + sizeof(input_event) <= len; off += sizeof(input_event)) {
    input_event ev;
    std::memcpy(&ev, reinterpret_cast<uint8_t *>(arg->data) + off, sizeof ev);
    if (ev.type != EV_FF) {
      umockdev_ioctl_client_complete(client, -1, EINVAL);
      return TRUE;
    }
    if (ev.code == FF_GAIN) {
      dev->gains.push_back(ev.value);
    } else if (ev.code == FF_AUTOCENTER) {
      dev->autocenters.push_back(ev.value);
    } else if (dev->effects.count(ev.code)) {
      if (ev.value)
        dev->playing.insert(ev.code);
      else
        dev->playing.erase(ev.code);
    } else {
      umockdev_ioctl_client_complete(client, -1, EINVAL);
      return TRUE;
    }
    written += sizeof(input_event);
  }
  umockdev_ioctl_client_complete(client, written, 0);
  return TRUE;
}

// One emulated node: /dev/input/event<n>.
inline std::string device_record(int n) {
  const std::string id = std::to_string(n);
  return "P: /devices/virtual/input/input" + id + "/event" + id + "\nN: input/event" + id +
         "\nE: SUBSYSTEM=input\nE: DEVNAME=/dev/input/event" + id +
         "\nE: ID_INPUT=1\nE: ID_INPUT_JOYSTICK=1\n";
}

class FakeFfTestbed {
 public:
  FakeFfTestbed() : testbed_(umockdev_testbed_new()) {}
  ~FakeFfTestbed() {
    for (auto &h : handlers_) {
      umockdev_testbed_detach_ioctl(testbed_, h.first.c_str(), nullptr);
      g_object_unref(h.second);
    }
    g_object_unref(testbed_);
  }
  static bool available() { return umockdev_in_mock_environment(); }
  // Adds /dev/input/event<n> answered by `dev` (which must outlive this).
  std::string add(int n, FakeFf *dev) {
    GError *error = nullptr;
    EXPECT_TRUE(umockdev_testbed_add_from_string(testbed_, device_record(n).c_str(), &error))
        << (error ? error->message : "");
    const std::string node = "/dev/input/event" + std::to_string(n);
    UMockdevIoctlBase *h = umockdev_ioctl_base_new();
    g_signal_connect(h, "handle-ioctl", G_CALLBACK(on_ioctl), dev);
    g_signal_connect(h, "handle-write", G_CALLBACK(on_write), dev);
    EXPECT_TRUE(umockdev_testbed_attach_ioctl(testbed_, node.c_str(), h, &error))
        << (error ? error->message : "");
    handlers_.emplace_back(node, h);
    return node;
  }

 private:
  UMockdevTestbed *testbed_;
  std::vector<std::pair<std::string, UMockdevIoctlBase *>> handlers_;
};

}  // namespace haptic::evdev::fake
