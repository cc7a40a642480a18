// roadprof evaluate: the study's metrics for any estimate against any truth.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apps/roadprof/command.h"
#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/json_file.h"
#include "roadprof/road/profile.h"
#include "roadprof/road/track_file.h"
#include "roadprof/study/metrics.h"
#include "roadprof/study/run_identity.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::cli {
namespace {

struct EvaluateArgs {
  std::string truth, estimate, json;
  std::string band = "0.1,1";
  double skip_m = 0.0;
  double wheelbase_m = vehicle::DefaultJeep().wheelbase_m;
  int segment = 0;
};

// Requires column `name` of the estimate to equal the truth's, row by row:
// an estimate scored against another run's truth would give a meaningless
// score without complaint.
void RequireSameColumn(const io::CsvTable& truth, const io::CsvTable& est, const char* name,
                       double tol) {
  if (!truth.Has(name) || !est.Has(name)) return;
  const Vec a = truth.Column(name), b = est.Column(name);
  for (int i = 0; i < est.rows(); ++i)
    if (std::abs(a[i] - b[i]) > tol * std::max(1.0, std::abs(a[i])))
      throw InputError({est.source, est.LineOf(i), name},
                       "differs from the truth's (" + truth.source +
                           ") at the same row: is this the estimate of that run?");
}

// Checks the run identity the estimate records (run_identity.h) against the
// run file given as truth: refuses another run's truth, warns when it
// cannot check.
void CheckRunIdentity(const io::CsvTable& truth, const io::CsvTable& est) {
  bool malformed = false;
  const auto id = study::FindRunIdentity(est.comments, &malformed);
  if (!id) {
    std::fprintf(stderr,
                 "roadprof evaluate: warning: %s %s; cannot check that it is the estimate of "
                 "%s (t_s and x_m only are compared)\n",
                 est.source.c_str(),
                 malformed ? "has a malformed 'run identity' comment"
                           : "records no run identity (an older roadprof, or not from "
                             "`roadprof estimate`)",
                 truth.source.c_str());
    return;
  }
  for (const auto& c : id->channels)
    if (!truth.Has(c)) {
      std::fprintf(stderr,
                   "roadprof evaluate: warning: %s has no column %s, so the run identity of %s "
                   "cannot be checked\n",
                   truth.source.c_str(), c.c_str(), est.source.c_str());
      return;
    }
  Mat cols(truth.rows(), static_cast<long>(id->channels.size()));
  for (size_t k = 0; k < id->channels.size(); ++k)
    cols.col(static_cast<long>(k)) = truth.Column(id->channels[k]);
  study::RunIdentity got = *id;
  got.rows = truth.rows();
  got.hash = study::HashColumns(cols);
  if (got.rows != id->rows || got.hash != id->hash)
    throw InputError({est.source, 0, "run identity"},
                     "the estimate was made from another run than " + truth.source + " (its " +
                         study::RunIdentityComment(*id) + "; the truth's accelerations give " +
                         study::RunIdentityComment(got) +
                         "): score it against the run file it was estimated from");
}

// The true heights under the four wheels at the estimate's positions: from a
// run file (road_* columns on the same rows) or from a road file (left/right
// tracks interpolated at x for the front wheels and at x - wheelbase for the
// rear wheels).
Mat TruthAt(const EvaluateArgs& a, const io::CsvTable& est, const Vec& x_est) {
  const io::CsvTable truth = io::ReadCsv(a.truth);
  Mat out(est.rows(), 4);
  if (truth.Has("left_m")) {
    road::RoadProfile road;
    road.left_m = truth.Column("left_m");
    road.right_m = truth.Column("right_m");
    road.spacing_m = io::RequireUniformSpacing(truth, "x_m");
    road.x0_m = truth.Column("x_m")[0];
    for (int i = 0; i < est.rows(); ++i) {
      const double x = x_est[i];
      try {
        out(i, 0) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, x);
        out(i, 1) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, x);
        out(i, 2) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, x - a.wheelbase_m);
        out(i, 3) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, x - a.wheelbase_m);
      } catch (const std::out_of_range&) {
        throw InputError({a.estimate, est.LineOf(i), "x_m"},
                         "position outside the truth road " + a.truth);
      }
    }
    return out;
  }
  if (truth.rows() != est.rows())
    throw InputError({a.truth, 0, ""}, "has " + std::to_string(truth.rows()) +
                                           " rows, the estimate " + std::to_string(est.rows()) +
                                           ": a run file must be the one the estimate came from");
  CheckRunIdentity(truth, est);
  RequireSameColumn(truth, est, "t_s", 1e-9);
  RequireSameColumn(truth, est, "x_m", 1e-9);
  for (int w = 0; w < 4; ++w) out.col(w) = truth.Column(kRoadChannels[w]);
  return out;
}

void Run(const EvaluateArgs& a) {
  // Options first, before any file is read (a bad option is not the file's fault).
  study::ScoreOptions so;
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
  const io::CsvTable est = io::ReadCsv(a.estimate);
  const Vec x = est.Column("x_m");
  io::RequireUniformSpacing(est, "x_m", 1e-4);
  Mat e(est.rows(), 4);
  for (int w = 0; w < 4; ++w) e.col(w) = est.Column(kRoadChannels[w]);
  const Mat t = TruthAt(a, est, x);
  if (x[x.size() - 1] - x[0] - a.skip_m < 0)
    throw InputError({"", 0, "--skip-m"}, "is longer than the record");
  study::WheelScores ws;
  try {
    ws = study::ScoreWheels(t, e, x, a.skip_m, so);
  } catch (const InputError& err) {
    const std::string f = err.where().field;
    throw InputError({"", 0,
                      f == "skip_m"           ? "--skip-m"
                      : f == "band"           ? "--band"
                      : f == "segment_length" ? "--segment"
                                              : f},
                     err.bare_message());
  }
  for (const auto& c : est.comments)
    if (c.find("OPEN LOOP") != std::string::npos || c.find("open loop") != std::string::npos)
      std::fprintf(stderr,
                   "roadprof evaluate: warning: %s says it is an open-loop diagnostic (true "
                   "profiles fed back), not an estimate from accelerations alone\n",
                   a.estimate.c_str());

  nlohmann::json j;
  j["format"] = "roadprof.metrics";
  j["format_version"] = 1;
  j["truth"] = a.truth;
  j["estimate"] = a.estimate;
  j["band_cycle_per_m"] = {so.band_min_cycle_per_m, so.band_max_cycle_per_m};
  j["skip_m"] = a.skip_m;
  j["spacing_m"] = ws.spacing_m;
  std::printf("%-5s %8s %8s %8s %12s %8s %6s %12s %6s %12s\n", "wheel", "r_time", "r_logpsd",
              "r_linpsd", "rms_err_m", "rel_rms", "class", "Gd(n0)", "est", "Gd(n0)_est");
  for (const auto& s : ws.wheels) {
    std::printf("%-5s %8.4f %8.4f %8.4f %12.4g %8.4f %6c %12.4g %6c %12.4g\n", s.wheel.c_str(),
                s.time_correlation, s.psd_log_correlation, s.psd_linear_correlation, s.rms_error_m,
                s.relative_rms_error, s.truth_fit.road_class, s.truth_fit.gd_n0_m3,
                s.estimate_fit.road_class, s.estimate_fit.gd_n0_m3);
    j["wheels"][s.wheel] = study::ToJson(s);
  }
  std::printf("%-5s %8.4f %8.4f %8.4f\n", "mean", ws.mean_time_correlation,
              ws.mean_psd_log_correlation, ws.mean_psd_linear_correlation);
  std::printf("%-5s %14s %14s %10s %10s %10s\n", "wheel", "psd_err_db_mean", "psd_err_db_max",
              "iri_true", "iri_est", "iri_err_%");
  for (const auto& s : ws.wheels)
    std::printf("%-5s %14.2f %14.2f %10.3f %10.3f %10.1f\n", s.wheel.c_str(),
                s.psd_level_error_mean_db, s.psd_level_error_max_db, s.iri_true_m_per_km,
                s.iri_estimate_m_per_km, s.iri_mean_abs_error_pct);
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  j["mean"] = {{"time_correlation", ws.mean_time_correlation},
               {"psd_log_correlation", ws.mean_psd_log_correlation},
               {"psd_linear_correlation", ws.mean_psd_linear_correlation},
               {"psd_level_error_mean_db", ws.mean_psd_level_error_mean_db},
               {"psd_level_error_max_db", ws.mean_psd_level_error_max_db},
               {"iri_true_m_per_km", num(ws.mean_iri_true_m_per_km)},
               {"iri_estimate_m_per_km", num(ws.mean_iri_estimate_m_per_km)},
               {"iri_mean_abs_error_pct", num(ws.mean_iri_mean_abs_error_pct)}};
  if (!a.json.empty()) io::WriteJsonFile(a.json, j);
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

}  // namespace roadprof::cli
