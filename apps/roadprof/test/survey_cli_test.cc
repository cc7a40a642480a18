// Positions, maps and many runs through the binary (docs/survey.md): a
// simulated run on a route carries lat_deg, lon_deg to the survey table, the
// GeoJSON and the figure; a run with only a track gets x from it; bad tracks
// and bad folders are refused with file, line and field, nothing written;
// a folder of runs gives one estimate and survey per run, deterministic in
// the thread count, a failed run reported and the others written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/io/csv.h"
#include "roadprof/io/json_file.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/geojson_check.h"
#include "roadprof/vehicle/gps.h"

namespace roadprof::cli {
namespace {

namespace fs = std::filesystem;
using testing::AfterComments;
using testing::CliResult;
using testing::RunCli;
using testing::Slurp;
using testing::TempDir;

bool Has(const std::string& s, const std::string& needle) {
  return s.find(needle) != std::string::npos;
}

// A 650 m class-C road, and a run on a two-leg route north-east of 45 N 7 E
// with 10 Hz fixes held in the 200 Hz log.
std::string MakeRouteRun(const TempDir& dir, const std::string& name = "run.csv",
                         const std::string& speed = "22") {
  const std::string road = dir.File("road.csv"), route = dir.File("route.csv");
  if (!testing::Exists(road)) {
    EXPECT_EQ(RunCli({"road", "--class", "C", "--band", "0.05,5", "--length", "650", "--seed", "3",
                      "--out", road})
                  .exit_code,
              0);
    dir.Write("route.csv", "lat_deg,lon_deg\n45.0,7.0\n45.003,7.004\n45.007,7.005\n");
  }
  const CliResult r = RunCli({"simulate", "--road", road, "--route", route, "--gps-rate", "10",
                              "--duration", "25", "--speed", speed, "--out", dir.File(name)});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir.File(name);
}

// Rewrites a run without some columns (a user's run without x_m or speed).
void DropColumns(const std::string& in, const std::string& out,
                 const std::vector<std::string>& drop) {
  const io::CsvTable t = io::ReadCsv(in);
  std::vector<std::string> names;
  std::vector<int> keep;
  for (size_t c = 0; c < t.names.size(); ++c)
    if (std::find(drop.begin(), drop.end(), t.names[c]) == drop.end()) {
      names.push_back(t.names[c]);
      keep.push_back(static_cast<int>(c));
    }
  Mat m(t.rows(), static_cast<long>(keep.size()));
  for (size_t c = 0; c < keep.size(); ++c) m.col(static_cast<long>(c)) = t.data.col(keep[c]);
  io::WriteCsv(out, names, m, {});
}

TEST(SurveyCliTest, RouteToSurveyTableGeoJsonAndFigure) {
  TempDir dir;
  const std::string run = MakeRouteRun(dir);
  const io::CsvTable t = io::ReadCsv(run);
  ASSERT_TRUE(t.Has("lat_deg") && t.Has("lon_deg"));
  const std::string est = dir.File("est.csv"), iri = dir.File("iri.csv"),
                    map = dir.File("s.geojson"), fig = dir.File("s.svg");
  const CliResult r = RunCli({"estimate", "--method", "kalman", "--data", run, "--out", est,
                              "--iri-out", iri, "--geojson", map, "--plot", fig});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = io::ReadJsonFile(map);
  // 100 m segments from x = 100 m to the run's end (about 550 m): 4 per track.
  testing::ExpectSurveyGeoJson(j, 8);
  EXPECT_EQ(j["features"][0]["properties"]["estimator"], "kalman");
  EXPECT_TRUE(Has(Slurp(iri), "iso_class,start_lat_deg,start_lon_deg,end_lat_deg,end_lon_deg\n"));
  EXPECT_TRUE(Has(Slurp(fig), "<svg"));
  EXPECT_TRUE(Has(Slurp(est), "lat_deg, lon_deg hold their values in steps"));
}

// A run with a track and neither x_m nor a speed: x is the great-circle
// distance along the track, which is the route's own distance the
// simulation drove (from the run's start: x0 = 2.28 m, the wheelbase).
TEST(SurveyCliTest, DistanceFromTheTrackAlone) {
  TempDir dir;
  const std::string run = MakeRouteRun(dir);
  DropColumns(run, dir.File("gps_only.csv"), {"x_m", "speed_m_per_s"});
  const std::string est = dir.File("est.csv");
  const CliResult r = RunCli({"estimate", "--method", "kalman", "--data", dir.File("gps_only.csv"),
                              "--out", est, "--iri-out", dir.File("iri.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Vec x_true = io::ReadCsv(run).Column("x_m");
  const Vec x = io::ReadCsv(est).Column("x_m");
  ASSERT_EQ(x.size(), x_true.size());
  const long n = x.size();
  // Fixes every 0.1 s (2.2 m): between them x is linear in time, as the
  // constant-speed drive is, so on a straight leg x is the route's distance
  // within 5 mm (measured 1.4 mm: simulate places the axle linearly in
  // lat/lon between vertices, a line 3e-6 longer than the great circle over
  // the 445 m leg). At the route's corner (x = 445 m, a turn of 33
  // degrees) the chord between the two fixes around it cuts the corner: by
  // at most 2.2 m (1 - cos(16.5 deg)) = 0.091 m, and the track is that much
  // shorter from there on.
  const double corner_m = 445, cut_m = 2.2 * (1 - std::cos(16.5 * 3.14159265 / 180));
  for (long k = 0; k < n; k += 97) {
    const double d = x[k] - (x_true[k] - x_true[0]);
    if (x_true[k] < corner_m - 2.2)
      EXPECT_NEAR(d, 0, 5e-3) << k;
    else
      EXPECT_TRUE(d <= 5e-3 && d >= -cut_m - 5e-3) << k << " " << d;
  }
  EXPECT_LT(x[n - 1] - (x_true[n - 1] - x_true[0]), -0.05);  // the corner's cut is there
  EXPECT_TRUE(Has(Slurp(est), "great-circle distance along its track"));
}

// Replaces data line `line` (1-based in the file) by applying `edit` to it.
std::string EditLine(const std::string& text, int line, const std::string& column,
                     const std::string& value) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  int header = 0;
  while (lines[header][0] == '#') ++header;
  std::vector<std::string> names;
  {
    std::string h = lines[header] + ",";
    for (size_t a = 0, b; (b = h.find(',', a)) != std::string::npos; a = b + 1)
      names.push_back(h.substr(a, b - a));
  }
  const size_t col = std::find(names.begin(), names.end(), column) - names.begin();
  std::string& l = lines[line - 1];
  std::vector<std::string> cells;
  std::string c = l + ",";
  for (size_t a = 0, b; (b = c.find(',', a)) != std::string::npos; a = b + 1)
    cells.push_back(c.substr(a, b - a));
  cells[col] = value;
  l.clear();
  for (size_t i = 0; i < cells.size(); ++i) l += (i ? "," : "") + cells[i];
  std::string out;
  for (const auto& s : lines) out += s + "\n";
  return out;
}

int HeaderLine(const std::string& path) { return io::ReadCsv(path).header_line; }

TEST(SurveyCliTest, RefusesBadTracksNamingFileLineAndField) {
  TempDir dir;
  const std::string run = MakeRouteRun(dir);
  const std::string text = Slurp(run);
  const int h = HeaderLine(run);
  const std::string out = dir.File("est.csv"), iri = dir.File("iri.csv");
  struct Case {
    int line;
    std::string column, value, words;
  };
  // Line h + 41 is row 40, the fix at 0.2 s (fixes every 20 rows from row 0).
  for (const Case& c :
       {Case{h + 11, "lat_deg", "95", "[-90, 90]"}, Case{h + 12, "lon_deg", "181", "[-180, 180]"},
        Case{h + 41, "lat_deg", "45.01", "jumps"}}) {
    const std::string bad = dir.Write("bad.csv", EditLine(text, c.line, c.column, c.value));
    const CliResult r =
        RunCli({"estimate", "--method", "kalman", "--data", bad, "--out", out, "--iri-out", iri});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(Has(r.err, bad + ":" + std::to_string(c.line) + ":")) << r.err;
    EXPECT_TRUE(Has(r.err, "'" + c.column + "'")) << r.err;
    EXPECT_TRUE(Has(r.err, c.words)) << r.err;
    EXPECT_FALSE(testing::Exists(out));
    EXPECT_FALSE(testing::Exists(iri));
  }
  // --geojson without a track.
  DropColumns(run, dir.File("no_track.csv"), {"lat_deg", "lon_deg"});
  const CliResult r = RunCli({"estimate", "--method", "kalman", "--data", dir.File("no_track.csv"),
                              "--out", out, "--geojson", dir.File("m.geojson")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "lat_deg")) << r.err;
  EXPECT_FALSE(testing::Exists(out));
}

std::vector<std::string> Listing(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(SurveyCliTest, ManyRunsOneFolderDeterministicFailuresReported) {
  TempDir dir;
  fs::create_directory(dir.File("runs"));
  MakeRouteRun(dir, "runs/a.csv");
  MakeRouteRun(dir, "runs/b.csv");
  dir.Write("runs/c.csv", "t_s,acc_fl\n0,1\n0.005,1\n");  // no accelerations: fails
  dir.Write("runs/notes.txt", "not a run\n");
  const CliResult one = RunCli(
      {"estimate", "--method", "kalman", "--data", dir.File("runs"), "--out", dir.File("out1")});
  EXPECT_EQ(one.exit_code, 5) << one.err;
  EXPECT_TRUE(Has(one.err, "c.csv")) << one.err;
  // Each run's summary names its files where they end up, not the
  // temporary folder they are written into.
  const std::string said = one.out + one.err;
  EXPECT_TRUE(Has(said, "-> " + dir.File("out1/a.estimate.csv") + "\n")) << said;
  EXPECT_TRUE(Has(said, "-> " + dir.File("out1/b.survey.csv") + "\n")) << said;
  EXPECT_FALSE(Has(said, ".tmp")) << said;
  const std::vector<std::string> want = {
      ".roadprof-results", "a.estimate.csv", "a.geojson",  "a.survey.csv", "b.estimate.csv",
      "b.geojson",         "b.survey.csv",   "failed.txt", "survey.csv",   "survey.geojson"};
  EXPECT_EQ(Listing(dir.File("out1")), want);
  const std::string merged = Slurp(dir.File("out1/survey.csv"));
  EXPECT_TRUE(
      Has(merged, "\nrun,track,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class,start_lat_deg"));
  EXPECT_TRUE(Has(merged, "\na,left,100,200,") && Has(merged, "\nb,right,")) << merged;
  EXPECT_TRUE(Has(Slurp(dir.File("out1/failed.txt")), "c.csv"));
  testing::ExpectSurveyGeoJson(io::ReadJsonFile(dir.File("out1/survey.geojson")), 16);
  // Two threads: the same files, byte for byte.
  const CliResult two = RunCli({"estimate", "--method", "kalman", "--data", dir.File("runs/a.csv"),
                                dir.File("runs/b.csv"), dir.File("runs/c.csv"), "--out",
                                dir.File("out2"), "--threads", "2"});
  EXPECT_EQ(two.exit_code, 5) << two.err;
  ASSERT_EQ(Listing(dir.File("out2")), want);
  for (const auto& f : want) {
    if (f == "failed.txt") continue;  // names each run's path as given
    EXPECT_EQ(Slurp(dir.File("out1/" + f)), Slurp(dir.File("out2/" + f))) << f;
  }
  // Without failures: exit 0; into a folder roadprof wrote, only with --force.
  const std::vector<std::string> good = {"estimate",
                                         "--method",
                                         "kalman",
                                         "--data",
                                         dir.File("runs/a.csv"),
                                         dir.File("runs/b.csv"),
                                         "--out",
                                         dir.File("out1")};
  const CliResult again = RunCli(good);
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_TRUE(Has(again.err, "'--out'") && Has(again.err, "not empty")) << again.err;
  EXPECT_TRUE(testing::Exists(dir.File("out1/failed.txt")));  // untouched
  std::vector<std::string> forced = good;
  forced.push_back("--force");
  EXPECT_EQ(RunCli(forced).exit_code, 0);
  EXPECT_FALSE(testing::Exists(dir.File("out1/failed.txt")));  // replaced whole
}

// With --plot svg (or png) every run of a batch gets its figure beside its
// survey and map, and each run's files are the single-run command's: the
// same figure bytes, the same estimate and survey rows (their comments name
// the folder's file names), the same map but for the batch's `run` property.
TEST(SurveyCliTest, ManyRunsGetAFigureEachAsOneRunWould) {
  TempDir dir;
  fs::create_directory(dir.File("runs"));
  const std::string a = MakeRouteRun(dir, "runs/a.csv"), b = MakeRouteRun(dir, "runs/b.csv", "17");
  const CliResult r = RunCli({"estimate", "--method", "kalman", "--data", a, b, "--out",
                              dir.File("out"), "--plot", "svg"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(
      Listing(dir.File("out")),
      (std::vector<std::string>{".roadprof-results", "a.estimate.csv", "a.geojson", "a.survey.csv",
                                "a.survey.svg", "b.estimate.csv", "b.geojson", "b.survey.csv",
                                "b.survey.svg", "survey.csv", "survey.geojson"}));
  for (const auto& [name, run] : {std::pair<std::string, std::string>{"a", a}, {"b", b}}) {
    SCOPED_TRACE(name);
    const std::string est = dir.File(name + "_est.csv"), iri = dir.File(name + "_iri.csv"),
                      map = dir.File(name + ".geojson"), fig = dir.File(name + ".svg");
    const CliResult one = RunCli({"estimate", "--method", "kalman", "--data", run, "--out", est,
                                  "--iri-out", iri, "--geojson", map, "--plot", fig});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const std::string out = dir.File("out/" + name);
    EXPECT_TRUE(Has(Slurp(fig), "<svg"));
    EXPECT_EQ(Slurp(out + ".survey.svg"), Slurp(fig));
    EXPECT_EQ(AfterComments(Slurp(out + ".survey.csv")), AfterComments(Slurp(iri)));
    EXPECT_EQ(AfterComments(Slurp(out + ".estimate.csv")), AfterComments(Slurp(est)));
    nlohmann::json batch = io::ReadJsonFile(out + ".geojson");
    for (auto& f : batch["features"]) {
      EXPECT_EQ(f["properties"]["run"], name);
      f["properties"].erase("run");
    }
    EXPECT_EQ(batch, io::ReadJsonFile(map));
  }
  // PNG figures too; a file name instead of the format is refused before
  // anything is read or written.
  const CliResult png = RunCli({"estimate", "--method", "kalman", "--data", dir.File("runs"),
                                "--out", dir.File("png"), "--plot", "png"});
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(Slurp(dir.File("png/a.survey.png")).substr(1, 3), "PNG");
  const CliResult named = RunCli({"estimate", "--method", "kalman", "--data", a, b, "--out",
                                  dir.File("named"), "--plot", "fig.png"});
  EXPECT_EQ(named.exit_code, 2);
  EXPECT_TRUE(Has(named.err, "'--plot'") && Has(named.err, "png or svg")) << named.err;
  EXPECT_FALSE(testing::Exists(dir.File("named")));
}

// A job's list of runs that holds a single run still writes a folder when
// --out ends in '/' (docs/survey.md, parts of thousands of runs).
TEST(SurveyCliTest, OneRunIntoAFolderWithATrailingSlash) {
  TempDir dir;
  const std::string run = MakeRouteRun(dir, "a.csv");
  const CliResult r =
      RunCli({"estimate", "--method", "kalman", "--data", run, "--out", dir.File("part") + "/"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Listing(dir.File("part")),
            (std::vector<std::string>{".roadprof-results", "a.estimate.csv", "a.geojson",
                                      "a.survey.csv", "survey.csv", "survey.geojson"}));
}

TEST(SurveyCliTest, RefusesEmptyFoldersAndFoldersRoadprofDidNotWrite) {
  TempDir dir;
  fs::create_directory(dir.File("empty"));
  dir.Write("empty/readme.txt", "no runs here\n");
  const CliResult none = RunCli(
      {"estimate", "--method", "kalman", "--data", dir.File("empty"), "--out", dir.File("out")});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_TRUE(Has(none.err, dir.File("empty") + ": field '--data'")) << none.err;
  EXPECT_TRUE(Has(none.err, "no run")) << none.err;
  EXPECT_FALSE(testing::Exists(dir.File("out")));
  // A user's folder: refused, with or without --force, its file kept.
  fs::create_directory(dir.File("runs"));
  MakeRouteRun(dir, "runs/a.csv");
  fs::create_directory(dir.File("mine"));
  dir.Write("mine/thesis.tex", "PRECIOUS\n");
  for (const bool force : {false, true}) {
    std::vector<std::string> args = {"estimate",       "--method", "kalman",        "--data",
                                     dir.File("runs"), "--out",    dir.File("mine")};
    if (force) args.push_back("--force");
    const CliResult r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(Has(r.err, "'--out'")) << r.err;
    EXPECT_EQ(Listing(dir.File("mine")), std::vector<std::string>{"thesis.tex"});
    EXPECT_EQ(Slurp(dir.File("mine/thesis.tex")), "PRECIOUS\n");
  }
}

}  // namespace
}  // namespace roadprof::cli
