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

namespace {

int LineAt(const std::vector<int>& line_of_row, Eigen::Index i) {
  return i >= 0 && i < static_cast<Eigen::Index>(line_of_row.size())
             ? line_of_row[static_cast<size_t>(i)]
             : 0;
}

void RequirePosition(double x, const std::string& source, int line, const std::string& field) {
  if (!(std::abs(x) <= kMaxRoadAbsX_m))
    throw InputError({source, line, field}, "distance " + FormatNumber(x) + " m is outside +-" +
                                                FormatNumber(kMaxRoadAbsX_m) +
                                                " m (roadprof's limit for a road position)");
}

void RequireLength(double length_m, const std::string& source, int line, const std::string& field) {
  if (!(length_m <= kMaxRoadLength_m))
    throw InputError({source, line, field}, "the road is " + FormatNumber(length_m) +
                                                " m long, above roadprof's limit of " +
                                                FormatNumber(kMaxRoadLength_m) + " m for a road");
}

void RequireHeights(const Vec& z, const std::string& source, const std::vector<int>& line_of_row,
                    const std::string& field) {
  for (Eigen::Index i = 0; i < z.size(); ++i)
    if (!(std::abs(z[i]) <= kMaxRoadHeight_m))
      throw InputError({source, LineAt(line_of_row, i), field},
                       "road height " + FormatNumber(z[i]) + " m is outside +-" +
                           FormatNumber(kMaxRoadHeight_m) + " m (not a plausible road)");
}

}  // namespace

void RequireRoadPositions(const Vec& x, const std::string& source,
                          const std::vector<int>& line_of_row, const std::string& x_field) {
  const Eigen::Index n = x.size();
  for (Eigen::Index i = 0; i < n; ++i)
    RequirePosition(x[i], source, LineAt(line_of_row, i), x_field);
  for (Eigen::Index i = 1; i < n; ++i)
    if (x[i] - x[i - 1] > kMaxRoadSpacing_m)
      throw InputError({source, LineAt(line_of_row, i), x_field},
                       "a gap of " + FormatNumber(x[i] - x[i - 1]) +
                           " m between samples is above roadprof's limit of " +
                           FormatNumber(kMaxRoadSpacing_m) + " m for a road's spacing");
  if (n >= 2) RequireLength(x[n - 1] - x[0], source, LineAt(line_of_row, n - 1), x_field);
}

void RequireRoadLimits(const RoadProfile& r, const std::string& source,
                       const std::vector<int>& line_of_row, const std::string& x_field) {
  const Eigen::Index n = r.size();
  const int first = LineAt(line_of_row, 0), second = LineAt(line_of_row, 1);
  // Counted as length / spacing, as the synthesis counts them.
  if (!(static_cast<double>(n - 1) <= kMaxRoadSamples))
    throw InputError({source, first, x_field}, FormatNumber(static_cast<double>(n)) +
                                                   " samples per track, above roadprof's "
                                                   "limit of " +
                                                   FormatNumber(kMaxRoadSamples) + " for a road");
  if (!(r.spacing_m >= kMinRoadSpacing_m && r.spacing_m <= kMaxRoadSpacing_m))
    throw InputError({source, second, x_field}, "sample spacing " + FormatNumber(r.spacing_m) +
                                                    " m is outside roadprof's range for a road, " +
                                                    FormatNumber(kMinRoadSpacing_m) + ".." +
                                                    FormatNumber(kMaxRoadSpacing_m) + " m");
  RequirePosition(r.x0_m, source, first, x_field);
  RequirePosition(r.end_m(), source, LineAt(line_of_row, n - 1), x_field);
  RequireLength(r.length_m(), source, LineAt(line_of_row, n - 1), x_field);
  RequireHeights(r.left_m, source, line_of_row, "left_m");
  RequireHeights(r.right_m, source, line_of_row, "right_m");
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
  RequireRoadLimits(r, path, t.line_of_row);
  return r;
}

void WriteRoadCsv(const std::string& path, const RoadProfile& road,
                  const std::vector<std::string>& comments) {
  RequireRoadLimits(road, path);
  Mat m(road.size(), 3);
  m.col(0) = road.x_m();
  m.col(1) = road.left_m;
  m.col(2) = road.right_m;
  io::WriteCsv(path, {"x_m", "left_m", "right_m"}, m, comments);
}

}  // namespace roadprof::road
