#pragma once
// Wall-clock time for timings and progress lines (never for results).
#include <chrono>

namespace roadprof {

// Seconds elapsed on the steady clock since `since`.
inline double SecondsSince(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace roadprof
