#pragma once
// Independent tasks on a few threads (study trainings, simulations, the
// Jacobian columns of a calibration).
#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace roadprof {

// Runs `tasks` on up to `threads` threads; each task is independent and
// writes only its own result, so the outcome does not depend on scheduling.
// A thread the system refuses to create is not fatal: fewer threads run.
inline void RunParallel(std::vector<std::function<void()>>& tasks, int threads) {
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < tasks.size();) {
      try {
        tasks[i]();
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::min(threads, static_cast<int>(tasks.size()));
  for (int k = 1; k < n; ++k) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error&) {
      break;
    }
  }
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace roadprof
