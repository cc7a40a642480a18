#pragma once
// A structural check of a survey's GeoJSON (RFC 7946) for tests: a
// FeatureCollection of Features, each a LineString of at least two
// [longitude, latitude] positions in range, with the survey's properties of
// the right types (field/survey_map.h).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace roadprof::testing {

inline void ExpectSurveyGeoJson(const nlohmann::json& j, size_t features) {
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("type"), "FeatureCollection");
  ASSERT_TRUE(j.at("features").is_array());
  ASSERT_EQ(j["features"].size(), features);
  for (const auto& f : j["features"]) {
    ASSERT_TRUE(f.is_object());
    EXPECT_EQ(f.at("type"), "Feature");
    const auto& g = f.at("geometry");
    EXPECT_EQ(g.at("type"), "LineString");
    ASSERT_TRUE(g.at("coordinates").is_array());
    ASSERT_GE(g["coordinates"].size(), 2u);  // RFC 7946 3.1.4: two or more positions
    for (const auto& p : g["coordinates"]) {
      ASSERT_TRUE(p.is_array());
      ASSERT_EQ(p.size(), 2u);
      ASSERT_TRUE(p[0].is_number() && p[1].is_number());
      EXPECT_GE(p[0].get<double>(), -180.0);  // longitude first (3.1.1)
      EXPECT_LE(p[0].get<double>(), 180.0);
      EXPECT_GE(p[1].get<double>(), -90.0);
      EXPECT_LE(p[1].get<double>(), 90.0);
    }
    const auto& pr = f.at("properties");
    ASSERT_TRUE(pr.is_object());
    for (const char* k : {"iri_m_per_km", "start_m", "end_m", "gd_n0_m3"})
      EXPECT_TRUE(pr.at(k).is_number()) << k;
    EXPECT_GT(pr["iri_m_per_km"].get<double>(), 0.0);
    EXPECT_LT(pr["start_m"].get<double>(), pr["end_m"].get<double>());
    ASSERT_TRUE(pr.at("iso_class").is_string());
    const std::string c = pr["iso_class"];
    EXPECT_TRUE(c.size() == 1 && c[0] >= 'A' && c[0] <= 'H') << c;
    EXPECT_TRUE(std::set<std::string>({"left", "right"}).count(pr.at("track").get<std::string>()));
    EXPECT_TRUE(pr.at("estimator").is_string());
  }
}

}  // namespace roadprof::testing
