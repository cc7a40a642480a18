#include "roadprof/vehicle/run_speed.h"

#include <algorithm>

#include "roadprof/common/error.h"

namespace roadprof::vehicle {

Vec RunSpeed(const Run& run, const std::string& source) {
  const long n = run.t_s.size();
  Vec v(n);
  if (run.speed_m_per_s.size() == n && n > 0) {
    v = run.speed_m_per_s;
  } else {
    if (run.x_m.size() != n || n < 2)
      throw InputError({source, 0, "speed_m_per_s"},
                       "the speed is needed: give a speed_m_per_s (or x_m) column");
    for (long k = 0; k < n; ++k) {
      const long a = std::max(0L, k - 1), b = std::min(n - 1, k + 1);
      v(k) = (run.x_m(b) - run.x_m(a)) / (run.t_s(b) - run.t_s(a));
    }
  }
  for (long k = 0; k < n; ++k)
    if (!(v(k) > 0))
      throw InputError({source, 0, "speed_m_per_s"},
                       "speed must be > 0 at every row (row " + std::to_string(k + 1) + ")");
  return v;
}

}  // namespace roadprof::vehicle
