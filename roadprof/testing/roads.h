#pragma once
// Roads for tests, from closed-form height functions (so that a test can
// compare a result with the function it came from).
#include <cmath>

#include "roadprof/road/profile.h"

namespace roadprof::testing {

// A road from x0_m, length_m long at spacing_m (one sample more than the
// intervals), left(x) and right(x) with x measured from x0_m.
template <typename Left, typename Right>
road::RoadProfile RoadFromFunctions(double x0_m, double spacing_m, double length_m, Left left,
                                    Right right) {
  road::RoadProfile r;
  r.x0_m = x0_m;
  r.spacing_m = spacing_m;
  const Eigen::Index n = static_cast<Eigen::Index>(std::lround(length_m / spacing_m)) + 1;
  r.left_m.resize(n);
  r.right_m.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) * spacing_m;
    r.left_m[i] = left(x);
    r.right_m[i] = right(x);
  }
  return r;
}

}  // namespace roadprof::testing
