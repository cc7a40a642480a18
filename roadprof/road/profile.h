#pragma once
// A road: two evenly spaced longitudinal profiles (left and right wheel
// tracks) over distance. Heights in m, distance in m. The road CSV is
// `x_m,left_m,right_m` (DESIGN.md, "Files"); a one-track road has left ==
// right.
#include <string>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::road {

// The plausible range of a road height: |z| <= 1e4 m (any elevation on Earth,
// so measured profiles with their altitude still read). Readers refuse
// heights beyond it, naming the line.
inline constexpr double kMaxRoadHeight_m = 1e4;

struct RoadProfile {
  double x0_m = 0.0;        // distance of the first sample
  double spacing_m = 0.05;  // sample spacing, > 0
  Vec left_m;               // [n] left-track height
  Vec right_m;              // [n] right-track height, same size as left_m

  Eigen::Index size() const { return left_m.size(); }
  double length_m() const { return spacing_m * static_cast<double>(size() - 1); }
  double end_m() const { return x0_m + length_m(); }
  Vec x_m() const;  // [n] sample positions
};

// Linear interpolation of an evenly spaced track at distance x_m. Outside the
// track's range it throws std::out_of_range (a road too short for a run is an
// error, never a silent zero).
double HeightAt(const Vec& track_m, double x0_m, double spacing_m, double x_m);

// Reads a road CSV: columns x_m, left_m and right_m (evenly spaced,
// increasing x, heights within kMaxRoadHeight_m). Errors name the file, line
// and column.
RoadProfile ReadRoadCsv(const std::string& path);
// Writes a road CSV atomically, with optional '#' comment lines.
void WriteRoadCsv(const std::string& path, const RoadProfile& road,
                  const std::vector<std::string>& comments = {});

}  // namespace roadprof::road
