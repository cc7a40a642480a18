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
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/field/distance.h"
#include "roadprof/io/field_info.h"
#include "roadprof/road/iri.h"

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
  // WGS 84 position of the segment's start and end, degrees: NaN when the
  // run has no track (AddSegmentPositions).
  double start_lat_deg = NAN, start_lon_deg = NAN;
  double end_lat_deg = NAN, end_lon_deg = NAN;
  bool HasPosition() const { return std::isfinite(start_lat_deg); }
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

// SurveyRunEstimate fed the estimate's rows one at a time, as they leave a
// streamed estimator: the same segments, bit for bit (the bins of
// DistanceStream, the IRI of road::IriStream, each segment's class fit on
// its own grid samples). The run's first and last x_m are known first (a
// run stream reads them on opening): the grid, the segments' layout and
// its refusals come from them. Memory: a segment's grid samples per track
// and the segment list, whatever the run's length; the grid is never held,
// so GridInside's size limit does not apply. InputErrors name `source`.
class SurveyStream {
 public:
  SurveyStream(double first_x_m, double last_x_m, double spacing_m, const SurveyOptions& options,
               std::string source);
  ~SurveyStream();
  SurveyStream(const SurveyStream&) = delete;
  SurveyStream& operator=(const SurveyStream&) = delete;
  // The segments the survey will hold (start_m, end_m; track and values
  // left empty), in order: for the positions a track must give them.
  std::vector<SurveySegment> Planned() const;
  // The next row: the front axle's x_m (increasing) and the front wheels' estimates.
  void Row(double x_m, double left_m, double right_m);
  // The survey, as SurveyRunEstimate orders it (left, then right).
  std::vector<SurveySegment> Finish();

 private:
  void Point(long j, const double* z);
  struct Track {
    std::unique_ptr<road::IriStream> iri;
    std::deque<road::IriSegment> pending;  // IRI done, class fit waiting for samples
    std::deque<double> samples;            // grid samples from index `first`
    long first = 0, next = 0;              // next: the segment to send next
    std::vector<SurveySegment> done;
  };
  DistanceGrid grid_;
  SurveyOptions o_;
  std::string source_;
  long per_ = 0;
  Track tracks_[2];
  DistanceStream bins_;
};

// Sets each segment's start and end positions from a track: the run's rows
// at distances x_m (the front axle, where the GPS antenna is taken to be)
// and positions lat_deg, lon_deg (vehicle/gps.h), linear between rows. The
// left and right tracks get the same positions (the vehicle's, not the
// wheel paths'). Does nothing when lat_deg is empty.
void AddSegmentPositions(std::vector<SurveySegment>* segments, const Vec& x_m, const Vec& lat_deg,
                         const Vec& lon_deg);

// CSV: track,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class, and
// start_lat_deg,start_lon_deg,end_lat_deg,end_lon_deg when the segments have
// positions; written atomically.
void WriteSurveyCsv(const std::string& path, const std::vector<SurveySegment>& segments,
                    const std::vector<std::string>& comments);

// One run's survey, for a table of many runs.
struct RunSurvey {
  std::string run;  // the run's name (its file name without .csv)
  std::vector<SurveySegment> segments;
};

// The merged table of many runs: a first column `run`, then the columns of
// WriteSurveyCsv (the position columns when any run has them, empty cells
// for a run without), runs in the given order; written atomically.
void WriteMergedSurveyCsv(const std::string& path, const std::vector<RunSurvey>& runs,
                          const std::vector<std::string>& comments);

}  // namespace roadprof::field
