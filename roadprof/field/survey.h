#pragma once
// The survey: IRI and ISO 8608 class per segment and wheel track, from
// profiles on a distance grid (what road agencies buy).
//
// IRI per segment by road::ComputeIri (ASTM E1926). The class per segment
// from the segment's Welch PSD (Hann, segments of a quarter of the segment
// length rounded down to a power of two), Gd(n0) fitted with w = 2 over
// [class_band_min, class_band_max] (road/classify.h). A 100 m segment at
// 0.1 m spacing has 1000 samples and about 7 averaged Welch segments of 25.6
// m, resolution 0.039 cycle/m: 23 bins in 0.1-1 cycle/m.
#include <cmath>
#include <string>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/field/distance.h"
#include "roadprof/io/field_info.h"

namespace roadprof::field {

struct SurveyOptions {
  double segment_m = 100;  // > 0
  // First segment's start, m; NaN: the first multiple of segment_m on the
  // grid, so that segments sit at round chainages (0, 100, 200 ... as
  // `roadprof iri` of the road from x = 0) whatever the run's start.
  double start_m = NAN;
  double class_band_min_cycle_per_m = 0.1;
  double class_band_max_cycle_per_m = 1.0;
  // Throws InputError naming the flag of the field.
  void Validate() const;

  // The survey's settings that `roadprof estimate --iri-out` takes by flag.
  template <class V>
  void VisitFields(V& v) {
    v(io::FieldInfo{.key = "segment",
                    .help = "Survey segment length for --iri-out, m",
                    .scope = io::kOnCommandLine,
                    .range = kSurveySegmentRange},
      segment_m);
  }
};

struct SurveySegment {
  std::string track;  // "left" or "right"
  double start_m = 0, end_m = 0;
  double iri_m_per_km = 0;
  double gd_n0_m3 = 0;
  char iso_class = '?';
};

// tracks [grid.size x 2] (left, right) on `grid`.
std::vector<SurveySegment> Survey(const DistanceGrid& grid, const Mat& tracks,
                                  const SurveyOptions& options);

// From an estimate at a run's rows (road_fl..road_rr [n x 4], front axle at
// x_m): the front wheels' columns moved to a grid of `spacing_m`.
// `source` names the run in messages (a grid too large for it, GridInside).
std::vector<SurveySegment> SurveyRunEstimate(const Vec& x_m, const Mat& road_m, double spacing_m,
                                             const SurveyOptions& options,
                                             const std::string& source = "");

// CSV: track,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class; written atomically.
void WriteSurveyCsv(const std::string& path, const std::vector<SurveySegment>& segments,
                    const std::vector<std::string>& comments);

}  // namespace roadprof::field
