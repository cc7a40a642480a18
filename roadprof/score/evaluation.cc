#include "roadprof/score/evaluation.h"

#include <cmath>
#include <stdexcept>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/profile.h"

namespace roadprof::score {
namespace {

// Requires column `name` of the estimate to equal the truth's, row by row:
// an estimate scored against another run's truth would give a meaningless
// score without complaint.
void RequireSameColumn(const io::CsvTable& truth, const EstimateFile& est, const Vec& b,
                       const char* name, double tol) {
  if (!truth.Has(name) || b.size() == 0) return;
  const Vec a = truth.Column(name);
  for (int i = 0; i < b.size(); ++i)
    if (std::abs(a[i] - b[i]) > tol * std::max(1.0, std::abs(a[i])))
      throw InputError({est.source, est.LineOf(i), name},
                       "differs from the truth's (" + truth.source +
                           ") at the same row: is this the estimate of that run?");
}

// Checks the run identity the estimate records (run_identity.h) against the
// run file given as truth: refuses another run's truth, warns when it
// cannot check.
void CheckRunIdentity(const io::CsvTable& truth, const EstimateFile& est,
                      std::vector<std::string>* warnings) {
  if (!est.run) {
    warnings->push_back(est.source + " " +
                        (est.run_identity_malformed
                             ? "has a malformed 'run identity' comment"
                             : "records no run identity (an older roadprof, or not from "
                               "`roadprof estimate`)") +
                        "; cannot check that it is the estimate of " + truth.source +
                        " (t_s and x_m only are compared)");
    return;
  }
  const RunIdentity& id = *est.run;
  for (const auto& c : id.channels)
    if (!truth.Has(c)) {
      warnings->push_back(truth.source + " has no column " + c + ", so the run identity of " +
                          est.source + " cannot be checked");
      return;
    }
  Mat cols(truth.rows(), static_cast<long>(id.channels.size()));
  for (size_t k = 0; k < id.channels.size(); ++k)
    cols.col(static_cast<long>(k)) = truth.Column(id.channels[k]);
  RunIdentity got = id;
  got.rows = truth.rows();
  got.hash = HashColumns(cols);
  if (got.rows != id.rows || got.hash != id.hash)
    throw InputError({est.source, 0, "run identity"},
                     "the estimate was made from another run than " + truth.source + " (its " +
                         RunIdentityComment(id) + "; the truth's accelerations give " +
                         RunIdentityComment(got) +
                         "): score it against the run file it was estimated from");
}

// A road file: left/right tracks interpolated under the four wheels.
Mat RoadTruthAt(const io::CsvTable& truth, const EstimateFile& est, double wheelbase_m) {
  road::RoadProfile road;
  road.left_m = truth.Column("left_m");
  road.right_m = truth.Column("right_m");
  road.spacing_m = io::RequireUniformSpacing(truth, "x_m");
  road.x0_m = truth.Column("x_m")[0];
  Mat out(est.road_m.rows(), 4);
  for (int i = 0; i < out.rows(); ++i) {
    const double x = est.x_m[i];
    try {
      out(i, 0) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, x);
      out(i, 1) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, x);
      out(i, 2) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, x - wheelbase_m);
      out(i, 3) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, x - wheelbase_m);
    } catch (const std::out_of_range&) {
      throw InputError({est.source, est.LineOf(i), "x_m"},
                       "position outside the truth road " + truth.source);
    }
  }
  return out;
}

// A run file: its road_* columns, once it is shown to be the estimate's run.
Mat RunTruthAt(const io::CsvTable& truth, const EstimateFile& est,
               std::vector<std::string>* warnings) {
  const long rows = est.road_m.rows();
  if (truth.rows() != rows)
    throw InputError({truth.source, 0, ""}, "has " + std::to_string(truth.rows()) +
                                                " rows, the estimate " + std::to_string(rows) +
                                                ": a run file must be the one the estimate came "
                                                "from");
  CheckRunIdentity(truth, est, warnings);
  RequireSameColumn(truth, est, est.t_s, "t_s", 1e-9);
  RequireSameColumn(truth, est, est.x_m, "x_m", 1e-9);
  Mat out(rows, 4);
  for (int w = 0; w < 4; ++w) out.col(w) = truth.Column(kRoadChannels[w]);
  return out;
}

}  // namespace

Truth TruthAt(const std::string& truth_path, const EstimateFile& estimate, double wheelbase_m) {
  const io::CsvTable truth = io::ReadCsv(truth_path);
  Truth t;
  t.road_m = truth.Has("left_m") ? RoadTruthAt(truth, estimate, wheelbase_m)
                                 : RunTruthAt(truth, estimate, &t.warnings);
  return t;
}

nlohmann::json MetricsJson(const std::string& truth_path, const std::string& estimate_path,
                           const ScoreOptions& so, double skip_m, const WheelScores& ws) {
  nlohmann::json j;
  j["format"] = "roadprof.metrics";
  j["format_version"] = 1;
  j["truth"] = truth_path;
  j["estimate"] = estimate_path;
  j["band_cycle_per_m"] = {so.band_min_cycle_per_m, so.band_max_cycle_per_m};
  j["skip_m"] = skip_m;
  j["spacing_m"] = ws.spacing_m;
  for (const auto& s : ws.wheels) j["wheels"][s.wheel] = ToJson(s);
  j["mean"] = MeansToJson(ws);
  return j;
}

}  // namespace roadprof::score
