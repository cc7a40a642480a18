// The survey made as an estimate's rows come (SurveyStream, TrackSampler)
// against the whole run's (SurveyRunEstimate, PositionAtDistance): the same
// segments and positions, bit for bit, and the same refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/field/distance.h"
#include "roadprof/field/survey.h"
#include "roadprof/field/survey_map.h"

namespace roadprof::field {
namespace {

// n rows from x0 at a changing spacing (8-30 m/s at 200 Hz: 4-15 cm, so
// that bins hold several rows or none), the four wheels' heights waves
// plus noise.
struct Rows {
  Vec x;
  Mat road;
};
Rows MakeRows(double x0, long n, std::uint64_t seed) {
  Rng rng(seed);
  Rows r;
  r.x.resize(n);
  r.road.resize(n, 4);
  double x = x0;
  for (long k = 0; k < n; ++k) {
    r.x[k] = x;
    x += (19 - 11 * std::cos(3e-4 * static_cast<double>(k))) / 200;
    for (int c = 0; c < 4; ++c)
      r.road(k, c) = 0.01 * std::sin(0.3 * x + c) + 0.002 * std::sin(2.9 * x) + 1e-3 * rng.Normal();
  }
  return r;
}

std::vector<SurveySegment> Streamed(const Rows& r, const SurveyOptions& o) {
  SurveyStream s(r.x[0], r.x[r.x.size() - 1], 0.1, o, "run.csv");
  for (long k = 0; k < r.x.size(); ++k) s.Row(r.x[k], r.road(k, 0), r.road(k, 1));
  return s.Finish();
}

void ExpectSame(const std::vector<SurveySegment>& a, const std::vector<SurveySegment>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].track, b[k].track) << k;
    EXPECT_EQ(a[k].start_m, b[k].start_m) << k;
    EXPECT_EQ(a[k].end_m, b[k].end_m) << k;
    EXPECT_EQ(a[k].iri_m_per_km, b[k].iri_m_per_km) << k;
    EXPECT_EQ(a[k].gd_n0_m3, b[k].gd_n0_m3) << k;
    EXPECT_EQ(a[k].iso_class, b[k].iso_class) << k;
  }
}

TEST(SurveyStreamTest, SegmentsEqualTheWholeRunsBitForBit) {
  struct Case {
    double x0, segment;
    long rows;
  };
  for (const Case& c : {Case{0, 100, 21000}, Case{37.3, 50, 12000}, Case{1e5 + 0.77, 100, 15000},
                        Case{2.28, 250, 16000}}) {
    SCOPED_TRACE(c.x0);
    const Rows r = MakeRows(c.x0, c.rows, 7);
    SurveyOptions o;
    o.segment_m = c.segment;
    const std::vector<SurveySegment> whole = SurveyRunEstimate(r.x, r.road, 0.1, o, "run.csv");
    ASSERT_GE(whole.size(), 8u);
    ExpectSame(Streamed(r, o), whole);
    // The layout is known first: the segments' starts and ends.
    SurveyStream s(r.x[0], r.x[r.x.size() - 1], 0.1, o, "run.csv");
    const std::vector<SurveySegment> planned = s.Planned();
    ASSERT_EQ(2 * planned.size(), whole.size());
    for (size_t k = 0; k < planned.size(); ++k) {
      EXPECT_EQ(planned[k].start_m, whole[k].start_m);
      EXPECT_EQ(planned[k].end_m, whole[k].end_m);
    }
  }
  // A fixed start of the first segment.
  const Rows r = MakeRows(3, 12000, 8);
  SurveyOptions o;
  o.start_m = 41.5;
  ExpectSame(Streamed(r, o), SurveyRunEstimate(r.x, r.road, 0.1, o, "run.csv"));
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SurveyStreamTest, RefusesWhatTheWholeRunsSurveyRefuses) {
  const Rows r = MakeRows(0, 3000, 9);  // about 280 m
  SurveyOptions o;
  o.segment_m = 400;  // no whole segment
  const std::string whole = Message([&] { SurveyRunEstimate(r.x, r.road, 0.1, o, "run.csv"); });
  EXPECT_NE(whole.find("run.csv"), std::string::npos) << whole;
  EXPECT_NE(whole.find("--segment"), std::string::npos) << whole;
  EXPECT_EQ(Message([&] { Streamed(r, o); }), whole);
  o.segment_m = 1.5;  // fewer than 20 grid samples
  EXPECT_EQ(Message([&] { Streamed(r, o); }),
            Message([&] { SurveyRunEstimate(r.x, r.road, 0.1, o, "run.csv"); }));
  // A distance that stops increasing, named as the whole run's resampling names it.
  // (on a run long enough for a segment: the streamed survey refuses the
  // layout before any row, the whole one after resampling)
  Rows bad = MakeRows(0, 6000, 9);
  bad.x[4700] = bad.x[4699];
  const std::string stop = Message([&] { Streamed(bad, SurveyOptions{}); });
  EXPECT_EQ(stop, Message([&] { SurveyRunEstimate(bad.x, bad.road, 0.1, {}, "run.csv"); }));
  EXPECT_NE(stop.find("run.csv: field 'x_m'"), std::string::npos) << stop;
}

// The track sampler's positions at the points a survey asks for equal
// PositionAtDistance over the whole track: rows with repeated distances, a
// track across the antimeridian, points before the first row and past
// the last.
TEST(SurveyStreamTest, TrackSamplerEqualsPositionAtDistance) {
  const long n = 5000;
  Vec x(n), lat(n), lon(n);
  for (long k = 0; k < n; ++k) {
    x[k] = 10 + 0.2 * static_cast<double>(k - k % 3 / 2);  // every third row repeats
    lat[k] = -16 + 1e-6 * static_cast<double>(k);
    lon[k] = 179.99 + 5e-6 * static_cast<double>(k);
    if (lon[k] > 180) lon[k] -= 360;
  }
  std::vector<SurveySegment> segs(12);
  for (size_t s = 0; s < segs.size(); ++s) {
    segs[s].start_m = 100.0 * static_cast<double>(s);  // the first before the track
    segs[s].end_m = segs[s].start_m + 100;             // the last past it
  }
  const std::vector<double> points = SurveyPositionPoints(segs, 10);
  ASSERT_GE(points.size(), 12 * 10u);  // the line's and the route's points coincide
  TrackSampler sampler(points);
  for (long k = 0; k < n; ++k) sampler.Row(x[k], {lat[k], lon[k]});
  const TrackPositions sampled = sampler.Finish();
  ASSERT_TRUE(sampled.Has());
  for (double p : points) {
    const vehicle::LatLon a = sampled.At(p), b = vehicle::PositionAtDistance(x, lat, lon, p);
    EXPECT_EQ(a.lat_deg, b.lat_deg) << p;
    EXPECT_EQ(a.lon_deg, b.lon_deg) << p;
  }
  // The table's positions, both ways.
  std::vector<SurveySegment> a = segs, b = segs;
  AddSegmentPositions(&a, sampled);
  AddSegmentPositions(&b, x, lat, lon);
  for (size_t s = 0; s < a.size(); ++s) {
    EXPECT_EQ(a[s].start_lat_deg, b[s].start_lat_deg);
    EXPECT_EQ(a[s].end_lon_deg, b[s].end_lon_deg);
  }
}

}  // namespace
}  // namespace roadprof::field
