#include "roadprof/road/measured.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/text.h"
#include "roadprof/road/crg.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/stats.h"

namespace roadprof::road {
namespace {

// The number of fields on the first data line of headerless text, or 0 if
// the text has a header (its first data line does not start with a number).
int NumericColumns(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  const std::string_view line = io::FirstDataLine(text);
  if (line.empty()) return 0;
  std::string_view first = line.substr(0, line.find_first_of(" \t,\r"));
  if (!first.empty() && first.front() == '+') first.remove_prefix(1);
  double v;
  if (std::from_chars(first.data(), first.data() + first.size(), v).ec != std::errc()) return 0;
  int n = 0;
  size_t p = 0;
  while (p < line.size()) {
    while (p < line.size() &&
           (line[p] == ' ' || line[p] == '\t' || line[p] == ',' || line[p] == '\r'))
      ++p;
    if (p >= line.size()) break;
    ++n;
    while (p < line.size() && line[p] != ' ' && line[p] != '\t' && line[p] != ',' &&
           line[p] != '\r')
      ++p;
  }
  return n;
}

int FirstDataLineNumber(std::string_view text) {
  int no = 0;
  io::FirstDataLine(text, &no);
  return no;
}

void CheckSamples(const ProfileSamples& s, const std::string& x_field) {
  const std::vector<int>& lines = s.line_of_row;
  auto line = [&](Eigen::Index i) {
    return i < static_cast<Eigen::Index>(lines.size()) ? lines[static_cast<size_t>(i)] : 0;
  };
  if (s.x_m.size() < 2) throw InputError({s.source, line(0), x_field}, "need at least two samples");
  for (Eigen::Index i = 0; i < s.x_m.size(); ++i)
    if (!(std::abs(s.x_m[i]) <= kMaxRoadAbsX_m))
      throw InputError({s.source, line(i), x_field}, "distance " + FormatNumber(s.x_m[i]) +
                                                         " m is outside +-" +
                                                         FormatNumber(kMaxRoadAbsX_m) + " m");
  io::RequireIncreasing(s.x_m, s.source, x_field, lines);
  RequireRoadPositions(s.x_m, s.source, lines, x_field);
  for (int t = 0; t < 2; ++t) {
    const Vec& z = t == 0 ? s.left_m : s.right_m;
    const std::string& name = t == 0 || s.right_name.empty() ? s.left_name : s.right_name;
    for (Eigen::Index i = 0; i < z.size(); ++i)
      if (!(std::abs(z[i]) <= kMaxRoadHeight_m))
        throw InputError({s.source, line(i), name},
                         "road height " + FormatNumber(z[i]) + " m is outside +-" +
                             FormatNumber(kMaxRoadHeight_m) + " m (not a plausible road)");
  }
}

void Detrend(Vec& z, double x0, double dx, signal::Detrend d) {
  if (d == signal::Detrend::kNone) return;
  if (d == signal::Detrend::kMean) {
    z.array() -= z.mean();
    return;
  }
  // Positions relative to the first sample keep the fit well conditioned.
  const Vec x = Vec::LinSpaced(z.size(), 0.0, static_cast<double>(z.size() - 1)) * dx;
  const signal::LineFit f = signal::FitLine(x, z);
  z -= (f.intercept + f.slope * x.array()).matrix();
  (void)x0;
}

}  // namespace

void MeasuredRoadOptions::Validate() const {
  Require(
      std::isnan(spacing_m) || (spacing_m >= kMinRoadSpacing_m && spacing_m <= kMaxRoadSpacing_m),
      "spacing",
      "must be in " + FormatNumber(kMinRoadSpacing_m) + ".." + FormatNumber(kMaxRoadSpacing_m) +
          " m");
  Require(std::isfinite(left_offset_m) && std::isfinite(right_offset_m), "offsets",
          "must be finite");
  Require(columns.size() <= 2, "column", "give one or two columns");
  Require(std::isfinite(right_shift_m) && right_shift_m >= 0.0, "right_shift",
          "must be finite and >= 0 m");
}

bool ProfileSamples::evenly_spaced(double rel_tol) const {
  const Eigen::Index n = x_m.size();
  if (n < 2) return false;
  const double mean = (x_m[n - 1] - x_m[0]) / static_cast<double>(n - 1);
  for (Eigen::Index i = 1; i < n; ++i)
    if (std::abs(x_m[i] - x_m[i - 1] - mean) > rel_tol * mean + 1e-12 * std::abs(x_m[i]))
      return false;
  return true;
}

namespace {

// The two tracks of a CRG grid at the offsets of the options.
ProfileSamples CrgSamples(const std::string& path, const std::string& bytes,
                          const MeasuredRoadOptions& o) {
  ProfileSamples s;
  s.source = path;
  const CrgGrid g = ParseCrg(bytes, path);
  s.format = "OpenCRG " + CrgFormatName(g.format);
  s.x_m = g.u_m;
  s.left_m = CrgTrack(g, o.left_offset_m, "--offsets (left)");
  s.right_m = CrgTrack(g, o.right_offset_m, "--offsets (right)");
  s.left_name = "CRG v = " + FormatNumber(o.left_offset_m) + " m";
  s.right_name = "CRG v = " + FormatNumber(o.right_offset_m) + " m";
  s.line_of_row = g.line_of_row;
  CheckSamples(s, "u");
  return s;
}

// Headerless text of ncol (2: x z, or 3: x left right) numeric columns.
ProfileSamples NumericTextSamples(const std::string& path, std::string_view text, int ncol,
                                  const MeasuredRoadOptions& o) {
  if (ncol != 2 && ncol != 3)
    throw InputError(
        {path, FirstDataLineNumber(text), ""},
        "headerless text needs 2 columns (x z) or 3 (x left right), found " + std::to_string(ncol));
  if (!o.columns.empty() && o.columns_for_text)
    throw InputError({path, 0, "--column"}, "headerless text has no column names");
  ProfileSamples s;
  s.source = path;
  const Mat m = io::ParseNumericText(text, path, ncol);
  s.format = ncol == 2 ? "x z text" : "x left right text";
  s.line_of_row = io::DataLines(text);
  s.x_m = m.col(0);
  s.left_m = m.col(1);
  s.right_m = m.col(ncol - 1);
  s.left_name = "column 2";
  if (ncol == 3) s.right_name = "column 3";
  CheckSamples(s, "column 1 (x)");
  return s;
}

// The profile columns of a CSV: --column's, else left_m and right_m, else
// the one column besides x_m.
std::vector<std::string> ProfileColumns(const io::CsvTable& t, const MeasuredRoadOptions& o) {
  if (!o.columns.empty()) return o.columns;
  if (t.Has("left_m") && t.Has("right_m")) return {"left_m", "right_m"};
  std::vector<std::string> cols;
  for (const std::string& n : t.names)
    if (n != "x_m") cols.push_back(n);
  if (cols.size() != 1)
    throw InputError({t.source, t.header_line, "--column"},
                     "give the profile column(s) with --column LEFT[,RIGHT] (the file has " +
                         std::to_string(cols.size()) + " columns besides x_m)");
  return cols;
}

ProfileSamples CsvSamples(const std::string& path, std::string_view text,
                          const MeasuredRoadOptions& o) {
  const io::CsvTable t = io::ParseCsv(text, path);
  const std::vector<std::string> cols = ProfileColumns(t, o);
  ProfileSamples s;
  s.source = path;
  s.format = "CSV";
  s.x_m = t.Column("x_m");
  s.left_m = t.Column(cols[0]);
  s.left_name = cols[0];
  if (cols.size() == 2) {
    s.right_m = t.Column(cols[1]);
    s.right_name = cols[1];
  } else {
    s.right_m = s.left_m;
  }
  s.line_of_row = t.line_of_row;
  if (t.rows() < 2) throw InputError({path, t.LineOf(0), "x_m"}, "need at least two samples");
  CheckSamples(s, "x_m");
  return s;
}

}  // namespace

ProfileSamples ReadProfileSamples(const std::string& path, const MeasuredRoadOptions& o) {
  o.Validate();
  const std::string bytes = io::ReadFile(path);
  if (LooksLikeCrg(path, bytes)) return CrgSamples(path, bytes, o);
  io::RequireUtf8Text(bytes, path);
  std::string_view text = bytes;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  const int ncol = NumericColumns(text);
  if (ncol > 0) return NumericTextSamples(path, text, ncol, o);
  return CsvSamples(path, text, o);
}

Vec ResampleLinear(const Vec& x, const Vec& z, double x_start, double dx, Eigen::Index n) {
  Vec out(n);
  const Eigen::Index m = x.size();
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double xi = x_start + dx * static_cast<double>(i);
    while (j + 2 < m && x[j + 1] <= xi) ++j;
    const double f = std::clamp((xi - x[j]) / (x[j + 1] - x[j]), 0.0, 1.0);
    out[i] = f == 0.0 ? z[j] : f == 1.0 ? z[j + 1] : (1.0 - f) * z[j] + f * z[j + 1];
  }
  return out;
}

namespace {

// "uneven spacing (lo..hi m)" of the samples.
std::string SpacingRange(const Vec& x) {
  double lo = INFINITY, hi = 0;
  for (Eigen::Index i = 1; i < x.size(); ++i) {
    lo = std::min(lo, x[i] - x[i - 1]);
    hi = std::max(hi, x[i] - x[i - 1]);
  }
  return "uneven spacing (" + FormatNumber(lo, 4) + ".." + FormatNumber(hi, 4) + " m)";
}

// One line on what ToRoadProfile did with the samples.
std::string DescribeConversion(const ProfileSamples& s, const RoadProfile& r, bool keep,
                               const MeasuredRoadOptions& o) {
  const Eigen::Index m = s.x_m.size();
  const double x0 = s.x_m[0], x_end = s.x_m[m - 1];
  const double own = (x_end - x0) / static_cast<double>(m - 1);
  const double shift = o.right_shift_m;
  std::string d = s.format + " " + s.source + ": " + std::to_string(m) + " samples, x " +
                  FormatNumber(x0, 10) + ".." + FormatNumber(x_end, 10) + " m; ";
  if (keep) {
    d += "even spacing " + FormatNumber(own) + " m kept";
  } else if (s.evenly_spaced()) {
    d += "resampled from " + FormatNumber(own) + " m to " + FormatNumber(r.spacing_m) +
         " m by linear interpolation";
  } else {
    d += SpacingRange(s.x_m) + " resampled to " + FormatNumber(r.spacing_m) +
         " m by linear interpolation";
  }
  if (s.two_tracks())
    d += "; left = " + s.left_name + ", right = " + s.right_name;
  else if (shift > 0.0)
    d += "; one track (" + s.left_name + "): left = it, right = it " + FormatNumber(shift) +
         " m further on";
  else
    d += "; one track (" + s.left_name + "): right = left";
  if (s.format.rfind("OpenCRG", 0) == 0) d += " (bilinear in the CRG grid)";
  d += "; detrend " + signal::DetrendName(o.detrend);
  return d;
}

// The number of samples at the road's spacing (from x0 to the end, less a
// right-track shift); InputError if not even one spacing fits, or too many.
double SampleCount(const ProfileSamples& s, double spacing_m, double shift) {
  const double x0 = s.x_m[0], x_end = s.x_m[s.x_m.size() - 1];
  const double usable = x_end - x0 - shift;
  if (!(usable >= spacing_m))
    throw InputError({s.source, 0, shift > 0.0 ? "--right-shift" : "--spacing"},
                     "the profile (" + FormatNumber(x_end - x0) + " m" +
                         (shift > 0.0 ? ", less the shift of " + FormatNumber(shift) + " m" : "") +
                         ") is shorter than one sample spacing of " + FormatNumber(spacing_m) +
                         " m");
  const double count = std::floor(usable / spacing_m + 1e-9) + 1.0;
  if (count - 1 > kMaxRoadSamples)
    throw InputError({s.source, 0, "--spacing"},
                     FormatNumber(count) + " samples per track, above roadprof's limit of " +
                         FormatNumber(kMaxRoadSamples) + " for a road (widen --spacing)");
  return count;
}

}  // namespace

RoadProfile ToRoadProfile(const ProfileSamples& s, const MeasuredRoadOptions& o,
                          MeasuredRoadInfo* info) {
  o.Validate();
  const Eigen::Index m = s.x_m.size();
  const double x0 = s.x_m[0], x_end = s.x_m[m - 1];
  const bool even = s.evenly_spaced();
  const double own = (x_end - x0) / static_cast<double>(m - 1);
  const double shift = o.right_shift_m;
  if (shift > 0.0 && s.two_tracks())
    throw InputError({s.source, 0, "--right-shift"},
                     "the source has two tracks (" + s.left_name + ", " + s.right_name +
                         "); a shifted right track is for one-track sources");
  RoadProfile r;
  r.x0_m = x0;
  r.spacing_m = !std::isnan(o.spacing_m) ? o.spacing_m : even ? own : kDefaultMeasuredSpacing_m;
  const bool keep = even && std::abs(r.spacing_m - own) <= 1e-9 * own && shift == 0.0;
  const double count = SampleCount(s, r.spacing_m, shift);
  if (keep) {
    r.left_m = s.left_m;
    r.right_m = s.right_m;
  } else {
    const Eigen::Index n = static_cast<Eigen::Index>(count);
    r.left_m = ResampleLinear(s.x_m, s.left_m, x0, r.spacing_m, n);
    r.right_m = ResampleLinear(s.x_m, s.right_m, x0 + shift, r.spacing_m, n);
  }
  Detrend(r.left_m, x0, r.spacing_m, o.detrend);
  Detrend(r.right_m, x0, r.spacing_m, o.detrend);
  // The road as written must read back (road limits, profile.h).
  RequireRoadLimits(r, s.source, keep ? s.line_of_row : std::vector<int>{},
                    keep ? "x" : "--spacing");
  if (info) {
    info->samples_summary.source = s.source;
    info->samples_summary.format = s.format;
    info->samples_summary.left_name = s.left_name;
    info->samples_summary.right_name = s.right_name;
    info->resampled = !keep;
    info->description = DescribeConversion(s, r, keep, o);
  }
  return r;
}

RoadProfile ReadMeasuredRoad(const std::string& path, const MeasuredRoadOptions& o,
                             MeasuredRoadInfo* info) {
  return ToRoadProfile(ReadProfileSamples(path, o), o, info);
}

}  // namespace roadprof::road
