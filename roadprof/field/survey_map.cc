#include "roadprof/field/survey_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/plot/figure.h"
#include "roadprof/vehicle/gps.h"

namespace roadprof::field {

void ConditionBands::Validate() const {
  RequireIn(good_max_m_per_km, kIriThresholdRange, "--iri-good");
  RequireIn(acceptable_max_m_per_km, kIriThresholdRange, "--iri-acceptable");
  Require(acceptable_max_m_per_km > good_max_m_per_km, "--iri-acceptable",
          "must be above --iri-good (" + FormatNumber(good_max_m_per_km) + " m/km)");
}

const char* ConditionBands::Of(double iri) const {
  return iri < good_max_m_per_km ? "good" : iri <= acceptable_max_m_per_km ? "acceptable" : "poor";
}

namespace {

// A number as the tables print it (6 significant digits).
double Rounded(double v, const char* format = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return std::stod(buf);
}

nlohmann::json Point(const vehicle::LatLon& p) {
  return nlohmann::json::array({Rounded(p.lon_deg, "%.7f"), Rounded(p.lat_deg, "%.7f")});
}

}  // namespace

vehicle::LatLon TrackPositions::At(double x) const {
  if (point_x_m.empty()) return vehicle::PositionAtDistance(x_m, lat_deg, lon_deg, x);
  const auto it = std::lower_bound(point_x_m.begin(), point_x_m.end(), x);
  ROADPROF_CHECK(it != point_x_m.end() && *it == x, "a position the track sampler did not keep");
  return point_at[static_cast<size_t>(it - point_x_m.begin())];
}

namespace {

// The distances of a segment's GeoJSON line: a point every `spacing` from
// its start, and its end.
std::vector<double> LinePoints(const SurveySegment& s, double spacing) {
  const long steps =
      std::max(1L, static_cast<long>(std::ceil((s.end_m - s.start_m) / spacing - 1e-9)));
  std::vector<double> x;
  for (long k = 0; k <= steps; ++k) x.push_back(k == steps ? s.end_m : s.start_m + k * spacing);
  return x;
}

// The distances of a segment's stretch of the figure's route.
std::vector<double> RoutePoints(const SurveySegment& s) {
  const long steps = std::max(2L, static_cast<long>(std::ceil((s.end_m - s.start_m) / 10)));
  std::vector<double> x;
  for (long k = 0; k <= steps; ++k)
    x.push_back(s.start_m + (s.end_m - s.start_m) * static_cast<double>(k) / steps);
  return x;
}

}  // namespace

std::vector<double> SurveyPositionPoints(const std::vector<SurveySegment>& segments,
                                         double point_spacing_m) {
  ROADPROF_CHECK(point_spacing_m > 0, "point spacing must be > 0");
  std::vector<double> x;
  for (const SurveySegment& s : segments) {
    x.push_back(s.start_m);
    x.push_back(s.end_m);
    for (double p : LinePoints(s, point_spacing_m)) x.push_back(p);
    for (double p : RoutePoints(s)) x.push_back(p);
  }
  std::sort(x.begin(), x.end());
  x.erase(std::unique(x.begin(), x.end()), x.end());
  return x;
}

TrackSampler::TrackSampler(std::vector<double> points) : x_(std::move(points)), at_(x_.size()) {}

void TrackSampler::Row(double x, const vehicle::LatLon& p) {
  if (rows_ == 0) {  // PositionAtDistance: at or before the first row, its position
    while (next_ < x_.size() && x_[next_] <= x) at_[next_++] = p;
  } else {
    // The first row past a point, and the one before it (upper_bound's pair).
    while (next_ < x_.size() && x_[next_] < x) {
      const double span = x - prev_x_;
      const double f = span > 0 ? (x_[next_] - prev_x_) / span : 0.0;
      at_[next_++] = vehicle::PositionBetween(prev_, p, f);
    }
  }
  prev_x_ = x;
  prev_ = p;
  ++rows_;
}

TrackPositions TrackSampler::Finish() {
  TrackPositions t;
  if (rows_ == 0) return t;
  while (next_ < x_.size()) at_[next_++] = prev_;  // at or past the last row: its position
  t.point_x_m = std::move(x_);
  t.point_at = std::move(at_);
  return t;
}

void AddSegmentPositions(std::vector<SurveySegment>* segments, const TrackPositions& track) {
  if (!track.Has()) return;
  for (SurveySegment& s : *segments) {
    const vehicle::LatLon a = track.At(s.start_m), b = track.At(s.end_m);
    s.start_lat_deg = a.lat_deg;
    s.start_lon_deg = a.lon_deg;
    s.end_lat_deg = b.lat_deg;
    s.end_lon_deg = b.lon_deg;
  }
}

namespace {

void RequireMapTrack(const TrackPositions& track, const GeoJsonOptions& o) {
  if (!track.Has())
    throw InputError({"", 0, std::string(vehicle::kLatitudeColumn)},
                     "a map needs the run's track: lat_deg and lon_deg columns");
  ROADPROF_CHECK(o.point_spacing_m > 0, "point spacing must be > 0");
}

// One segment's Feature: its line along the track and its properties.
nlohmann::json Feature(const SurveySegment& s, const TrackPositions& track,
                       const GeoJsonOptions& o) {
  nlohmann::json line = nlohmann::json::array();
  for (double x : LinePoints(s, o.point_spacing_m)) line.push_back(Point(track.At(x)));
  nlohmann::json props = {{"iri_m_per_km", Rounded(s.iri_m_per_km)},
                          {"iso_class", std::string(1, s.iso_class)},
                          {"gd_n0_m3", Rounded(s.gd_n0_m3)},
                          {"start_m", Rounded(s.start_m)},
                          {"end_m", Rounded(s.end_m)},
                          {"track", s.track},
                          {"estimator", o.estimator}};
  if (!o.run.empty()) props["run"] = o.run;
  return {{"type", "Feature"},
          {"geometry", {{"type", "LineString"}, {"coordinates", line}}},
          {"properties", props}};
}

constexpr const char* kCollectionHead = "{\"type\": \"FeatureCollection\", \"features\": [\n";
constexpr const char* kCollectionTail = "]}\n";

}  // namespace

nlohmann::json SurveyGeoJson(const std::vector<SurveySegment>& segments,
                             const TrackPositions& track, const GeoJsonOptions& o) {
  RequireMapTrack(track, o);
  nlohmann::json features = nlohmann::json::array();
  for (const SurveySegment& s : segments) features.push_back(Feature(s, track, o));
  return {{"type", "FeatureCollection"}, {"features", features}};
}

void WriteSurveyGeoJson(const std::string& path, const std::vector<SurveySegment>& segments,
                        const TrackPositions& track, const GeoJsonOptions& o) {
  RequireMapTrack(track, o);
  io::AtomicFile f(path);
  f.stream() << kCollectionHead;
  for (size_t i = 0; i < segments.size(); ++i)
    f.stream() << Feature(segments[i], track, o).dump() << (i + 1 < segments.size() ? ",\n" : "\n");
  f.stream() << kCollectionTail;
  f.Commit();
}

nlohmann::json MergeGeoJson(const std::vector<nlohmann::json>& collections) {
  nlohmann::json features = nlohmann::json::array();
  for (const auto& c : collections)
    for (const auto& f : c.at("features")) features.push_back(f);
  return {{"type", "FeatureCollection"}, {"features", features}};
}

void WriteGeoJson(const std::string& path, const nlohmann::json& collection) {
  // One feature a line: small enough to diff, and what line-oriented tools expect.
  std::string text = kCollectionHead;
  const auto& features = collection.at("features");
  for (size_t i = 0; i < features.size(); ++i)
    text += features[i].dump() + (i + 1 < features.size() ? ",\n" : "\n");
  text += kCollectionTail;
  io::WriteFileAtomic(path, text);
}

namespace {

constexpr const char* kGoodColor = "#1a9850";
constexpr const char* kAcceptableColor = "#e0a100";
constexpr const char* kPoorColor = "#d73027";

const char* ColorOf(const std::string& condition) {
  return condition == "good"         ? kGoodColor
         : condition == "acceptable" ? kAcceptableColor
                                     : kPoorColor;
}

// A horizontal band from y0 to y1 over [x0, x1], drawn behind the data.
void AddBand(plot::Axes& ax, double x0, double x1, double y0, double y1, const char* color) {
  Vec x(2), y(2);
  x << x0, x1;
  y << y1, y1;
  plot::Series& s = ax.Add(
      x, y, "", "filledcurves y1=" + FormatNumber(y0, 10) + " fs transparent solid 0.18 noborder");
  s.color = color;
}

// The mean of the left and right IRI of each segment (start_m, end_m).
struct MeanSegment {
  const SurveySegment* left = nullptr;
  double mri_m_per_km = 0;
};

std::vector<MeanSegment> MeanRoughness(const std::vector<SurveySegment>& segments) {
  std::vector<MeanSegment> out;
  for (const SurveySegment& l : segments) {
    if (l.track != "left") continue;
    double sum = l.iri_m_per_km;
    int n = 1;
    for (const SurveySegment& r : segments)
      if (r.track == "right" && r.start_m == l.start_m) {
        sum += r.iri_m_per_km;
        ++n;
      }
    out.push_back({&l, sum / n});
  }
  return out;
}

}  // namespace

void SaveSurveyFigure(const std::vector<SurveySegment>& segments, const TrackPositions& track,
                      const ConditionBands& bands, const std::string& title,
                      const std::string& path) {
  bands.Validate();
  if (segments.empty()) throw InputError({"", 0, "--plot"}, "the survey has no segment to draw");
  plot::Figure fig;
  fig.title = plot::Literal(title);
  const bool route = track.Has();
  fig.height_px = route ? 1000 : 520;
  plot::Axes& ax = fig.AddPanel();
  ax.title = "IRI per " + FormatNumber(segments[0].end_m - segments[0].start_m) +
             " m segment (ASTM E1926) over the condition bands";
  const bool km = segments.back().end_m > 5000;
  const double unit = km ? 1000 : 1;
  ax.x_label = km ? "Chainage x (km)" : "Chainage x (m)";
  ax.y_label = "IRI (m/km)";
  double x0 = segments[0].start_m, x1 = segments[0].end_m, top = 0;
  for (const auto& s : segments) {
    x0 = std::min(x0, s.start_m);
    x1 = std::max(x1, s.end_m);
    top = std::max(top, s.iri_m_per_km);
  }
  top = std::max(1.15 * top, 1.4 * bands.acceptable_max_m_per_km);
  ax.x_range = std::make_pair(x0 / unit, x1 / unit);
  ax.y_range = std::make_pair(0.0, top);
  AddBand(ax, x0 / unit, x1 / unit, 0, bands.good_max_m_per_km, kGoodColor);
  AddBand(ax, x0 / unit, x1 / unit, bands.good_max_m_per_km, bands.acceptable_max_m_per_km,
          kAcceptableColor);
  AddBand(ax, x0 / unit, x1 / unit, bands.acceptable_max_m_per_km, top, kPoorColor);
  // Band names at the left edge, just above each band's lower edge (the
  // data are mostly mid-band; the legend sits top right).
  const double left = x0 / unit + 0.01 * (x1 - x0) / unit, lift = 0.05 * top;
  ax.labels.push_back({left, lift, "good (< " + FormatNumber(bands.good_max_m_per_km, 3) + " m/km)",
                       "left", kGoodColor, true, ""});
  ax.labels.push_back(
      {left, bands.good_max_m_per_km + lift,
       "acceptable (<= " + FormatNumber(bands.acceptable_max_m_per_km, 3) + " m/km)", "left",
       kAcceptableColor, true, ""});
  ax.labels.push_back(
      {left, bands.acceptable_max_m_per_km + lift, "poor", "left", kPoorColor, true, ""});
  for (const char* side : {"left", "right"}) {
    std::vector<double> xs, ys;
    for (const auto& s : segments) {
      if (s.track != side) continue;
      xs.insert(xs.end(), {s.start_m / unit, s.end_m / unit});
      ys.insert(ys.end(), {s.iri_m_per_km, s.iri_m_per_km});
    }
    if (xs.empty()) continue;
    plot::Series& sr = ax.Add(Eigen::Map<const Vec>(xs.data(), static_cast<long>(xs.size())),
                              Eigen::Map<const Vec>(ys.data(), static_cast<long>(ys.size())),
                              std::string(side) + " track");
    sr.color = std::string(side) == "left" ? "#1f4e9c" : "#7b3294";
    sr.line_width = 2;
    if (std::string(side) == "right") sr.dash = 2;
  }
  ax.legend = "top right";
  if (route) {
    plot::Axes& map = fig.AddPanel();
    map.title = "Route, coloured by the mean IRI of both tracks";
    map.x_label = "Longitude (deg)";
    map.y_label = "Latitude (deg)";
    map.legend = "outside right top";
    double lat0 = 90, lat1 = -90, lon0 = 180, lon1 = -180;
    bool labelled[3] = {false, false, false};
    // Adjacent segments of one condition make one line (a 1000 km survey
    // has 10 000 segments; a series each made the figure slow to draw).
    std::vector<double> lons, lats;
    std::string drawing;  // the condition of the line in lons, lats
    double drawn_to_m = NAN;
    auto flush = [&] {
      if (lons.empty()) return;
      const int c = drawing == "good" ? 0 : drawing == "acceptable" ? 1 : 2;
      plot::Series& sr = map.Add(Eigen::Map<const Vec>(lons.data(), static_cast<long>(lons.size())),
                                 Eigen::Map<const Vec>(lats.data(), static_cast<long>(lats.size())),
                                 labelled[c] ? "" : drawing);
      labelled[c] = true;
      sr.color = ColorOf(drawing);
      sr.line_width = 4;
      lons.clear();
      lats.clear();
    };
    for (const MeanSegment& m : MeanRoughness(segments)) {
      const SurveySegment& s = *m.left;
      const std::string condition = bands.Of(m.mri_m_per_km);
      const bool joins = condition == drawing && s.start_m == drawn_to_m;
      if (!joins) flush();
      drawing = condition;
      drawn_to_m = s.end_m;
      const std::vector<double> xs = RoutePoints(s);
      for (size_t k = joins ? 1 : 0; k < xs.size(); ++k) {
        const vehicle::LatLon p = track.At(xs[k]);
        lons.push_back(p.lon_deg);
        lats.push_back(p.lat_deg);
        lat0 = std::min(lat0, p.lat_deg);
        lat1 = std::max(lat1, p.lat_deg);
        lon0 = std::min(lon0, p.lon_deg);
        lon1 = std::max(lon1, p.lon_deg);
      }
    }
    flush();
    constexpr double kMapAspect = 1.6;
    // About equal metres per unit on both axes: a degree of longitude is
    // cos(latitude) degrees of latitude long; the panel is about 1.6 times as
    // wide as high (the route panel's plot area, legend outside, measured
    // on the 960 x 1000 px figure).
    const double mid = 0.5 * (lat0 + lat1);
    const double c = std::max(0.05, std::cos(mid * std::numbers::pi / 180));
    double half_w = 0.5 * (lon1 - lon0) * c, half_h = 0.5 * (lat1 - lat0);
    half_w = std::max({half_w, kMapAspect * half_h, 1e-4}) * 1.08;
    half_h = half_w / kMapAspect;
    const double lon_mid = 0.5 * (lon0 + lon1);
    map.x_range = std::make_pair(lon_mid - half_w / c, lon_mid + half_w / c);
    map.y_range = std::make_pair(mid - half_h, mid + half_h);
    const vehicle::LatLon first = track.At(segments[0].start_m);
    map.labels.push_back({first.lon_deg, first.lat_deg, " start", "left", "#000000", false, ""});
  }
  plot::SaveFigure(fig, path);
}

}  // namespace roadprof::field
