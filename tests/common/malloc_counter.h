// Counts heap allocations of the whole process, OpenCV's included, by
// interposing malloc and friends (glibc exports the originals as __libc_*).
// Include in exactly one source file of a test executable; not under a
// sanitizer, whose runtime owns malloc.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>

extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void *__libc_memalign(size_t, size_t);
}

namespace malloc_counter {

constexpr size_t kLargeBytes = 64 * 1024;  // frame-sized: may fault fresh pages in

struct Counts {
  long allocations = 0;
  long bytes = 0;
  long large = 0;  // of at least kLargeBytes
};

inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0}, bytes{0}, large{0};

inline void start() {
  allocations = 0;
  bytes = 0;
  large = 0;
  counting = true;
}
inline Counts stop() {
  counting = false;
  return {allocations.load(), bytes.load(), large.load()};
}
inline void note(size_t n) {
  if (!counting.load(std::memory_order_relaxed)) return;
  allocations.fetch_add(1, std::memory_order_relaxed);
  bytes.fetch_add(static_cast<long>(n), std::memory_order_relaxed);
  if (n >= kLargeBytes) large.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace malloc_counter

extern "C" {
void *malloc(size_t n) {
  malloc_counter::note(n);
  return __libc_malloc(n);
}
void *calloc(size_t a, size_t b) {
  malloc_counter::note(a * b);
  return __libc_calloc(a, b);
}
void *realloc(void *p, size_t n) {
  malloc_counter::note(n);
  return __libc_realloc(p, n);
}
int posix_memalign(void **out, size_t align, size_t n) {
  malloc_counter::note(n);
  *out = __libc_memalign(align, n);
  return *out ? 0 : ENOMEM;
}
void *aligned_alloc(size_t align, size_t n) {
  malloc_counter::note(n);
  return __libc_memalign(align, n);
}
void *memalign(size_t align, size_t n) {
  malloc_counter::note(n);
  return __libc_memalign(align, n);
}
}
