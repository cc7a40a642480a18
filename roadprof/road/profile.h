#pragma once
// A road: two evenly spaced longitudinal profiles (left and right wheel
// tracks) over distance. Heights in m, distance in m. The road CSV is
// `x_m,left_m,right_m` (DESIGN.md, "Files"); a one-track road has left ==
// right.
#include <string>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::road {

// The limits of a road: one set, checked by every reader of a road (road
// CSV, `road --from` sources through ToRoadProfile, the one-column track
// readers of psd, classify and iri) and by WriteRoadCsv, so that no command
// writes a road that another refuses.
//  - height |z| <= 1e4 m: any elevation on Earth, so measured profiles with
//    their altitude still read;
//  - position |x| <= 1e12 m (chainages of any survey; the arithmetic of
//    positions keeps its digits well inside it);
//  - spacing 1e-6..1e4 m (a finer step is no profilometer's, a coarser one
//    holds nothing a wheel or the IRI's golden car can feel);
//  - length (last x - first x) <= 1e7 m, ten thousand km;
//  - at most 4e6 samples per track (length / spacing; 200 km at 0.05 m), so that the road CSV
//    (about 56 bytes a row) stays below the readers' 256 MiB input limit and
//    can be read back.
inline constexpr double kMaxRoadHeight_m = 1e4;
inline constexpr double kMaxRoadAbsX_m = 1e12;
inline constexpr double kMinRoadSpacing_m = 1e-6;
inline constexpr double kMaxRoadSpacing_m = 1e4;
inline constexpr double kMaxRoadLength_m = 1e7;
inline constexpr double kMaxRoadSamples = 4e6;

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

// Throws InputError naming `source` (a file or an option), the first
// offending line of `line_of_row` (sample i is on line_of_row[i]; empty:
// line 0) and the field (`x_field`, "left_m" or "right_m") when `road` breaks
// one of the limits above.
void RequireRoadLimits(const RoadProfile& road, const std::string& source,
                       const std::vector<int>& line_of_row = {},
                       const std::string& x_field = "x_m");
// The limits on positions alone, for readers of samples that are not yet a
// road (uneven x, before resampling): |x|, the gaps between samples within
// the spacing limits, the length. Same messages.
void RequireRoadPositions(const Vec& x_m, const std::string& source,
                          const std::vector<int>& line_of_row, const std::string& x_field);

// Reads a road CSV: columns x_m, left_m and right_m (evenly spaced,
// increasing x, within the road limits above). Errors name the file, line
// and column.
RoadProfile ReadRoadCsv(const std::string& path);
// Writes a road CSV atomically, with optional '#' comment lines. A road
// outside the limits is refused (InputError naming `path`) before anything
// is written.
void WriteRoadCsv(const std::string& path, const RoadProfile& road,
                  const std::vector<std::string>& comments = {});

}  // namespace roadprof::road
