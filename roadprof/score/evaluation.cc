#include "roadprof/score/evaluation.h"

#include <algorithm>
#include <cmath>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/profile.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::score {
namespace {

// Requires column `name` of the estimate to equal the truth's, row by row:
// an estimate scored against another run's truth would give a meaningless
// score without complaint.
void RequireSameColumn(const Vec& truth, const std::string& truth_source, const EstimateFile& est,
                       const Vec& b, const char* name, double tol) {
  if (truth.size() == 0 || b.size() == 0) return;
  for (int i = 0; i < b.size(); ++i)
    if (std::abs(truth[i] - b[i]) > tol * std::max(1.0, std::abs(truth[i])))
      throw InputError({est.source, est.LineOf(i), name},
                       "differs from the truth's (" + truth_source +
                           ") at the same row: is this the estimate of that run?");
}

// The run's column `name` (an acceleration, x_m or speed_m_per_s), or an
// empty vector when the run has none.
Vec RunColumn(const vehicle::Run& run, const std::string& name) {
  for (size_t c = 0; c < kAccChannels.size(); ++c)
    if (name == kAccChannels[c]) return run.acc.col(static_cast<long>(c));
  if (name == kDistanceColumn) return run.x_m;
  if (name == vehicle::kSpeedColumn) return run.speed_m_per_s;
  return Vec();
}

// Checks the run identity the estimate records (run_identity.h) against the
// run file given as truth: refuses another run's truth, warns when it
// cannot check.
void CheckRunIdentity(const vehicle::Run& truth, const io::CsvTable& table,
                      const std::string& truth_source, const EstimateFile& est,
                      std::vector<std::string>* warnings) {
  if (!est.run) {
    warnings->push_back(est.source + " " +
                        (est.run_identity_malformed
                             ? "has a malformed 'run identity' comment"
                             : "records no run identity (an older roadprof, or not from "
                               "`roadprof estimate`)") +
                        "; cannot check that it is the estimate of " + truth_source +
                        " (t_s and x_m only are compared)");
    return;
  }
  const RunIdentity& id = *est.run;
  const long rows = truth.t_s.size();
  Mat cols(rows, static_cast<long>(id.channels.size()));
  for (size_t k = 0; k < id.channels.size(); ++k) {
    const Vec c =
        table.Has(id.channels[k]) ? table.Column(id.channels[k]) : RunColumn(truth, id.channels[k]);
    if (c.size() != rows) {
      warnings->push_back(truth_source + " has no column " + id.channels[k] +
                          ", so the run identity of " + est.source + " cannot be checked");
      return;
    }
    cols.col(static_cast<long>(k)) = c;
  }
  const RunIdentity got = RunIdentityOf(id.channels, cols);
  if (got.rows != id.rows || got.hash != id.hash)
    throw InputError({est.source, 0, "run identity"},
                     "the estimate was made from another run than " + truth_source + " (its " +
                         RunIdentityComment(id) + "; the truth's accelerations give " +
                         RunIdentityComment(got) +
                         "): score it against the run file it was estimated from");
}

// Checks the road identity the estimate carries from its run (run_identity.h)
// against the road file given as truth: refuses another road, warns when
// it cannot check.
void CheckRoadIdentity(const road::RoadProfile& road, const std::string& road_source,
                       const EstimateFile& est, std::vector<std::string>* warnings) {
  if (!est.road) {
    warnings->push_back(est.source + " " +
                        (est.road_identity_malformed
                             ? "has a malformed 'road identity' comment"
                             : "records no road identity (its run file did not say which road "
                               "it was driven over)") +
                        "; cannot check that its run was driven over " + road_source);
    return;
  }
  const RoadIdentity got = RoadIdentityOf(road);
  if (got.rows != est.road->rows || got.hash != est.road->hash)
    throw InputError({est.source, 0, "road identity"},
                     "the estimate's run was driven over another road than " + road_source +
                         " (its " + RoadIdentityComment(*est.road) + "; " + road_source +
                         " gives " + RoadIdentityComment(got) +
                         "): score it against the road its run was simulated on");
}

// A road file: left/right tracks interpolated under the four wheels.
Mat RoadTruthAt(const std::string& path, const EstimateFile& est, double wheelbase_m,
                std::vector<std::string>* warnings) {
  const road::RoadProfile road = road::ReadRoadCsv(path);
  CheckRoadIdentity(road, path, est, warnings);
  // Inside the road by a hair less than HeightAt allows, so that it never
  // throws: a position off the road is the estimate's fault, at its line.
  const double tol_m = 1e-9 * road.spacing_m;
  for (int i = 0; i < est.x_m.size(); ++i)
    if (!(est.x_m[i] - wheelbase_m >= road.x0_m - tol_m && est.x_m[i] <= road.end_m() + tol_m))
      throw InputError({est.source, est.LineOf(i), std::string(kDistanceColumn)},
                       "position " + FormatNumber(est.x_m[i]) +
                           " m puts a wheel outside the truth road " + path + " (" +
                           FormatNumber(road.x0_m) + ".." + FormatNumber(road.end_m()) +
                           " m, rear wheels " + FormatNumber(wheelbase_m) + " m behind)");
  Mat out(est.road_m.rows(), 4);
  for (int i = 0; i < out.rows(); ++i) {
    const double x = est.x_m[i];
    out(i, 0) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, x);
    out(i, 1) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, x);
    out(i, 2) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, x - wheelbase_m);
    out(i, 3) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, x - wheelbase_m);
  }
  return out;
}

// A run file: its road_* columns, once it is shown to be the estimate's run.
Mat RunTruthAt(const io::CsvTable& table, const EstimateFile& est,
               std::vector<std::string>* warnings) {
  // A run of another sensor set (vehicle/sensors.h) has its own columns
  // instead of the seven: what the truth needs of it is t_s, x_m and road_*,
  // and the identity is taken over the columns the estimate names.
  bool seven = true;
  for (const auto c : kAccChannels) seven = seven && table.Has(c);
  const vehicle::Run truth = vehicle::RunFromCsvTable(table, /*accelerations=*/seven);
  const long rows = est.road_m.rows();
  if (truth.t_s.size() != rows)
    throw InputError({table.source, 0, ""}, "has " + std::to_string(truth.t_s.size()) +
                                                " rows, the estimate " + std::to_string(rows) +
                                                ": a run file must be the one the estimate came "
                                                "from");
  if (truth.road.cols() != 4)
    throw InputError({table.source, table.header_line, std::string(kRoadChannels[0])},
                     "the run file has no road_* columns: it holds no truth to score against");
  CheckRunIdentity(truth, table, table.source, est, warnings);
  RequireSameColumn(truth.t_s, table.source, est, est.t_s, "t_s", 1e-9);
  RequireSameColumn(truth.x_m, table.source, est, est.x_m, "x_m", 1e-9);
  return truth.road;
}

}  // namespace

Truth TruthAt(const std::string& truth_path, const EstimateFile& estimate, double wheelbase_m) {
  // The header tells a road file (x_m,left_m,right_m) from a run file; each
  // is then read by its format's one reader (a road file read again by
  // road::ReadRoadCsv: the price of keeping that reader whole).
  const io::CsvTable table = io::ReadCsv(truth_path);
  Truth t;
  t.road_m = table.Has("left_m") ? RoadTruthAt(truth_path, estimate, wheelbase_m, &t.warnings)
                                 : RunTruthAt(table, estimate, &t.warnings);
  return t;
}

Truth TruthFromRunTable(const io::CsvTable& table, const EstimateFile& estimate) {
  Truth t;
  t.road_m = RunTruthAt(table, estimate, &t.warnings);
  return t;
}

nlohmann::json MetricsJson(const std::string& truth_path, const std::string& estimate_path,
                           const ScoreOptions& so, double skip_m, const WheelScores& ws,
                           const std::optional<EstimatedTracks>& estimated) {
  nlohmann::json j;
  j["format"] = "roadprof.metrics";
  j["format_version"] = 1;
  j["truth"] = truth_path;
  j["estimate"] = estimate_path;
  j["band_cycle_per_m"] = {so.band_min_cycle_per_m, so.band_max_cycle_per_m};
  j["skip_m"] = skip_m;
  j["spacing_m"] = ws.spacing_m;
  for (const auto& s : ws.wheels) j["wheels"][s.wheel] = ToJson(s);
  if (estimated) j["estimated"] = EstimatedComment(*estimated);
  j["mean"] = MeansToJson(ws);
  return j;
}

}  // namespace roadprof::score
