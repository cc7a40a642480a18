#include "roadprof/field/survey.h"

#include <cmath>
#include <cstdio>
#include <utility>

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

// Survey's IRI settings on `grid` (after its checks of the options).
road::IriOptions SurveyIri(const DistanceGrid& grid, const SurveyOptions& o) {
  o.Validate();
  if (!(o.segment_m >= 20 * grid.spacing_m))
    throw InputError({"", 0, "--segment"}, "segment must span at least 20 grid samples");
  road::IriOptions iri;
  iri.segment_m = o.segment_m;
  const double first_x = grid.x0_m - 1e-9 * o.segment_m;
  iri.start_m = std::isnan(o.start_m) ? std::ceil(first_x / o.segment_m) * o.segment_m : o.start_m;
  return iri;
}

// The IRI layout's refusals: the start is ours (segments aligned to
// multiples of their length), so whatever it refuses is the segment
// length's doing.
[[noreturn]] void RethrowLayout(const InputError& e, const DistanceGrid& grid,
                                const road::IriOptions& iri) {
  if (e.where().field != "start" && e.where().field != "segment") throw e;
  throw InputError({"", 0, "--segment"},
                   "no whole segment of " + FormatNumber(iri.segment_m) +
                       " m (from x = " + FormatNumber(iri.start_m) +
                       " m, a multiple of the length) fits in " + FormatNumber(grid.x0_m) + ".." +
                       FormatNumber(grid.x0_m + (grid.size - 1) * grid.spacing_m) +
                       " m: use a shorter --segment");
}

// Grid samples per segment, and where segment `start_m`'s class fit starts.
long PerSegment(const DistanceGrid& grid, const SurveyOptions& o) {
  return static_cast<long>(std::floor(o.segment_m / grid.spacing_m + 1e-9));
}
long FirstSample(const DistanceGrid& grid, double start_m) {
  return static_cast<long>(std::llround((start_m - grid.x0_m) / grid.spacing_m));
}

// A segment of the survey from its IRI and its grid samples z [len].
SurveySegment MakeSegment(const char* track, const road::IriSegment& iri, const Vec& z,
                          double spacing_m, const SurveyOptions& o) {
  SurveySegment seg;
  seg.track = track;
  seg.start_m = iri.start_m;
  seg.end_m = iri.end_m;
  seg.iri_m_per_km = iri.iri_m_per_km;
  signal::WelchOptions w;
  w.segment_length = signal::DefaultSegmentLength(z.size());
  road::ClassFitOptions fit;
  fit.n_min_cpm = o.class_band_min_cycle_per_m;
  fit.n_max_cpm = o.class_band_max_cycle_per_m;
  const road::ClassFit f = FitSegmentClass(z, spacing_m, w, fit);
  seg.gd_n0_m3 = f.gd_n0_m3;
  seg.iso_class = road::ClassOfGd(f.gd_n0_m3);
  return seg;
}

const char* TrackName(long side) { return side == 0 ? "left" : "right"; }

// An InputError of the survey of `source` (naming no file) named after it.
[[noreturn]] void RethrowForSource(const InputError& e, const std::string& source) {
  if (!e.where().file.empty() || source.empty()) throw e;
  throw InputError({source, e.where().line, e.where().field}, e.bare_message());
}

}  // namespace

std::vector<SurveySegment> Survey(const DistanceGrid& grid, const Mat& tracks,
                                  const SurveyOptions& o) {
  const road::IriOptions iri = SurveyIri(grid, o);
  const long per = PerSegment(grid, o);
  std::vector<SurveySegment> out;
  for (long side = 0; side < tracks.cols(); ++side) {
    const Vec z = tracks.col(side);
    std::vector<road::IriSegment> iris;
    try {
      iris = road::ComputeIri(z, grid.x0_m, grid.spacing_m, iri);
    } catch (const InputError& e) {
      RethrowLayout(e, grid, iri);
    }
    for (size_t s = 0; s < iris.size(); ++s) {
      const long first = FirstSample(grid, iris[s].start_m);
      const long len = std::min(per, grid.size - first);
      out.push_back(
          MakeSegment(TrackName(side), iris[s], z.segment(first, len), grid.spacing_m, o));
    }
  }
  return out;
}

SurveyStream::SurveyStream(double first_x_m, double last_x_m, double spacing_m,
                           const SurveyOptions& options, std::string source)
    : grid_(GridBetween(first_x_m, last_x_m, spacing_m)),
      o_(options),
      source_(std::move(source)),
      bins_(grid_, 2, [this](long j, const double* z) { Point(j, z); }) {
  try {
    const road::IriOptions iri = SurveyIri(grid_, o_);
    per_ = PerSegment(grid_, o_);
    for (int side = 0; side < 2; ++side) {
      try {
        tracks_[side].iri =
            std::make_unique<road::IriStream>(grid_.size, grid_.x0_m, grid_.spacing_m, iri);
      } catch (const InputError& e) {
        RethrowLayout(e, grid_, iri);
      }
    }
  } catch (const InputError& e) {
    RethrowForSource(e, source_);
  }
}

SurveyStream::~SurveyStream() = default;

std::vector<SurveySegment> SurveyStream::Planned() const {
  std::vector<SurveySegment> out;
  const road::IriStream& iri = *tracks_[0].iri;
  for (long k = 0; k < iri.segments(); ++k) {
    const road::IriSegment s = iri.Layout(k);
    SurveySegment seg;
    seg.start_m = s.start_m;
    seg.end_m = s.end_m;
    out.push_back(seg);
  }
  return out;
}

void SurveyStream::Row(double x_m, double left_m, double right_m) {
  const double v[2] = {left_m, right_m};
  try {
    bins_.Push(x_m, v);
  } catch (const InputError& e) {
    RethrowForSource(e, source_);
  }
}

// A grid point of both tracks: to the IRI, and to each segment's class
// fit once its samples are in (the samples kept from the first segment
// not yet sent on).
void SurveyStream::Point(long j, const double* z) {
  for (int side = 0; side < 2; ++side) {
    Track& t = tracks_[side];
    t.iri->Push(z[side]);
    for (const road::IriSegment& s : t.iri->Take()) t.pending.push_back(s);
    if (t.next < t.iri->segments() && j >= FirstSample(grid_, t.iri->Layout(t.next).start_m)) {
      if (t.samples.empty()) t.first = j;
      t.samples.push_back(z[side]);
    }
    while (!t.pending.empty()) {
      const road::IriSegment& s = t.pending.front();
      const long first = FirstSample(grid_, s.start_m);
      const long len = std::min(per_, grid_.size - first);
      if (j + 1 < first + len) break;
      Vec samples(len);
      for (long i = 0; i < len; ++i)
        samples[i] = t.samples[static_cast<size_t>(first - t.first + i)];
      t.done.push_back(MakeSegment(TrackName(side), s, samples, grid_.spacing_m, o_));
      t.pending.pop_front();
      ++t.next;
      // Drop the samples before the next segment's first.
      const long keep =
          t.next < t.iri->segments() ? FirstSample(grid_, t.iri->Layout(t.next).start_m) : j + 1;
      while (!t.samples.empty() && t.first < keep) {
        t.samples.pop_front();
        ++t.first;
      }
    }
  }
}

std::vector<SurveySegment> SurveyStream::Finish() {
  try {
    bins_.Finish();
    for (Track& t : tracks_) {
      t.iri->Finish();
      ROADPROF_CHECK(t.pending.empty() && t.next == t.iri->segments(),
                     "a survey segment left over");
    }
  } catch (const InputError& e) {
    RethrowForSource(e, source_);
  }
  std::vector<SurveySegment> out = std::move(tracks_[0].done);
  out.insert(out.end(), tracks_[1].done.begin(), tracks_[1].done.end());
  return out;
}

std::vector<SurveySegment> SurveyRunEstimate(const Vec& x_m, const Mat& road_m, double spacing_m,
                                             const SurveyOptions& options,
                                             const std::string& source) {
  const DistanceGrid grid = GridInside(x_m, spacing_m, source);
  try {
    return Survey(grid, ToDistance(x_m, road_m.leftCols(2), grid), options);
  } catch (const InputError& e) {  // the run's name on what its survey refused
    RethrowForSource(e, source);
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
