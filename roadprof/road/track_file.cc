#include "roadprof/road/track_file.h"

#include <charconv>
#include <cmath>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/text.h"
#include "roadprof/road/profile.h"

namespace roadprof::road {
namespace {

// True if the first line that is not blank or a comment starts with a number.
bool LooksHeaderless(const std::string& text) {
  std::string_view line = io::FirstDataLine(text);
  if (line.empty()) return false;
  if (line.front() == '+') line.remove_prefix(1);
  double v;
  return std::from_chars(line.data(), line.data() + line.size(), v).ec == std::errc();
}

// Refuses values outside [-limit, limit], naming the first offending line.
void RequireWithin(const Vec& v, double limit, const std::string& source, const std::string& field,
                   const std::vector<int>& lines, const std::string& why) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!(std::abs(v[i]) <= limit))
      throw InputError({source, i < static_cast<Eigen::Index>(lines.size()) ? lines[i] : 0, field},
                       "value " + FormatNumber(v[i]) + " is outside +-" + FormatNumber(limit) +
                           " (" + why + ")");
}

// Plausibility of a track (track_file.h): values, axis and spacing.
void CheckTrack(const Track& t, const Vec& axis, const std::vector<int>& lines,
                const std::string& axis_field, const std::string& value_field) {
  if (t.spatial)
    RequireWithin(t.values, kMaxRoadHeight_m, t.source, value_field, lines,
                  "a road height in m: no elevation on Earth is that far from 0");
  else
    RequireWithin(t.values, kMaxTrackValue, t.source, value_field, lines,
                  "larger values overflow the squares of a PSD");
  RequireWithin(axis, kMaxTrackAxis, t.source, axis_field, lines,
                t.spatial ? "a distance in m" : "a time in s");
  const double lo = t.spatial ? kMinTrackSpacing_m : kMinTrackSpacing_s;
  const double hi = t.spatial ? kMaxTrackSpacing_m : kMaxTrackSpacing_s;
  if (!(t.spacing >= lo && t.spacing <= hi))
    throw InputError({t.source, lines.size() > 1 ? lines[1] : 0, axis_field},
                     "sample spacing " + FormatNumber(t.spacing) + (t.spatial ? " m" : " s") +
                         " is outside the plausible range " + FormatNumber(lo) + ".." +
                         FormatNumber(hi));
  if (t.spatial) RequireRoadPositions(axis, t.source, lines, axis_field);
}

}  // namespace

Track ReadTrack(const std::string& path, const std::string& column, const std::string& axis) {
  // ReadTextFile drops a byte-order mark, so a headerless file that starts
  // with one is still recognised as headerless.
  const std::string text = io::ReadTextFile(path);
  Track t;
  t.source = path;
  if (LooksHeaderless(text)) {
    const Mat m = io::ParseNumericText(text, path, 2);
    const std::vector<int> lines = io::DataLines(text);
    t.column = "z";
    t.axis = "x_m";
    t.spatial = true;
    if (m.rows() < 2)
      throw InputError({path, lines.empty() ? 0 : lines[0], "column 1"},
                       "need at least two samples");
    t.spacing = io::RequireUniformSpacing(Vec(m.col(0)), path, "column 1 (x)", 1e-6, lines);
    t.x0 = m(0, 0);
    t.values = m.col(1);
    CheckTrack(t, m.col(0), lines, "column 1 (x)", "column 2");
    return t;
  }
  const io::CsvTable table = io::ParseCsv(text, path);
  const std::string ax =
      axis.empty() ? (table.Has("x_m") || !table.Has("t_s") ? "x_m" : "t_s") : axis;
  const Vec axis_values = table.Column(ax);
  const Vec values = table.Column(column);
  if (table.rows() < 2) throw InputError({path, table.LineOf(0), ax}, "need at least two samples");
  return MakeTrack(axis_values, values, path, ax, column, table.line_of_row);
}

Track MakeTrack(const Vec& axis_values, const Vec& values, const std::string& source,
                const std::string& axis, const std::string& column,
                const std::vector<int>& line_of_row) {
  ROADPROF_CHECK(axis_values.size() == values.size(), "one value per axis sample");
  Track t;
  t.source = source;
  t.axis = axis;
  t.spatial = axis != "t_s";
  t.column = column;
  t.values = values;
  t.spacing = io::RequireUniformSpacing(axis_values, source, axis, 1e-6, line_of_row);
  t.x0 = axis_values[0];
  CheckTrack(t, axis_values, line_of_row, axis, column);
  return t;
}

std::pair<double, double> ParseBand(const std::string& text, const std::string& field) {
  const size_t comma = text.find(',');
  auto parse = [&](std::string_view s, double& v) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
  };
  double lo = 0, hi = 0;
  if (comma == std::string::npos || !parse(std::string_view(text).substr(0, comma), lo) ||
      !parse(std::string_view(text).substr(comma + 1), hi))
    throw InputError({"", 0, field},
                     "expected NMIN,NMAX (two finite numbers), got " + QuoteForMessage(text));
  if (!(lo > 0.0) || !(hi > lo))
    throw InputError({"", 0, field}, "need 0 < NMIN < NMAX, got " + QuoteForMessage(text));
  return {lo, hi};
}

}  // namespace roadprof::road
