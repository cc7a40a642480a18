// roadprof evaluate: the study's metrics for any estimate against any truth.
#include <cmath>
#include <cstdio>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/json_file.h"
#include "roadprof/road/track_file.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/evaluation.h"
#include "roadprof/score/metrics.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::cli::cmd_evaluate {
namespace {

struct EvaluateArgs {
  std::string truth, estimate, json;
  std::string band = "0.1,1";
  double skip_m = 0.0;
  double wheelbase_m = vehicle::DefaultJeep().wheelbase_m;
  int segment = 0;
};

// The scoring options from the command line, checked before any file is
// read (a bad option is not the file's fault).
score::ScoreOptions ScoreOptionsOf(const EvaluateArgs& a) {
  score::ScoreOptions so;
  std::tie(so.band_min_cycle_per_m, so.band_max_cycle_per_m) = road::ParseBand(a.band, "--band");
  so.segment_length = a.segment;
  try {
    so.Validate();
  } catch (const InputError& err) {
    const std::string f = err.where().field;
    throw InputError({"", 0, f == "segment_length" ? "--segment" : "--" + f}, err.bare_message());
  }
  Require(std::isfinite(a.skip_m) && a.skip_m >= 0, "--skip-m", "must be a number >= 0 (m)");
  Require(std::isfinite(a.wheelbase_m) && a.wheelbase_m > 0 && a.wheelbase_m < 100, "--wheelbase",
          "must be a number in (0, 100) m");
  return so;
}

void Warn(const std::string& what) {
  std::fprintf(stderr, "roadprof evaluate: warning: %s\n", what.c_str());
}

// The scores, with the library's field names turned into the options typed.
score::WheelScores Score(const EvaluateArgs& a, const Mat& truth, const score::EstimateFile& est,
                         const score::ScoreOptions& so) {
  const Vec& x = est.x_m;
  if (x[x.size() - 1] - x[0] - a.skip_m < 0)
    throw InputError({"", 0, "--skip-m"}, "is longer than the record");
  // Only what the estimate's sensors could tell apart is scored (its "estimated:" field).
  const score::ScoredTracks scored =
      score::ScoredTracksOf(truth, est.estimated.value_or(score::EstimatedTracks{}));
  try {
    return score::ScoreWheels(scored.truth_m, est.road_m, x, a.skip_m, so, scored.wheels);
  } catch (const InputError& err) {
    const std::string f = err.where().field;
    throw InputError({"", 0,
                      f == "skip_m"           ? "--skip-m"
                      : f == "band"           ? "--band"
                      : f == "segment_length" ? "--segment"
                                              : f},
                     err.bare_message());
  }
}

void PrintTable(std::FILE* out, const score::WheelScores& ws) {
  std::fprintf(out, "%-5s %8s %8s %8s %12s %8s %6s %12s %6s %12s\n", "wheel", "r_time", "r_logpsd",
               "r_linpsd", "rms_err_m", "rel_rms", "class", "Gd(n0)", "est", "Gd(n0)_est");
  for (const auto& s : ws.wheels)
    std::fprintf(out, "%-5s %8.4f %8.4f %8.4f %12.4g %8.4f %6c %12.4g %6c %12.4g\n",
                 s.wheel.c_str(), s.time_correlation, s.psd_log_correlation,
                 s.psd_linear_correlation, s.rms_error_m, s.relative_rms_error,
                 s.truth_fit.road_class, s.truth_fit.gd_n0_m3, s.estimate_fit.road_class,
                 s.estimate_fit.gd_n0_m3);
  std::fprintf(out, "%-5s %8.4f %8.4f %8.4f\n", "mean", ws.mean_time_correlation,
               ws.mean_psd_log_correlation, ws.mean_psd_linear_correlation);
  std::fprintf(out, "%-5s %14s %14s %10s %10s %10s\n", "wheel", "psd_err_db_mean", "psd_err_db_max",
               "iri_true", "iri_est", "iri_err_%");
  for (const auto& s : ws.wheels)
    std::fprintf(out, "%-5s %14.2f %14.2f %10.3f %10.3f %10.1f\n", s.wheel.c_str(),
                 s.psd_level_error_mean_db, s.psd_level_error_max_db, s.iri_true_m_per_km,
                 s.iri_estimate_m_per_km, s.iri_mean_abs_error_pct);
}

void Run(const EvaluateArgs& a) {
  io::OutputSet outputs({{"--json", a.json}});
  const score::ScoreOptions so = ScoreOptionsOf(a);
  const score::EstimateFile est = score::ReadEstimateFile(a.estimate, /*require_x_m=*/true);
  io::RequireUniformSpacing(est.x_m, est.source, "x_m", 1e-4, est.line_of_row);
  const score::Truth truth = score::TruthAt(a.truth, est, a.wheelbase_m);
  for (const auto& w : truth.warnings) Warn(w);
  const score::WheelScores ws = Score(a, truth.road_m, est, so);
  if (est.estimated && !(*est.estimated == score::EstimatedTracks{}))
    std::fprintf(SummaryStream({a.json}), "scored as the estimate says: %s\n",
                 score::EstimatedComment(*est.estimated).c_str());
  if (est.open_loop)
    Warn(a.estimate +
         " says it is an open-loop diagnostic (true profiles fed back), not an estimate from "
         "accelerations alone");
  // The table is the summary; with --json - the JSON is the data on stdout.
  if (!a.json.empty())
    io::WriteJsonFile(a.json,
                      score::MetricsJson(a.truth, a.estimate, so, a.skip_m, ws, est.estimated));
  outputs.Commit();
  PrintTable(SummaryStream({a.json}), ws);
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  app.add_option("--truth", a->truth,
                 "True profiles: the run file the estimate came from (road_fl..road_rr on the "
                 "same rows) or a road file (x_m,left_m,right_m)")
      ->required();
  app.add_option("--estimate", a->estimate,
                 "Estimate file from `roadprof estimate` (x_m, road_fl..road_rr)")
      ->required();
  app.add_option("--band", a->band,
                 "PSD band NMIN,NMAX for the PSD correlation and the ISO class, cycle/m")
      ->capture_default_str();
  app.add_option("--skip-m", a->skip_m, "Start-up transient dropped before scoring, m")
      ->capture_default_str();
  app.add_option("--wheelbase", a->wheelbase_m,
                 "Wheelbase for a road-file truth (rear wheels at x - wheelbase), m")
      ->capture_default_str();
  app.add_option("--segment", a->segment,
                 "Welch segment length, samples (0: largest power of two <= n/4, <= 1024)")
      ->capture_default_str();
  app.add_option("--json", a->json, "Also write the metrics as JSON to this file");
  app.callback([a] { Run(*a); });
}

}  // namespace

ROADPROF_COMMAND(60, "evaluate",
                 "Score estimated profiles against the truth: correlation, PSD, ISO class, RMS",
                 Setup);

}  // namespace roadprof::cli::cmd_evaluate
