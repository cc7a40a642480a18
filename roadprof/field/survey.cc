#include "roadprof/field/survey.h"

#include <cmath>
#include <cstdio>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/road/classify.h"
#include "roadprof/road/iri.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/signal/welch.h"
#include "roadprof/vehicle/gps.h"

namespace roadprof::field {

void SurveyOptions::Validate() const {
  RequireIn(segment_m, kSurveySegmentRange, "--segment");
  if (!(class_band_min_cycle_per_m > 0 && class_band_max_cycle_per_m > class_band_min_cycle_per_m))
    throw InputError({"", 0, "--class-band"}, "class band needs 0 < min < max");
}

namespace {

// The class of one segment; a segment too short for the class band is the
// segment length's fault (--segment), whatever the class fit calls it.
road::ClassFit FitSegmentClass(const Vec& z, double spacing_m, const signal::WelchOptions& w,
                               const road::ClassFitOptions& fit) {
  try {
    return road::FitIsoClass(signal::WelchPsd(z, 1 / spacing_m, w), fit);
  } catch (const InputError& e) {
    if (e.where().field != "band") throw;
    throw InputError({"", 0, "--segment"},
                     "a segment of " + FormatNumber(static_cast<double>(z.size()) * spacing_m) +
                         " m (" + std::to_string(z.size()) +
                         " grid samples) is too short for an ISO 8608 class fit in " +
                         FormatNumber(fit.n_min_cpm) + ".." + FormatNumber(fit.n_max_cpm) +
                         " cycle/m (too few PSD bins): use a longer --segment");
  }
}

}  // namespace

std::vector<SurveySegment> Survey(const DistanceGrid& grid, const Mat& tracks,
                                  const SurveyOptions& o) {
  o.Validate();
  if (!(o.segment_m >= 20 * grid.spacing_m))
    throw InputError({"", 0, "--segment"}, "segment must span at least 20 grid samples");
  road::IriOptions iri;
  iri.segment_m = o.segment_m;
  const double first_x = grid.x0_m - 1e-9 * o.segment_m;
  iri.start_m = std::isnan(o.start_m) ? std::ceil(first_x / o.segment_m) * o.segment_m : o.start_m;
  const long per = static_cast<long>(std::floor(o.segment_m / grid.spacing_m + 1e-9));
  std::vector<SurveySegment> out;
  for (long side = 0; side < tracks.cols(); ++side) {
    const Vec z = tracks.col(side);
    std::vector<road::IriSegment> iris;
    try {
      iris = road::ComputeIri(z, grid.x0_m, grid.spacing_m, iri);
    } catch (const InputError& e) {
      // The start is ours (segments aligned to multiples of their length),
      // so whatever the IRI layout refuses is the segment length's doing.
      if (e.where().field != "start" && e.where().field != "segment") throw;
      throw InputError({"", 0, "--segment"},
                       "no whole segment of " + FormatNumber(o.segment_m) +
                           " m (from x = " + FormatNumber(iri.start_m) +
                           " m, a multiple of the length) fits in " + FormatNumber(grid.x0_m) +
                           ".." + FormatNumber(grid.x0_m + (grid.size - 1) * grid.spacing_m) +
                           " m: use a shorter --segment");
    }
    for (size_t s = 0; s < iris.size(); ++s) {
      SurveySegment seg;
      seg.track = side == 0 ? "left" : "right";
      seg.start_m = iris[s].start_m;
      seg.end_m = iris[s].end_m;
      seg.iri_m_per_km = iris[s].iri_m_per_km;
      const long first =
          static_cast<long>(std::llround((seg.start_m - grid.x0_m) / grid.spacing_m));
      const long len = std::min(per, grid.size - first);
      signal::WelchOptions w;
      w.segment_length = signal::DefaultSegmentLength(len);
      road::ClassFitOptions fit;
      fit.n_min_cpm = o.class_band_min_cycle_per_m;
      fit.n_max_cpm = o.class_band_max_cycle_per_m;
      const road::ClassFit f = FitSegmentClass(z.segment(first, len), grid.spacing_m, w, fit);
      seg.gd_n0_m3 = f.gd_n0_m3;
      seg.iso_class = road::ClassOfGd(f.gd_n0_m3);
      out.push_back(seg);
    }
  }
  return out;
}

std::vector<SurveySegment> SurveyRunEstimate(const Vec& x_m, const Mat& road_m, double spacing_m,
                                             const SurveyOptions& options,
                                             const std::string& source) {
  const DistanceGrid grid = GridInside(x_m, spacing_m, source);
  try {
    return Survey(grid, ToDistance(x_m, road_m.leftCols(2), grid), options);
  } catch (const InputError& e) {  // the run's name on what its survey refused
    if (!e.where().file.empty() || source.empty()) throw;
    throw InputError({source, e.where().line, e.where().field}, e.bare_message());
  }
}

void AddSegmentPositions(std::vector<SurveySegment>* segments, const Vec& x_m, const Vec& lat_deg,
                         const Vec& lon_deg) {
  if (lat_deg.size() == 0) return;
  for (SurveySegment& s : *segments) {
    const vehicle::LatLon a = vehicle::PositionAtDistance(x_m, lat_deg, lon_deg, s.start_m);
    const vehicle::LatLon b = vehicle::PositionAtDistance(x_m, lat_deg, lon_deg, s.end_m);
    s.start_lat_deg = a.lat_deg;
    s.start_lon_deg = a.lon_deg;
    s.end_lat_deg = b.lat_deg;
    s.end_lon_deg = b.lon_deg;
  }
}

namespace {

bool AnyPosition(const std::vector<SurveySegment>& segments) {
  for (const auto& s : segments)
    if (s.HasPosition()) return true;
  return false;
}

const char* kSurveyHeader = "track,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class";
const char* kPositionHeader = ",start_lat_deg,start_lon_deg,end_lat_deg,end_lon_deg";

// One row of the survey table (with the position cells when `positions`:
// 1e-7 degree is about 1 cm, below any GPS fix's error).
std::string SurveyRow(const SurveySegment& s, bool positions) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s,%.6g,%.6g,%.6g,%.6g,%c", s.track.c_str(), s.start_m, s.end_m,
                s.iri_m_per_km, s.gd_n0_m3, s.iso_class);
  std::string row = buf;
  if (positions) {
    if (s.HasPosition())
      std::snprintf(buf, sizeof buf, ",%.7f,%.7f,%.7f,%.7f", s.start_lat_deg, s.start_lon_deg,
                    s.end_lat_deg, s.end_lon_deg);
    else
      std::snprintf(buf, sizeof buf, ",,,,");
    row += buf;
  }
  return row + "\n";
}

}  // namespace

void WriteSurveyCsv(const std::string& path, const std::vector<SurveySegment>& segments,
                    const std::vector<std::string>& comments) {
  std::string text;
  for (const auto& c : comments) text += "# " + c + "\n";
  const bool positions = AnyPosition(segments);
  text += std::string(kSurveyHeader) + (positions ? kPositionHeader : "") + "\n";
  for (const auto& s : segments) text += SurveyRow(s, positions);
  io::WriteFileAtomic(path, text);
}

void WriteMergedSurveyCsv(const std::string& path, const std::vector<RunSurvey>& runs,
                          const std::vector<std::string>& comments) {
  bool positions = false;
  for (const auto& r : runs) positions = positions || AnyPosition(r.segments);
  std::string text;
  for (const auto& c : comments) text += "# " + c + "\n";
  text += std::string("run,") + kSurveyHeader + (positions ? kPositionHeader : "") + "\n";
  for (const auto& r : runs)
    for (const auto& s : r.segments) text += r.run + "," + SurveyRow(s, positions);
  io::WriteFileAtomic(path, text);
}

}  // namespace roadprof::field
