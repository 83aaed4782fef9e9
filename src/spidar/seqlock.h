// A sequence lock for handing small trivially copyable values between threads
// without blocking the reader's side (HAPI-style hand-off): the writer never
// waits for readers, readers retry while a write is in progress. Data words are
// atomics so that torn reads are well-defined and then discarded.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace haptic::spidar {

template <typename T>
class SeqLock {
  static_assert(std::is_trivially_copyable_v<T>, "SeqLock holds plain data");
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  SeqLock() noexcept { store(T{}); }

  // One writer at a time (callers serialise writers themselves).
  void store(const T &value) noexcept {
    uint64_t buf[kWords] = {};
    std::memcpy(buf, &value, sizeof(T));
    const uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }

  // Bounded read for a real-time reader: false (and *out untouched) when a
  // write is in progress after `attempts` tries, so that a reader that
  // preempted the writer never spins waiting for it.
  bool try_load(T *out, int attempts = 4) const noexcept {
    uint64_t buf[kWords];
    for (int a = 0; a < attempts; ++a) {
      const uint32_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 & 1u) continue;
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) != s1) continue;
      std::memcpy(out, buf, sizeof(T));
      return true;
    }
    return false;
  }

  T load() const noexcept {
    uint64_t buf[kWords];
    for (;;) {
      const uint32_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 & 1u) continue;
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s1) break;
    }
    T value;
    std::memcpy(&value, buf, sizeof(T));
    return value;
  }

 private:
  std::atomic<uint32_t> seq_{0};
  std::array<std::atomic<uint64_t>, kWords> words_{};
};

}  // namespace haptic::spidar
