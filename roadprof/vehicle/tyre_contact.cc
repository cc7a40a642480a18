#include "roadprof/vehicle/tyre_contact.h"

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"

namespace roadprof::vehicle {
namespace {

// Moving average of one piecewise-linear track at samples first..first+m-1.
// cum[k] = integral from x0 to x_k (trapezoids: exact for a linear track);
// the integral to any x inside segment k adds the segment's part.
Vec Average(const Vec& z, double dx, double length, Eigen::Index first, Eigen::Index m) {
  const Eigen::Index n = z.size();
  Vec cum(n);
  cum[0] = 0;
  for (Eigen::Index k = 1; k < n; ++k) cum[k] = cum[k - 1] + 0.5 * dx * (z[k - 1] + z[k]);
  auto integral = [&](double u) {  // u: position in samples from x0, in [0, n - 1]
    Eigen::Index k = static_cast<Eigen::Index>(std::floor(u));
    if (k > n - 2) k = n - 2;
    if (k < 0) k = 0;
    const double f = u - static_cast<double>(k);
    return cum[k] + dx * f * (z[k] + 0.5 * f * (z[k + 1] - z[k]));
  };
  const double half = 0.5 * length / dx;
  Vec out(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double c = static_cast<double>(first + i);
    out[i] = (integral(c + half) - integral(c - half)) / length;
  }
  return out;
}

}  // namespace

road::RoadProfile ContactFiltered(const road::RoadProfile& road, double length_m) {
  Require(std::isfinite(length_m) && length_m > 0, "tyre.contact_length_m",
          "must be > 0 m for a contact filter, got " + FormatNumber(length_m));
  const double dx = road.spacing_m, half = 0.5 * length_m / dx;
  const Eigen::Index n = road.size();
  // Samples whose window [i - half, i + half] lies within [0, n - 1].
  const Eigen::Index first = static_cast<Eigen::Index>(std::ceil(half - 1e-9));
  const Eigen::Index last = n - 1 - first;
  if (last - first + 1 < 2)
    throw InputError({"", 0, "x_m"}, "the road (" + FormatNumber(road.length_m()) +
                                         " m) is too short for the tyre contact length " +
                                         FormatNumber(length_m) + " m");
  road::RoadProfile out;
  out.spacing_m = dx;
  out.x0_m = road.x0_m + static_cast<double>(first) * dx;
  out.left_m = Average(road.left_m, dx, length_m, first, last - first + 1);
  out.right_m = Average(road.right_m, dx, length_m, first, last - first + 1);
  return out;
}

}  // namespace roadprof::vehicle
