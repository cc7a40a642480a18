// The survey of a streamed estimate (study/stream_estimate.h with a
// survey) against the whole run's (the run read whole, estimated, then
// field::SurveyRunEstimate, AddSegmentPositions, SurveyGeoJson): the same
// segments bit for bit, and the same table, map and figure bytes, at any
// block size, for the Kalman smoother and the field network, on runs with
// a held GPS track.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "roadprof/field/field_model.h"
#include "roadprof/field/survey.h"
#include "roadprof/field/survey_map.h"
#include "roadprof/field/test/small_field_model.h"
#include "roadprof/io/csv.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/kalman/test/changing_speed_run.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/study/stream_estimate.h"
#include "roadprof/testing/cli.h"
#include "roadprof/vehicle/gps.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::study {
namespace {

using testing::AfterComments;
using testing::TempDir;

// Puts `run` on a route north-east of 45 N 7 E with fixes held at 5 Hz
// and writes it.
std::string WriteWithTrack(const TempDir& dir, vehicle::Run run, const std::string& name) {
  const std::string route_path =
      dir.Write("route.csv",
                "lat_deg,lon_deg\n45.0,7.0\n45.01,7.012\n45.021,7.013\n45.03,7.03\n45.07,7.05\n");
  const vehicle::Route route = vehicle::ReadRouteCsv(route_path);
  vehicle::PlaceOnRoute(route, run.x_m, &run.lat_deg, &run.lon_deg);
  vehicle::HoldFixes(run.t_s, 5, &run.lat_deg, &run.lon_deg);
  run.road.resize(run.t_s.size(), 0);
  const std::string path = dir.File(name);
  vehicle::WriteRunCsv(path, run, {});
  return path;
}

struct Outputs {
  std::vector<field::SurveySegment> segments;
  std::string table, map, figure;
};

Outputs Write(const TempDir& dir, const std::vector<field::SurveySegment>& segs,
              const field::TrackPositions& positions, const std::string& estimator) {
  Outputs o;
  o.segments = segs;
  field::WriteSurveyCsv(dir.File("s.csv"), segs, {"survey"});
  field::WriteGeoJson(
      dir.File("s.geojson"),
      field::SurveyGeoJson(segs, positions,
                           {.point_spacing_m = 10, .estimator = estimator, .run = ""}));
  field::SaveSurveyFigure(segs, positions, {}, "run", dir.File("s.svg"));
  o.table = testing::Slurp(dir.File("s.csv"));
  o.map = testing::Slurp(dir.File("s.geojson"));
  o.figure = testing::Slurp(dir.File("s.svg"));
  return o;
}

void ExpectSame(const Outputs& a, const Outputs& b) {
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (size_t k = 0; k < a.segments.size(); ++k) {
    EXPECT_EQ(a.segments[k].iri_m_per_km, b.segments[k].iri_m_per_km) << k;
    EXPECT_EQ(a.segments[k].gd_n0_m3, b.segments[k].gd_n0_m3) << k;
    EXPECT_EQ(a.segments[k].start_lat_deg, b.segments[k].start_lat_deg) << k;
    EXPECT_EQ(a.segments[k].end_lon_deg, b.segments[k].end_lon_deg) << k;
  }
  EXPECT_EQ(a.table, b.table);
  EXPECT_EQ(a.map, b.map);
  EXPECT_EQ(a.figure, b.figure);
}

TEST(StreamSurveyTest, KalmanSurveyEqualsTheWholeRunsAtAnyBlockSize) {
  TempDir dir;
  const std::string path = WriteWithTrack(dir, kalman::ChangingSpeedRun(4, 1500), "run.csv");
  kalman::RoadSmootherOptions o;
  o.window_samples = 1024;  // the run is many windows long
  o.force_windowed = true;
  const field::SurveyOptions so;
  const vehicle::Run whole = vehicle::RunFromCsvTable(io::ReadCsv(path));
  const kalman::RoadEstimate e =
      kalman::EstimateRoadOfRun(vehicle::DefaultJeep(), nullptr, whole, 0, path, o);
  std::vector<field::SurveySegment> segs =
      field::SurveyRunEstimate(whole.x_m, e.road_m, 0.1, so, path);
  field::AddSegmentPositions(&segs, whole.x_m, whole.lat_deg, whole.lon_deg);
  ASSERT_GE(segs.size(), 24u);
  ASSERT_TRUE(segs[0].HasPosition());
  const Outputs want =
      Write(dir, segs, {whole.x_m, whole.lat_deg, whole.lon_deg, {}, {}}, "kalman");
  const long n = whole.t_s.size();
  for (const long block : {1L, 777L, n}) {
    SCOPED_TRACE(block);
    vehicle::RunStream run(path);
    score::EstimateFileStream out(dir.File("est.csv"), true, nn::RoadChannelNames());
    const StreamEstimateResult r =
        StreamKalman(run, vehicle::DefaultJeep(), o, {.block_rows = block, .survey = &so}, out);
    ExpectSame(Write(dir, r.survey.segments, r.survey.positions, "kalman"), want);
  }
}

TEST(StreamSurveyTest, FieldSurveyEqualsTheWholeRunsAtAnyBlockSize) {
  TempDir dir;
  const field::FieldModel model = field::TrainSmallFieldModel().model;
  const std::string path = WriteWithTrack(dir, kalman::ChangingSpeedRun(5, 2500), "run.csv");
  field::FieldEstimateOptions blocks;
  blocks.block_points = 4096;  // the run is several blocks long
  const field::SurveyOptions so;
  const vehicle::Run whole = vehicle::RunFromCsvTable(io::ReadCsv(path));
  const field::FieldEstimate e = field::EstimateField(model, whole, path, blocks);
  ASSERT_GE(e.blocks, 5);
  std::vector<field::SurveySegment> segs =
      field::SurveyRunEstimate(whole.x_m, e.road_m, 0.1, so, path);
  field::AddSegmentPositions(&segs, whole.x_m, whole.lat_deg, whole.lon_deg);
  const Outputs want = Write(dir, segs, {whole.x_m, whole.lat_deg, whole.lon_deg, {}, {}}, "field");
  const long n = whole.t_s.size();
  for (const long block : {1L, 999L, n}) {
    SCOPED_TRACE(block);
    vehicle::RunStream run(path);
    ASSERT_TRUE(CanStreamField(run, model, blocks));
    score::EstimateFileStream out(dir.File("est.csv"), true, nn::RoadChannelNames());
    const StreamFieldResult r =
        StreamField(run, model, {.block_rows = block, .survey = &so, .field = blocks}, out);
    ExpectSame(Write(dir, r.survey.segments, r.survey.positions, "field"), want);
  }
}

// Through the binary: a run longer than a smoothing window, with a held
// track, its survey table, map and figure streamed ("read in blocks"),
// their bytes those of the whole run's survey made in this process.
TEST(StreamSurveyTest, TheCommandStreamsALongRunsSurvey) {
  TempDir dir;
  // More rows than the default window of 65536 samples.
  const vehicle::Run r = kalman::NoiseRunAtAChangingSpeed(70000);
  const std::string path = WriteWithTrack(dir, r, "run.csv");
  const auto c = testing::RunCli(
      {"estimate", "--method", "kalman", "--data", path, "--out", dir.File("est.csv"), "--iri-out",
       dir.File("iri.csv"), "--geojson", dir.File("map.geojson"), "--plot", dir.File("fig.svg")});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("read in blocks"), std::string::npos) << c.out;
  const vehicle::Run whole = vehicle::RunFromCsvTable(io::ReadCsv(path));
  const kalman::RoadEstimate e =
      kalman::EstimateRoadOfRun(vehicle::DefaultJeep(), nullptr, whole, 0, path, {});
  std::vector<field::SurveySegment> segs =
      field::SurveyRunEstimate(whole.x_m, e.road_m, 0.1, {}, path);
  field::AddSegmentPositions(&segs, whole.x_m, whole.lat_deg, whole.lon_deg);
  const field::TrackPositions track{whole.x_m, whole.lat_deg, whole.lon_deg, {}, {}};
  field::WriteSurveyCsv(dir.File("want.csv"), segs, {});
  field::WriteGeoJson(
      dir.File("want.geojson"),
      field::SurveyGeoJson(segs, track, {.point_spacing_m = 10, .estimator = "kalman", .run = ""}));
  field::SaveSurveyFigure(segs, track, {}, path + " (kalman)", dir.File("want.svg"));
  EXPECT_EQ(AfterComments(testing::Slurp(dir.File("iri.csv"))),
            testing::Slurp(dir.File("want.csv")));
  EXPECT_EQ(testing::Slurp(dir.File("map.geojson")), testing::Slurp(dir.File("want.geojson")));
  EXPECT_EQ(testing::Slurp(dir.File("fig.svg")), testing::Slurp(dir.File("want.svg")));
  // The estimate's rows are the whole run's too (formatted as the file writes them).
  score::EstimateFile f{whole.t_s, whole.x_m, nn::RoadChannelNames(), e.road_m, {}, {}};
  score::WriteEstimateFile(dir.File("want_est.csv"), f);
  EXPECT_TRUE(AfterComments(testing::Slurp(dir.File("est.csv"))) ==
              AfterComments(testing::Slurp(dir.File("want_est.csv"))));
}

}  // namespace
}  // namespace roadprof::study
