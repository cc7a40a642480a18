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

void WriteSurveyCsv(const std::string& path, const std::vector<SurveySegment>& segments,
                    const std::vector<std::string>& comments) {
  std::string text;
  for (const auto& c : comments) text += "# " + c + "\n";
  text += "track,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class\n";
  char buf[160];
  for (const auto& s : segments) {
    std::snprintf(buf, sizeof buf, "%s,%.6g,%.6g,%.6g,%.6g,%c\n", s.track.c_str(), s.start_m,
                  s.end_m, s.iri_m_per_km, s.gd_n0_m3, s.iso_class);
    text += buf;
  }
  io::WriteFileAtomic(path, text);
}

}  // namespace roadprof::field
