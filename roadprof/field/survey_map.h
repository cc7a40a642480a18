#pragma once
// A survey on a map and in a figure: the segments of field/survey.h with
// their positions (a run's GPS track, vehicle/gps.h) as GeoJSON, and a
// figure of IRI along the chainage with the IRI condition bands.
//
// GeoJSON (RFC 7946): one FeatureCollection; one Feature per segment and
// wheel track, its geometry a LineString along the track from the
// segment's start to its end (a point every point_spacing_m, positions
// interpolated in distance), coordinates [longitude, latitude] in WGS 84
// degrees (RFC 7946 section 3.1.1: longitude first) rounded to 1e-7 degree
// (about 1 cm, section 11.2's advice on precision), and the properties
// iri_m_per_km, iso_class, gd_n0_m3, start_m, end_m, track ("left",
// "right"), estimator and run. The two tracks of a segment share one line
// (the vehicle's position), told apart by `track`: a map styles by it.
//
// Condition bands. FHWA rates pavement ride quality by IRI: "good" below
// 95 in/mi (1.50 m/km), "acceptable" up to 170 in/mi (2.68 m/km), "poor"
// (not acceptable) above (U.S. DOT FHWA/FTA, "Status of the Nation's
// Highways, Bridges, and Transit: Conditions and Performance", report to
// Congress, e.g. the 23rd edition, 2019, pavement ride quality; the same
// thresholds since the 1990s editions). These are for highways at speed;
// an agency's own thresholds replace them by flag. The figure colours the
// route by the mean of the two tracks' IRI (the mean roughness index, MRI,
// of Sayers and Karamihas, "The Little Book of Profiling", UMTRI 1998).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/field/survey.h"
#include "roadprof/io/field_info.h"
#include "roadprof/vehicle/gps.h"

namespace roadprof::field {

// 1 in/mi in m/km: 0.0254 m per 1.609344 km.
inline constexpr double kMPerKmPerInPerMi = 0.0254 / 1.609344;
// Plausible IRI thresholds: above 0, below 50 m/km (a rough unpaved road is 10-20).
inline constexpr Range kIriThresholdRange{0, 50, true, false, "m/km"};

struct ConditionBands {
  double good_max_m_per_km = 95 * kMPerKmPerInPerMi;         // FHWA "good" below
  double acceptable_max_m_per_km = 170 * kMPerKmPerInPerMi;  // FHWA "acceptable" up to
  // 0 < good < acceptable; throws InputError naming the flag.
  void Validate() const;
  // "good", "acceptable" or "poor" for an IRI in m/km.
  const char* Of(double iri_m_per_km) const;

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "iri_good",
                .help = "IRI below which a segment is 'good' in --plot, m/km (default FHWA's "
                        "95 in/mi)",
                .scope = kOnCommandLine,
                .range = kIriThresholdRange},
      good_max_m_per_km);
    v(FieldInfo{.key = "iri_acceptable",
                .help = "IRI up to which a segment is 'acceptable' in --plot (above: 'poor'), "
                        "m/km (default FHWA's 170 in/mi)",
                .scope = kOnCommandLine,
                .range = kIriThresholdRange},
      acceptable_max_m_per_km);
  }
};

// The positions of a run's rows: distance (non-decreasing) and WGS 84
// track; or, for a run read in blocks (TrackSampler), only the positions
// at the distances a survey's table, map and figure ask for
// (SurveyPositionPoints).
struct TrackPositions {
  Vec x_m;                                     // [n]
  Vec lat_deg, lon_deg;                        // [n], or empty: no track
  std::vector<double> point_x_m = {};          // increasing, or empty: the rows above
  std::vector<vehicle::LatLon> point_at = {};  // [point_x_m.size()]
  bool Has() const {
    return (lat_deg.size() > 0 && lat_deg.size() == x_m.size()) || !point_x_m.empty();
  }
  // vehicle::PositionAtDistance along the rows; of the sampled points, x
  // must be one of them (a bug otherwise).
  vehicle::LatLon At(double x) const;
};

struct GeoJsonOptions {
  double point_spacing_m = 10;  // between the points of a segment's line, > 0
  std::string estimator;        // "kalman", "narx", "field"
  std::string run;              // the run's name, "" to leave the property out
};

// Every distance at which the survey table (each segment's start and end),
// SurveyGeoJson (a point every point_spacing_m) and SaveSurveyFigure (the
// route) ask for a position, for `segments` (their start_m and end_m),
// increasing, each once.
std::vector<double> SurveyPositionPoints(const std::vector<SurveySegment>& segments,
                                         double point_spacing_m);

// PositionAtDistance at given distances (increasing) over rows that come
// one at a time (x_m non-decreasing, the held fixes already interpolated:
// vehicle::HeldTrackStream): the same positions, bit for bit, from the two
// rows around each distance. Memory: the points.
class TrackSampler {
 public:
  explicit TrackSampler(std::vector<double> points_x_m);
  void Row(double x_m, const vehicle::LatLon& position);
  // The positions at the points (no track: none given rows).
  TrackPositions Finish();

 private:
  std::vector<double> x_;
  std::vector<vehicle::LatLon> at_;
  size_t next_ = 0;
  long rows_ = 0;
  double prev_x_ = 0;
  vehicle::LatLon prev_;
};

// AddSegmentPositions from either form of TrackPositions (nothing without a track).
void AddSegmentPositions(std::vector<SurveySegment>* segments, const TrackPositions& track);

// The FeatureCollection of the segments (InputError if `track` has no
// positions: field "lat_deg").
nlohmann::json SurveyGeoJson(const std::vector<SurveySegment>& segments,
                             const TrackPositions& track, const GeoJsonOptions& options);
// Written atomically, one feature per line.
void WriteGeoJson(const std::string& path, const nlohmann::json& collection);
// WriteGeoJson(path, SurveyGeoJson(...)), the same bytes, a feature at a
// time: a long survey's map is never held whole (as a JSON tree a feature
// takes about 2 KB, 80 MB for 1000 km).
void WriteSurveyGeoJson(const std::string& path, const std::vector<SurveySegment>& segments,
                        const TrackPositions& track, const GeoJsonOptions& options);
// Concatenates the features of several collections (many runs, one map).
nlohmann::json MergeGeoJson(const std::vector<nlohmann::json>& collections);

// Saves the survey figure (PNG or SVG by the extension of `path`): IRI
// along the chainage for both tracks over the condition bands, and, when
// `track` has positions, the route in longitude and latitude coloured by
// the condition of each segment's mean IRI. `title` names the run.
void SaveSurveyFigure(const std::vector<SurveySegment>& segments, const TrackPositions& track,
                      const ConditionBands& bands, const std::string& title,
                      const std::string& path);

}  // namespace roadprof::field
