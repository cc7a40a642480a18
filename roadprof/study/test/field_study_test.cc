// The field study: its definition (TOML in and out, refusals), the rows it
// expands to, and a quick study end to end through the library and the
// binary (reproduce, then estimate with the written field model).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/study/field_definition.h"
#include "roadprof/study/reproduce.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

TEST(FieldStudyTest, DefaultExpandsToTheIssueRowsAndValidates) {
  const FieldStudyDefinition s = DefaultFieldStudy();
  EXPECT_NO_THROW(s.Validate());
  const std::vector<FieldRow> rows = ExpandTests(s);
  // 4 classes x (4 speeds + 1 speed profile) + 3 noise + 2 payload + 1 measured.
  ASSERT_EQ(rows.size(), 26u);
  EXPECT_EQ(rows.front().label, "B 8 m/s");
  EXPECT_EQ(rows[4].group, "speed profile");
  EXPECT_EQ(rows.back().group, "measured");
  // Test seeds never among the corpus's.
  for (const auto& r : rows) EXPECT_GE(r.seed, s.corpus.seed + s.corpus.runs);
}

TEST(FieldStudyTest, TomlRoundTripsAndBadValuesNameTheirKey) {
  TempDir dir;
  FieldStudyDefinition s = DefaultFieldStudy();
  s.corpus.runs = 12;
  s.test.speed_profiles = {{10, 20}, {30, 8, 30}};
  const std::string path = dir.Write("f.toml", FieldStudyToToml(s));
  EXPECT_TRUE(IsFieldStudyFile(path));
  const FieldStudyDefinition back = ReadFieldStudyToml(path);
  EXPECT_EQ(FieldStudyToToml(back), FieldStudyToToml(s));
  EXPECT_EQ(back.corpus.runs, 12);
  ASSERT_EQ(back.test.speed_profiles.size(), 2u);
  EXPECT_EQ(back.test.speed_profiles[1], (std::vector<double>{30, 8, 30}));

  auto refused = [&](const std::string& text, const std::string& field) {
    try {
      ReadFieldStudyToml(dir.Write("bad.toml", text));
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  EXPECT_TRUE(refused("kind = \"field\"\n[corpus]\nrunz = 3\n", "corpus.runz"));
  EXPECT_TRUE(refused("kind = \"field\"\n[corpus]\nspeed_min_m_per_s = 0.1\n", "speed_min"));
  EXPECT_TRUE(refused("kind = \"field\"\n[test]\nspeed_profiles = [\"8,x\"]\n", "speed_profiles"));
  EXPECT_TRUE(
      refused("kind = \"field\"\n[test]\nseed = 1010\n", "test.seed"));  // overlaps 1000..1023
  EXPECT_FALSE(IsFieldStudyFile(dir.Write("paper.toml", "name = \"p\"\n")));
}

// Written by hand, every key other than the default: each must be read
// (compared field by field, not writer against reader).
TEST(FieldStudyTest, ReadsEveryKeyOfAnIndependentlyWrittenFile) {
  TempDir dir;
  const FieldStudyDefinition s = ReadFieldStudyToml(dir.Write("f.toml", R"(kind = "field"
name = "every_key"
vehicle_file = "v.toml"
rate_hz = 250
skip_m = 30
iri_segment_m = 50
[target_band]
spacing_m = 0.2
band_min_cycle_per_m = 0.05
band_max_cycle_per_m = 1.5
[corpus]
classes = ["C"]
speed_min_m_per_s = 10
speed_max_m_per_s = 20
varying_every = 0
noise_rms_m_per_s2 = [0.3]
runs = 4
length_m = 400
seed = 2000
[network]
epochs = 9
[kalman]
enabled = false
noise_floor_m_per_s2 = 0.5
[test]
classes = ["D"]
speeds_m_per_s = [12]
speed_profiles = [" 9, 18 "]
noise_rms_m_per_s2 = 0.2
noise_rows_m_per_s2 = [1]
payload_fractions = [0.1]
length_m = 450
seed = 9000
[[test.measured]]
file = "m.txt"
speed_m_per_s = 15
right_shift_m = 10
)"));
  EXPECT_EQ(s.name, "every_key");
  EXPECT_EQ(s.vehicle_file, "v.toml");
  EXPECT_EQ(s.rate_hz, 250);
  EXPECT_EQ(s.skip_m, 30);
  EXPECT_EQ(s.iri_segment_m, 50);
  EXPECT_EQ(s.band.spacing_m, 0.2);
  EXPECT_EQ(s.band.band_min_cycle_per_m, 0.05);
  EXPECT_EQ(s.band.band_max_cycle_per_m, 1.5);
  EXPECT_EQ(s.corpus.classes, (std::vector<std::string>{"C"}));
  EXPECT_EQ(s.corpus.speed_min_m_per_s, 10);
  EXPECT_EQ(s.corpus.speed_max_m_per_s, 20);
  EXPECT_EQ(s.corpus.varying_every, 0);
  EXPECT_EQ(s.corpus.noise_rms_m_per_s2, (std::vector<double>{0.3}));
  EXPECT_EQ(s.corpus.runs, 4);
  EXPECT_EQ(s.corpus.length_m, 400);
  EXPECT_EQ(s.corpus.seed, 2000u);
  EXPECT_EQ(s.network.epochs, 9);
  EXPECT_EQ(s.network.hidden, FieldNetwork().hidden);  // left out: kept
  EXPECT_FALSE(s.kalman_rows);
  EXPECT_EQ(s.kalman_noise_floor_m_per_s2, 0.5);
  EXPECT_EQ(s.test.classes, (std::vector<std::string>{"D"}));
  EXPECT_EQ(s.test.speeds_m_per_s, (std::vector<double>{12}));
  EXPECT_EQ(s.test.speed_profiles, (std::vector<std::vector<double>>{{9, 18}}));
  EXPECT_EQ(s.test.noise_rms_m_per_s2, 0.2);
  EXPECT_EQ(s.test.noise_rows_m_per_s2, (std::vector<double>{1}));
  EXPECT_EQ(s.test.payload_fractions, (std::vector<double>{0.1}));
  EXPECT_EQ(s.test.length_m, 450);
  EXPECT_EQ(s.test.seed, 9000u);
  ASSERT_EQ(s.test.measured.size(), 1u);
  EXPECT_EQ(s.test.measured[0].file, "m.txt");
  EXPECT_EQ(s.test.measured[0].speed_m_per_s, 15);
  EXPECT_EQ(s.test.measured[0].right_shift_m, 10);
  const FieldStudyDefinition back = ReadFieldStudyToml(dir.Write("b.toml", FieldStudyToToml(s)));
  EXPECT_EQ(FieldStudyToToml(back), FieldStudyToToml(s));
}

TEST(FieldStudyTest, QuickStudyScoresEveryRowForBothEstimators) {
  TempDir dir;
  FieldStudyDefinition s = QuickFieldStudy();
  s.test.measured.front().file = std::string(ROADPROF_DATA_DIR) + "/profile_1.txt";
  ReproduceOptions o;
  o.out_dir = dir.File("out");
  o.progress = false;
  o.write_figures = false;
  const char* offset = std::getenv("ROADPROF_TEST_SEED_OFFSET");
  s.network.seed += offset ? std::strtoull(offset, nullptr, 10) : 0;
  const FieldStudyResult r = RunFieldStudy(s, o);
  ASSERT_EQ(r.rows.size(), 9u);
  EXPECT_TRUE(r.healthy);
  for (const auto& x : r.rows) {
    std::printf("%-28s network r %.3f IRI %.1f %%, Kalman r %.3f IRI %.1f %%\n",
                x.row.label.c_str(), x.network.in_band_r, x.network.iri_error_pct,
                x.kalman.in_band_r, x.kalman.iri_error_pct);
    EXPECT_TRUE(std::isfinite(x.network.in_band_r)) << x.row.label;
    EXPECT_TRUE(std::isfinite(x.kalman.in_band_r)) << x.row.label;
    EXPECT_GT(x.network.segments, 0) << x.row.label;
    EXPECT_TRUE(std::isfinite(x.null_baseline.iri_error_pct)) << x.row.label;
    // A model trained 30 epochs on 8 short roads still follows the road in
    // band. Measured over ROADPROF_TEST_SEED_OFFSET 0..3: network r
    // 0.851-0.988 (the lowest: 2 m/s^2 noise), IRI error 0.3-18.7 % (the
    // highest: E at 25 m/s, tyres airborne); Kalman (no training, the same
    // for every seed) r 0.893-0.983, IRI 0.9-5.6 %.
    EXPECT_GT(x.network.in_band_r, 0.80) << x.row.label;
    EXPECT_LT(x.network.iri_error_pct, 30) << x.row.label;
    EXPECT_GT(x.kalman.in_band_r, 0.85) << x.row.label;
    EXPECT_LT(x.kalman.iri_error_pct, 10) << x.row.label;
  }
  // On the measured road, both estimators beat a guess of its class by far
  // (null 28 %; network 1.0-2.3 %, Kalman 3.3 %).
  const FieldRowResult& measured = r.rows.back();
  EXPECT_LT(measured.network.iri_error_pct, measured.null_baseline.iri_error_pct / 3);
  EXPECT_LT(measured.kalman.iri_error_pct, measured.null_baseline.iri_error_pct / 3);
  for (const char* f : {"field_table.csv", "field_table.json", "report.md", "study.toml",
                        "models/field.json", "runs/test1.csv", "timings.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.File("out/") + f)) << f;
}

}  // namespace
}  // namespace roadprof::study
