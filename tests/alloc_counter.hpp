// Counts the malloc calls of a test binary, for the "does not allocate" tests.
// Include it in exactly one source of a test executable: it replaces the
// global malloc. Under a sanitizer build (ASan owns malloc, and a second
// definition crashes ctest's test discovery) nothing is replaced and
// kAllocationCounting is false, so the tests skip themselves with a message.
#pragma once

#include <atomic>
#include <cstddef>

#if defined(SALSA_SANITIZE) || defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kAllocationCounting = false;
inline long malloc_calls() { return 0; }
#else
inline constexpr bool kAllocationCounting = true;
extern "C" void* __libc_malloc(std::size_t size);
namespace {
std::atomic<long> g_malloc_calls{0};  // malloc calls since the program started
}  // namespace
extern "C" void* malloc(std::size_t size) {
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
inline long malloc_calls() { return g_malloc_calls.load(); }
#endif

// Ends the current doctest case with a message where malloc cannot be counted.
#define SALSA_SKIP_WITHOUT_ALLOCATION_COUNTING()                                              \
  do {                                                                                        \
    if (!kAllocationCounting) {                                                               \
      MESSAGE("skipped: a sanitizer build owns malloc, so allocations are not counted here"); \
      return;                                                                                 \
    }                                                                                         \
  } while (false)
