#pragma once
// Measured roads in: a profile file as a profilometer or a road tool writes
// it, converted to a RoadProfile (the road CSV every command reads).
//
// Sources (told apart by content; a .crg name or a first byte '$' is CRG):
//  - headerless numeric text, '#' comments, whitespace or comma separated:
//    "x z" (one track) or "x left right" (two), x and heights in m
//    (data/profile_1.txt);
//  - a CSV with an x_m column and one or two profile columns (`columns`;
//    default left_m,right_m if present, else the only other column);
//  - an OpenCRG file (road/crg.h): the tracks at lateral offsets
//    left_offset_m and right_offset_m, bilinear as OpenCRG evaluates.
// One track gives left = right, or, with right_shift_m = D > 0, right(x) =
// left(x + D) (the same profile D m further on; the road then ends D m
// earlier). x must strictly increase; heights within kMaxRoadHeight_m.
//
// Spacing: an evenly spaced source (relative tolerance 1e-6) keeps its
// spacing unless spacing_m is given; an uneven one is resampled to spacing_m
// (default 0.05 m) by linear interpolation between the samples, starting at
// the first sample. Detrending (none, mean or linear least squares) is done
// per track after resampling. The result's first x is the source's.
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/road/profile.h"
#include "roadprof/signal/welch.h"

namespace roadprof::road {

inline constexpr double kDefaultMeasuredSpacing_m = 0.05;

struct MeasuredRoadOptions {
  double spacing_m = NAN;        // output spacing, m; NaN: the source's if even, else 0.05
  double left_offset_m = 0.725;  // CRG: v of the left track, m (v > 0 is left)
  double right_offset_m = -0.725;
  std::vector<std::string> columns;  // CSV: LEFT[,RIGHT]; empty: left_m,right_m or the only one
  bool columns_for_text = true;      // false: `columns` is ignored for headerless text
  signal::Detrend detrend = signal::Detrend::kNone;
  double right_shift_m = 0.0;  // one-track sources: right(x) = left(x + shift); 0: right = left
  void Validate() const;
};

// What was read, as raw samples (possibly uneven).
struct ProfileSamples {
  std::string source;
  std::string format;            // "x z text", "CSV", "OpenCRG KRBI", ...
  std::string left_name;         // column or channel of each track
  std::string right_name;        // empty for a one-track source
  Vec x_m;                       // [n] increasing
  Vec left_m;                    // [n]
  Vec right_m;                   // [n] (= left_m for a one-track source)
  std::vector<int> line_of_row;  // file line of each sample (0 if none)
  bool two_tracks() const { return !right_name.empty(); }
  bool evenly_spaced(double rel_tol = 1e-6) const;
};

// Reads the samples of any source above (no resampling, no shift).
ProfileSamples ReadProfileSamples(const std::string& path, const MeasuredRoadOptions& options);

struct MeasuredRoadInfo {
  ProfileSamples samples_summary;  // source, format and names (x and tracks left empty)
  bool resampled = false;
  std::string description;  // one line for the road file's comment
};

// Reads and converts a measured road (see above). InputError for bad input,
// naming file, line and field.
RoadProfile ReadMeasuredRoad(const std::string& path, const MeasuredRoadOptions& options = {},
                             MeasuredRoadInfo* info = nullptr);
// The conversion step alone (for samples already in memory).
RoadProfile ToRoadProfile(const ProfileSamples& samples, const MeasuredRoadOptions& options,
                          MeasuredRoadInfo* info = nullptr);

// Linear interpolation of (x, z) at x_start + i * dx, i = 0..n-1 (all inside [x0, x_end]).
Vec ResampleLinear(const Vec& x, const Vec& z, double x_start, double dx, Eigen::Index n);

}  // namespace roadprof::road
