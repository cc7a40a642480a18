#include "roadprof/road/profile.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/csv.h"

namespace roadprof::road {

Vec RoadProfile::x_m() const {
  return Vec::LinSpaced(size(), 0.0, static_cast<double>(size() - 1)) * spacing_m +
         Vec::Constant(size(), x0_m);
}

double HeightAt(const Vec& track_m, double x0_m, double spacing_m, double x_m) {
  const double u = (x_m - x0_m) / spacing_m;
  const Eigen::Index n = track_m.size();
  // Allow round-off at the ends: x - x0 carries an absolute error of a few
  // ulps of |x| and |x0| (a road that starts at 1e7 m), which is this many
  // samples.
  const double tol = 1e-9 + 8.0 * std::numeric_limits<double>::epsilon() *
                                (std::abs(x_m) + std::abs(x0_m)) / spacing_m;
  if (!(u >= -tol) || !(u <= static_cast<double>(n - 1) + tol))
    throw std::out_of_range("road height requested at x = " + FormatNumber(x_m) +
                            " m, outside the road");
  Eigen::Index i = static_cast<Eigen::Index>(std::floor(u));
  if (i < 0) i = 0;
  if (i > n - 2) i = n - 2;
  const double f = u - static_cast<double>(i);
  return track_m[i] + f * (track_m[i + 1] - track_m[i]);
}

RoadProfile ReadRoadCsv(const std::string& path) {
  const io::CsvTable t = io::ReadCsv(path);
  RoadProfile r;
  const Vec x = t.Column("x_m");
  r.left_m = t.Column("left_m");
  r.right_m = t.Column("right_m");
  if (t.rows() < 2) throw InputError({path, t.header_line, "x_m"}, "need at least two samples");
  r.spacing_m = io::RequireUniformSpacing(t, "x_m");
  r.x0_m = x[0];
  for (const char* name : {"left_m", "right_m"}) {
    const Vec& z = name[0] == 'l' ? r.left_m : r.right_m;
    for (Eigen::Index i = 0; i < z.size(); ++i)
      if (!(std::abs(z[i]) <= kMaxRoadHeight_m))
        throw InputError({path, t.LineOf(static_cast<int>(i)), name},
                         "road height " + FormatNumber(z[i]) + " m is outside +-" +
                             FormatNumber(kMaxRoadHeight_m) + " m (not a plausible road)");
  }
  return r;
}

void WriteRoadCsv(const std::string& path, const RoadProfile& road,
                  const std::vector<std::string>& comments) {
  Mat m(road.size(), 3);
  m.col(0) = road.x_m();
  m.col(1) = road.left_m;
  m.col(2) = road.right_m;
  io::WriteCsv(path, {"x_m", "left_m", "right_m"}, m, comments);
}

}  // namespace roadprof::road
