#pragma once
// Counts heap allocations in a test program, for the "no allocation in the
// hot loop" tests (MuJoCo's rule). Include this header in exactly one source
// file of a test executable: it defines the program's global operator new
// (and its delete) and, outside AddressSanitizer builds, malloc itself
// (glibc lets a program define it; the call is forwarded to glibc's own
// allocator), so that Eigen's allocations, which call malloc, count too.
// Under AddressSanitizer, which owns malloc, only operator new is counted:
// CountsMalloc() says which.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace roadprof::testing {

inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

// Allocations while counting is on.
class AllocationCounter {
 public:
  AllocationCounter() { Restart(); }
  ~AllocationCounter() { g_counting = false; }
  void Restart() {
    g_allocations = 0;
    g_counting = true;
  }
  long Stop() {
    g_counting = false;
    return g_allocations;
  }
  static constexpr bool CountsMalloc() {
#ifdef __SANITIZE_ADDRESS__
    return false;
#else
    return true;
#endif
  }
};

}  // namespace roadprof::testing

#ifndef __SANITIZE_ADDRESS__
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (roadprof::testing::g_counting.load(std::memory_order_relaxed))
    roadprof::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
#endif

// operator new by malloc (counted there when malloc is; else here), delete
// by free: consistent, but GCC's -Wmismatched-new-delete cannot see that
// once it inlines them (seen at -O2 -g), hence the pragma.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (!roadprof::testing::AllocationCounter::CountsMalloc() &&
      roadprof::testing::g_counting.load(std::memory_order_relaxed))
    roadprof::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
