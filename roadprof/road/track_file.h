#pragma once
// One evenly sampled signal read from a file, for the commands that analyse
// a single column (psd, classify, iri):
//  - a roadprof CSV (road, run or estimate file): `column` against the axis
//    column `axis` (x_m for a profile, t_s for a time series; empty picks
//    x_m if present, else t_s);
//  - headerless numeric text with two columns "x z" (a profilometer export
//    such as data/profile_1.txt): distance in m and height in m; `column`
//    is then not used.
// The axis must increase with even spacing (relative tolerance 1e-6); errors
// name the file, the line and the field.
//
// Plausible ranges, refused with the line of the first value outside them
// (so that no result overflows to inf or NaN):
//  - profile heights (spatial tracks): |z| <= kMaxRoadHeight_m = 1e4 m;
//  - other columns (time series): |v| <= kMaxTrackValue = 1e100;
//  - the axis: |x| <= 1e12 (m or s), spacing 1e-6..1e4 m or 1e-9..1e6 s;
//  - a spatial track within the road's limits (profile.h): length <= 1e7 m.
#include <string>
#include <utility>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/road/profile.h"

namespace roadprof::road {

inline constexpr double kMaxTrackValue = 1e100;
inline constexpr double kMaxTrackAxis = 1e12;
// A spatial track is a road's: its spacing range is the road's (profile.h).
inline constexpr double kMinTrackSpacing_m = kMinRoadSpacing_m,
                        kMaxTrackSpacing_m = kMaxRoadSpacing_m;
inline constexpr double kMinTrackSpacing_s = 1e-9, kMaxTrackSpacing_s = 1e6;

struct Track {
  std::string source;    // file path
  std::string column;    // column read ("z" for two-column text)
  std::string axis;      // "x_m" or "t_s"
  bool spatial = true;   // axis is distance (m), else time (s)
  double x0 = 0.0;       // first axis value
  double spacing = 0.0;  // axis step (m or s)
  Vec values;            // [n] the column
};

Track ReadTrack(const std::string& path, const std::string& column, const std::string& axis = "");
// The same track from samples in memory (the Python module's arrays, a
// CSV's columns): `axis_values` [n] evenly spaced and increasing, `values`
// [n]; "t_s" as `axis` makes it a time series. The same checks and
// messages as ReadTrack, naming `source`, the line of each row
// (`line_of_row`, empty: line 0) and the fields `axis` and `column`.
Track MakeTrack(const Vec& axis_values, const Vec& values, const std::string& source,
                const std::string& axis, const std::string& column,
                const std::vector<int>& line_of_row = {});

// Parses "NMIN,NMAX" (two positive increasing numbers); InputError names `field`.
std::pair<double, double> ParseBand(const std::string& text, const std::string& field);

}  // namespace roadprof::road
