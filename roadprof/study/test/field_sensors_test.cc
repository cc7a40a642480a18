// Field studies on other sensor sets: the shipped study files read, their
// extra rows and truth vehicle, and a quick phone study end to end (the
// model file records the set; estimate names a missing column).
#include <gtest/gtest.h>

#include <filesystem>

#include "roadprof/field/field_model.h"
#include "roadprof/io/csv.h"
#include "roadprof/study/field_definition.h"
#include "roadprof/study/field_results.h"
#include "roadprof/study/reproduce.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::TempDir;

const std::string kStudies = std::string(ROADPROF_DATA_DIR) + "/studies/";

TEST(FieldSensorsTest, ShippedStudiesReadWithTheirSensorsTruthAndGpsRows) {
  const FieldStudyDefinition phone = ReadFieldStudyToml(kStudies + "field_phone.toml");
  EXPECT_EQ(phone.sensors_file, "../sensors/phone.toml");
  EXPECT_EQ(phone.truth_variant.payload_kg, 120);
  EXPECT_EQ(phone.truth_variant.damper_factor, 0.85);
  EXPECT_EQ(phone.truth_contact_length_m, 0.15);
  const std::vector<FieldRow> rows = ExpandTests(phone);
  ASSERT_EQ(rows.size(), 28u);  // the field study's 26 and two GPS rows
  EXPECT_EQ(rows[26].group, "gps");
  EXPECT_EQ(rows[27].speed_knots_m_per_s, (std::vector<double>{8, 25, 12}));
  EXPECT_EQ(rows[27].gps_update_hz, 1);
  // The other rows keep the field study's seeds (the same roads).
  const std::vector<FieldRow> plain = ExpandTests(ReadFieldStudyToml(kStudies + "field.toml"));
  for (size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(rows[i].seed, plain[i].seed);
  // Written and read back: the same study.
  TempDir dir;
  const std::string path = dir.Write("p.toml", FieldStudyToToml(phone));
  EXPECT_EQ(FieldStudyToToml(ReadFieldStudyToml(path)), FieldStudyToToml(phone));
  const FieldStudyDefinition axles = ReadFieldStudyToml(kStudies + "field_axles.toml");
  EXPECT_EQ(ExpandTests(axles).size(), 26u);
  EXPECT_EQ(ReadFieldStudyToml(kStudies + "field_truth.toml").sensors_file, "");
}

TEST(FieldSensorsTest, QuickPhoneStudyRecordsTheSetAndEstimateChecksColumns) {
  TempDir dir;
  FieldStudyDefinition s = QuickFieldStudy();
  s.source_dir = kStudies;
  s.sensors_file = "../sensors/phone.toml";
  s.test.measured.clear();
  s.test.noise_rows_m_per_s2.clear();
  s.test.payload_fractions.clear();
  s.test.gps_update_hz = 1;
  ReproduceOptions o;
  o.out_dir = dir.File("out");
  o.progress = false;
  o.write_figures = false;
  const FieldStudyResult r = RunFieldStudy(s, o);
  ASSERT_EQ(r.rows.size(), 8u);  // C, E at 10, 25 and 8->25->12 m/s, two GPS rows
  for (const auto& row : r.rows) {
    EXPECT_TRUE(std::isfinite(row.network.iri_error_pct)) << row.row.label;
    EXPECT_TRUE(std::isfinite(row.kalman.iri_error_pct)) << row.row.label;
  }
  const field::FieldModel m = field::LoadField(dir.File("out/models/field.json"));
  ASSERT_TRUE(m.sensors.has_value());
  EXPECT_EQ(m.sensors->Columns(), (std::vector<std::string>{"acc_z", "gyro_pitch", "gyro_roll"}));
  // A GPS row's run has no x_m; estimate integrates its speed and says so.
  const std::string run = dir.File("out/runs/test8.csv");
  EXPECT_FALSE(io::ReadCsv(run).Has("x_m"));
  const auto e = RunCli({"estimate", "--model", dir.File("out/models/field.json"), "--data", run,
                         "--out", dir.File("est.csv")});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const io::CsvTable est = io::ReadCsv(dir.File("est.csv"));
  bool said = false, estimated = false;
  for (const auto& c : est.comments) {
    said = said || c.find("GPS") != std::string::npos;
    estimated = estimated || c.rfind("estimated: tracks=left,right; rear=tied", 0) == 0;
  }
  EXPECT_TRUE(said);
  EXPECT_TRUE(estimated);  // what the phone tells apart: both tracks, not the rear
  // Scored as estimated: the front wheels (the rear is the front's track later).
  EXPECT_EQ(r.estimated, (score::EstimatedTracks{true, false}));
  EXPECT_NE(roadprof::testing::Slurp(dir.File("out/report.md")).find("mean of the front wheels"),
            std::string::npos);
  // A seven-channel run is refused, naming the missing column; nothing written.
  const std::string road = dir.File("road.csv"), seven = dir.File("seven.csv");
  ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "200", "--out", road}).exit_code, 0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--speed", "15", "--out", seven}).exit_code, 0);
  const auto bad = RunCli({"estimate", "--model", dir.File("out/models/field.json"), "--data",
                           seven, "--out", dir.File("bad.csv")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find(seven + ":"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("field 'acc_z'"), std::string::npos) << bad.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("bad.csv")));
}

}  // namespace
}  // namespace roadprof::study
