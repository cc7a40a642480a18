#include "roadprof/field/survey_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "roadprof/common/error.h"
#include "roadprof/io/json_file.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/geojson_check.h"
#include "roadprof/vehicle/gps.h"

namespace roadprof::field {
namespace {

// 1 km north along the meridian 7 E from 45 N, rows every metre.
TrackPositions North1km() {
  TrackPositions t;
  t.x_m = Vec::LinSpaced(1001, 0, 1000);
  const double deg_per_m = 180 / (std::numbers::pi * vehicle::kEarthMeanRadius_m);
  t.lat_deg = (45 + deg_per_m * t.x_m.array()).matrix();
  t.lon_deg = Vec::Constant(1001, 7);
  return t;
}

std::vector<SurveySegment> Segments() {
  std::vector<SurveySegment> s;
  const double iri[] = {1.2, 2.0, 3.5, 1.4, 2.2};
  for (const char* side : {"left", "right"})
    for (int k = 0; k < 5; ++k) {
      SurveySegment g;
      g.track = side;
      g.start_m = 100.0 * k + 100;
      g.end_m = g.start_m + 100;
      g.iri_m_per_km = iri[k] + (std::string(side) == "right" ? 0.1 : 0);
      g.gd_n0_m3 = 64e-6;
      g.iso_class = 'B';
      s.push_back(g);
    }
  return s;
}

TEST(SurveyMapTest, GeoJsonIsAFeatureCollectionOfSegmentLines) {
  const TrackPositions t = North1km();
  std::vector<SurveySegment> segs = Segments();
  const nlohmann::json j =
      SurveyGeoJson(segs, t, {.point_spacing_m = 10, .estimator = "kalman", .run = ""});
  testing::ExpectSurveyGeoJson(j, 10);
  // The first segment runs from x = 100 to 200 m: 11 points, lon first.
  const auto& c = j["features"][0]["geometry"]["coordinates"];
  ASSERT_EQ(c.size(), 11u);
  const vehicle::LatLon a = vehicle::PositionAtDistance(t.x_m, t.lat_deg, t.lon_deg, 100);
  EXPECT_NEAR(c[0][0].get<double>(), 7, 1e-12);
  EXPECT_NEAR(c[0][1].get<double>(), a.lat_deg, 1e-7);
  EXPECT_NEAR(vehicle::GreatCircleDistance_m({c[0][1], c[0][0]}, {c[10][1], c[10][0]}), 100, 0.02);
  EXPECT_EQ(j["features"][5]["properties"]["track"], "right");
  EXPECT_EQ(j["features"][0]["properties"]["iso_class"], "B");
  // Written one feature a line, and read back as the same JSON.
  testing::TempDir dir;
  WriteGeoJson(dir.File("s.geojson"), j);
  EXPECT_EQ(io::ReadJsonFile(dir.File("s.geojson")), j);
  // Without a track there is no map.
  EXPECT_THROW(SurveyGeoJson(segs, TrackPositions{t.x_m, {}, {}}, {}), InputError);
  // Many runs, one map.
  testing::ExpectSurveyGeoJson(MergeGeoJson({j, j}), 20);
}

TEST(SurveyMapTest, SurveyTableGainsPositionsOnlyWithATrack) {
  testing::TempDir dir;
  std::vector<SurveySegment> segs = Segments();
  WriteSurveyCsv(dir.File("plain.csv"), segs, {"c"});
  const std::string plain = testing::Slurp(dir.File("plain.csv"));
  EXPECT_EQ(plain.substr(0, 60), "# c\ntrack,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class\nleft");
  const TrackPositions t = North1km();
  AddSegmentPositions(&segs, t.x_m, t.lat_deg, t.lon_deg);
  EXPECT_NEAR(segs[0].start_lon_deg, 7, 1e-12);
  EXPECT_GT(segs[0].end_lat_deg, segs[0].start_lat_deg);
  WriteSurveyCsv(dir.File("pos.csv"), segs, {"c"});
  const std::string pos = testing::Slurp(dir.File("pos.csv"));
  EXPECT_NE(pos.find("iso_class,start_lat_deg,start_lon_deg,end_lat_deg,end_lon_deg\n"),
            std::string::npos);
  EXPECT_NE(pos.find(",B,45.0008993,7.0000000,45.0017986,7.0000000\n"), std::string::npos) << pos;
  WriteMergedSurveyCsv(dir.File("all.csv"), {{"a", segs}, {"b", Segments()}}, {});
  const std::string all = testing::Slurp(dir.File("all.csv"));
  EXPECT_EQ(all.substr(0, 4), "run,");
  EXPECT_NE(all.find("\nb,left,100,200,1.2,6.4e-05,B,,,,\n"), std::string::npos) << all;
}

TEST(SurveyMapTest, ConditionBandsFollowFhwa) {
  const ConditionBands b;
  EXPECT_NEAR(b.good_max_m_per_km, 1.4994, 1e-4);        // 95 in/mi
  EXPECT_NEAR(b.acceptable_max_m_per_km, 2.6831, 1e-4);  // 170 in/mi
  EXPECT_STREQ(b.Of(1.2), "good");
  EXPECT_STREQ(b.Of(2.0), "acceptable");
  EXPECT_STREQ(b.Of(b.acceptable_max_m_per_km), "acceptable");
  EXPECT_STREQ(b.Of(3.0), "poor");
  ConditionBands bad;
  bad.acceptable_max_m_per_km = 1.0;
  EXPECT_THROW(bad.Validate(), InputError);
}

}  // namespace
}  // namespace roadprof::field
