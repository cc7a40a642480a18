#include "roadprof/study/report.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/json_file.h"
#include "roadprof/train/summary_json.h"

namespace roadprof::study {
namespace {

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

}  // namespace

namespace {

// Every Table 3 row set of a result, in file order: the default network,
// the paper's network, the vehicle sensitivity row.
std::vector<const CombinationResult*> AllRows(const StudyResult& r) {
  std::vector<const CombinationResult*> rows;
  for (const auto& c : r.combinations) rows.push_back(&c);
  for (const auto& c : r.paper_network) rows.push_back(&c);
  for (const auto& c : r.kalman) rows.push_back(&c);
  for (const auto& c : r.sensitivity) rows.push_back(&c);
  return rows;
}

// A trainer's one-line report without its wall-clock time (result files
// must not differ between runs; timings.json has the times).
std::string BriefWithoutTime(const train::TrainSummary& t) {
  std::string b = t.BriefReport();
  const size_t comma = b.rfind(", ");
  if (comma != std::string::npos && b.size() > comma + 3 && b.compare(b.size() - 2, 2, " s") == 0 &&
      b.find_first_not_of("0123456789.e+-", comma + 2) == b.size() - 2)
    b.erase(comma);
  return b;
}

// A number for table3.csv; a score not computed (NaN) is an empty cell.

// The comment lines and the header of table3.csv.
void WriteTable3CsvHeader(std::ostream& o) {
  o << "# roadprof reproduce: the paper's Table 3, closed-loop estimation of test roads the "
       "network never saw\n";
  o << "# network: default = roadprof's NARX (study [network]); paper_narx = the paper's NARX "
       "(inputs 0:2, feedback 1:2) trained open loop then closed loop ([paper_network]); "
       "kalman = the Kalman filter + RTS smoother on the vehicle model, no training ([kalman]); "
       "vehicle: the vehicle simulated (a row with another vehicle is the sensitivity row)\n";
  o << "# psd_log_correlation: Pearson of log10 PSDs over the band; psd_linear_correlation: of "
       "linear PSDs; psd_level_error_*_db: |10 log10(G_est/G_true)| over third-octave bands in "
       "the band; iri_*: ASTM E1926 IRI per 100 m segment of the band-limited profiles\n";
  o << "# null_*: the null baseline, an independent road of the test road's class and length "
       "(seed null_seed) scored as if it were the estimate\n";
  o << "network,vehicle,combination,train_roads,train_classes,test_road,test_class,wheel,"
       "time_correlation,psd_log_correlation,psd_linear_correlation,rms_error_m,"
       "relative_rms_error,true_class,true_gd_n0_m3,estimated_class,estimated_gd_n0_m3,"
       "psd_level_error_mean_db,psd_level_error_max_db,iri_true_m_per_km,"
       "iri_estimated_m_per_km,iri_mean_abs_error_pct,null_time_correlation,"
       "null_psd_log_correlation,null_psd_linear_correlation,null_psd_level_error_mean_db,"
       "null_seed,paper_time_correlation,paper_psd_correlation\n";
}

// One row of table3.csv: a wheel's (or the wheel mean's) scores and those of
// the null baseline, with the true and estimated class letters.
void WriteTable3CsvRow(std::ostream& o, const CombinationResult& c, const std::string& wheel,
                       const score::WheelScore& w, const score::WheelScore& n,
                       const std::string& tcl, const std::string& ecl) {
  o << c.network << "," << c.vehicle << "," << c.combination.id << ","
    << Join(c.combination.train_roads, "+") << "," << c.train_classes << ","
    << c.combination.test_road << "," << c.test_class << "," << wheel << ","
    << FormatCell(w.time_correlation) << "," << FormatCell(w.psd_log_correlation) << ","
    << FormatCell(w.psd_linear_correlation) << "," << FormatCell(w.rms_error_m) << ","
    << FormatCell(w.relative_rms_error) << "," << tcl << "," << FormatCell(w.truth_fit.gd_n0_m3)
    << "," << ecl << "," << FormatCell(w.estimate_fit.gd_n0_m3) << ","
    << FormatCell(w.psd_level_error_mean_db) << "," << FormatCell(w.psd_level_error_max_db) << ","
    << FormatCell(w.iri_true_m_per_km) << "," << FormatCell(w.iri_estimate_m_per_km) << ","
    << FormatCell(w.iri_mean_abs_error_pct) << "," << FormatCell(n.time_correlation) << ","
    << FormatCell(n.psd_log_correlation) << "," << FormatCell(n.psd_linear_correlation) << ","
    << FormatCell(n.psd_level_error_mean_db) << "," << c.null_seed << ","
    << FormatCell(c.combination.paper_time_correlation) << ","
    << FormatCell(c.combination.paper_psd_correlation) << "\n";
}

// The wheel-mean row: means of every score; no class letters of its own.
score::WheelScore MeanOf(const score::WheelScores& s) {
  score::WheelScore m;
  const double k = 1.0 / std::max<size_t>(1, s.wheels.size());
  for (const auto& w : s.wheels) {
    m.rms_error_m += k * w.rms_error_m;
    m.relative_rms_error += k * w.relative_rms_error;
    m.truth_fit.gd_n0_m3 += k * w.truth_fit.gd_n0_m3;
    m.estimate_fit.gd_n0_m3 += k * w.estimate_fit.gd_n0_m3;
  }
  m.time_correlation = s.mean_time_correlation;
  m.psd_log_correlation = s.mean_psd_log_correlation;
  m.psd_linear_correlation = s.mean_psd_linear_correlation;
  m.psd_level_error_mean_db = s.mean_psd_level_error_mean_db;
  m.psd_level_error_max_db = s.mean_psd_level_error_max_db;
  m.iri_true_m_per_km = s.mean_iri_true_m_per_km;
  m.iri_estimate_m_per_km = s.mean_iri_estimate_m_per_km;
  m.iri_mean_abs_error_pct = s.mean_iri_mean_abs_error_pct;
  return m;
}

}  // namespace

std::string Table3Csv(const StudyResult& r) {
  std::ostringstream o;
  WriteTable3CsvHeader(o);
  for (const CombinationResult* cp : AllRows(r)) {
    const CombinationResult& c = *cp;
    for (size_t k = 0; k < c.wheels.size(); ++k) {
      const score::WheelScore& w = c.wheels[k];
      WriteTable3CsvRow(o, c, w.wheel, w, c.null_baseline.wheels.at(k),
                        std::string(1, w.truth_fit.road_class),
                        std::string(1, w.estimate_fit.road_class));
    }
    WriteTable3CsvRow(o, c, "mean", MeanOf(c.scores), MeanOf(c.null_baseline), "", "");
  }
  return o.str();
}

namespace {

// The training summary's record (train/summary_json.h) in part: no
// history and no times (table3.json is the same bytes on every run).
nlohmann::json TrainingJson(const train::TrainSummary& t) {
  nlohmann::json j =
      train::SummaryToJson(t, {"termination", "epochs", "best_epoch", "final_train_error",
                               "best_validation_error", "message"});
  j["summary"] = BriefWithoutTime(t);
  return j;
}

// One Table 3 row set of table3.json.
nlohmann::json CombinationJson(const CombinationResult& c) {
  nlohmann::json jc;
  jc["network"] = c.network;
  jc["vehicle"] = c.vehicle;
  jc["combination"] = c.combination.id;
  jc["train_roads"] = c.combination.train_roads;
  jc["train_classes"] = c.train_classes;
  jc["test_road"] = c.combination.test_road;
  jc["test_class"] = c.test_class;
  jc["algorithm"] = c.algorithm;
  jc["paper"] = {{"time_correlation", c.combination.paper_time_correlation},
                 {"psd_correlation", c.combination.paper_psd_correlation}};
  jc["mean"] = score::MeansToJson(c.scores);
  for (const auto& w : c.wheels) jc["wheels"][w.wheel] = score::ToJson(w);
  jc["null_baseline"]["seed"] = c.null_seed;
  jc["null_baseline"]["mean"] = score::MeansToJson(c.null_baseline);
  for (const auto& w : c.null_baseline.wheels)
    jc["null_baseline"]["wheels"][w.wheel] = score::ToJson(w);
  jc["training"] = TrainingJson(c.training);
  if (c.closed_loop_training.epochs > 0)
    jc["training"]["closed_loop"] = TrainingJson(c.closed_loop_training);
  return jc;
}

nlohmann::json ComparisonJson(const ComparisonRow& row) {
  return {{"label", row.label},
          {"algorithm", row.algorithm},
          {"input_delays", row.input_delays},
          {"feedback_delays", row.feedback_delays},
          {"open_loop_mean_time_correlation", row.open_loop_mean_time_correlation},
          {"combination", row.combination},
          {"mean_time_correlation", row.mean_time_correlation},
          {"left_front_time_correlation", row.left_front_time_correlation},
          {"mean_psd_log_correlation", row.mean_psd_log_correlation},
          {"epochs", row.training.epochs},
          {"termination", train::TerminationName(row.training.termination)}};
}

}  // namespace

void WriteTable3(const StudyResult& r, const std::string& out_dir) {
  io::WriteFileAtomic(out_dir + "/table3.csv", Table3Csv(r));
  nlohmann::json j;
  j["format"] = "roadprof.table3";
  j["format_version"] = 2;
  j["study"] = r.study.name;
  j["note"] =
      "Closed-loop estimates from accelerations alone on test roads the networks never saw. "
      "network: default = roadprof's NARX, paper_narx = the paper's NARX (inputs 0:2, feedback "
      "1:2) trained open loop then closed loop. psd_log_correlation: Pearson of log10 PSDs over "
      "the band; psd_linear_correlation: of linear PSDs; psd_level_error_*_db: |10 "
      "log10(G_est/G_true)| over third-octave bands; iri_*: IRI per 100 m segment of the "
      "band-limited profiles. null_baseline: an independent road of the test road's class and "
      "length scored as if it were the estimate. Wall-clock times are in timings.json.";
  j["band_cycle_per_m"] = {r.study.roads.front().synthesis.n_min_cpm,
                           r.study.roads.front().synthesis.n_max_cpm};
  for (const auto& c : r.combinations) j["combinations"].push_back(CombinationJson(c));
  for (const auto& c : r.paper_network) j["paper_network"].push_back(CombinationJson(c));
  for (const auto& c : r.kalman) {
    j["kalman"].push_back(CombinationJson(c));
    j["kalman"].back()["mean_nis"] = c.kalman_mean_nis;
  }
  for (const auto& c : r.sensitivity) j["sensitivity"].push_back(CombinationJson(c));
  if (!r.sensitivity_note.empty()) j["sensitivity_note"] = r.sensitivity_note;
  for (const auto& row : r.comparison) j["trainer_comparison"].push_back(ComparisonJson(row));
  io::WriteJsonFile(out_dir + "/table3.json", j);
}

void WriteTimings(const StudyResult& r, const std::string& out_dir) {
  nlohmann::json j;
  j["format"] = "roadprof.timings";
  j["format_version"] = 1;
  j["note"] = "Wall-clock seconds of this run (the only file that differs between two runs)";
  j["roads_s"] = r.roads_time_s;
  j["simulate_s"] = r.simulate_time_s;
  j["total_before_figures_s"] = r.total_time_s;
  for (const CombinationResult* c : AllRows(r))
    j["networks"].push_back({{"network", c->network},
                             {"vehicle", c->vehicle},
                             {"combination", c->combination.id},
                             {"train_s", c->train_time_s},
                             {"estimate_s", c->estimate_time_s}});
  for (const auto& row : r.comparison)
    j["trainer_comparison"].push_back({{"label", row.label}, {"train_s", row.training.time_s}});
  io::WriteJsonFile(out_dir + "/timings.json", j);
}

}  // namespace roadprof::study

namespace roadprof::study {
namespace {

std::string F(double v, int digits = 3) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Classes(const CombinationResult& c, bool estimate) {
  std::string s;
  for (const auto& w : c.wheels) {
    const char k = estimate ? w.estimate_fit.road_class : w.truth_fit.road_class;
    if (s.find(k) == std::string::npos) s += (s.empty() ? "" : "/") + std::string(1, k);
  }
  return s;
}

double MeanRelativeRmsError(const CombinationResult& c) {
  double rel = 0;
  for (const auto& w : c.wheels) rel += w.relative_rms_error / c.wheels.size();
  return rel;
}

// A Table 3 row of report.md up to its relative RMS error: "| id | ... | rel |".
std::string Table3Cells(const CombinationResult& c) {
  std::ostringstream o;
  o << "| " << c.combination.id << " | " << c.train_classes << " | " << c.test_class << " | "
    << F(c.combination.paper_time_correlation, 2) << " | **" << F(c.mean_time_correlation)
    << "** | " << F(c.wheels[0].time_correlation) << " | "
    << F(c.combination.paper_psd_correlation, 2) << " | " << F(c.mean_psd_log_correlation) << " | "
    << F(c.mean_psd_linear_correlation) << " | " << Classes(c, false) << " | " << Classes(c, true)
    << " | " << F(MeanRelativeRmsError(c)) << " |";
  return o.str();
}

// The title and what every score below is.
void WriteIntro(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  o << "# roadprof reproduce — study '" << s.name << "'\n\n";
  o << "Yousefzadeh, Azadi and Soltani, *Road profile estimation using neural network "
       "algorithm*, J. Mech. Sci. Technol. 24(3), 2010, rebuilt with roadprof's own road, "
       "vehicle and network. Every score below is **closed loop on a test road the network "
       "never saw, from the seven accelerations alone**: the network's own past estimates are "
       "fed back, never the true profile.\n\n";
}

// The set-up table: each road and what the vehicle met on it.
void WriteRoadsTable(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  o << "## Set-up\n\n";
  o << "| road | ISO class | length (m) | band (cycle/m) | seed | role | RMS height (mm) | "
       "tyres airborne | max wheel acc. (m/s²) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < s.roads.size(); ++i) {
    const auto& road = s.roads[i].synthesis;
    o << "| " << s.roads[i].name << " | "
      << (road.gd_n0_m3 > 0 ? "Gd(n0) " + FormatNumber(road.gd_n0_m3)
                            : road::IsoClassText(road.road_class))
      << " | " << FormatNumber(road.length_m) << " | " << FormatNumber(road.n_min_cpm) << "–"
      << FormatNumber(road.n_max_cpm) << " | " << road.seed << " | " << s.roads[i].role << " | ";
    if (i < r.roads.size())
      o << F(1e3 * r.roads[i].rms_left_m, 1) << " / " << F(1e3 * r.roads[i].rms_right_m, 1) << " | "
        << F(100 * r.roads[i].airborne_fraction, 1) << " % | "
        << F(r.roads[i].max_wheel_acc_m_per_s2, 0);
    else
      o << " | | ";
    o << " |\n";
  }
}

// The set-up notes: vehicle, transient, networks, scores.
void WriteSetupNotes(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  o << "\n- Vehicle: " << r.vehicle_description << "; " << FormatNumber(s.speed_m_per_s)
    << " m/s; accelerations sampled at " << FormatNumber(s.rate_hz) << " Hz (one sample every "
    << FormatNumber(s.speed_m_per_s / s.rate_hz)
    << " m); rear tracks = front tracks delayed by the "
       "wheelbase; sensor noise "
    << (s.noise_rms_m_per_s2 > 0 ? FormatNumber(s.noise_rms_m_per_s2) + " m/s² RMS"
                                 : std::string("off"))
    << ".\n";
  o << "- Start-up transient dropped: the first " << FormatNumber(s.skip_m)
    << " m of every run, in training and in scoring.\n";
  o << "- Network: NARX, hidden layers ";
  for (size_t i = 0; i < s.network.hidden.size(); ++i) o << (i ? "-" : "") << s.network.hidden[i];
  o << " tanh, linear output; input delays " << nn::DelaysText(s.network.input_delays)
    << ", feedback delays " << nn::DelaysText(s.network.feedback_delays)
    << "; trained open loop (series-parallel) by " << train::TrainerName(s.network.algorithm)
    << ", at most " << s.network.epochs << " epochs, early stop after " << s.network.max_fail
    << " validation rises (contiguous 70/15/15 blocks per run), " << s.network.restarts
    << " restart(s), seed " << s.network.seed << ".\n";
  if (s.paper_network_rows) {
    const NetworkSpec& p = s.paper_network;
    o << "- The paper's network (rows *paper NARX*): hidden layers ";
    for (size_t i = 0; i < p.hidden.size(); ++i) o << (i ? "-" : "") << p.hidden[i];
    o << " tanh, input delays " << nn::DelaysText(p.input_delays) << ", feedback delays "
      << nn::DelaysText(p.feedback_delays) << ", " << train::TrainerName(p.algorithm)
      << "; trained as MATLAB users train it: open loop (at most " << p.epochs << " epochs, "
      << p.restarts << " restart(s), seed " << p.seed
      << "), then the loop closed and retrained with dynamic derivatives for "
      << p.closed_loop_epochs << " epochs (closed-loop runs of "
      << FormatNumber(p.closed_loop_window_s) << " s windows).\n";
  }
  o << "- Scores per wheel after the transient: Pearson correlation of estimated and true "
       "profile (the paper's Eq. 6 without its typo); Pearson correlation of their Welch PSDs "
       "over the band, of log10 PSD (*log*) and of linear PSD (*lin*); ISO 8608 class from "
       "Gd(n0) fitted with w = 2 over the band; the PSD level error and IRI error and the null "
       "baseline (section *How honest is the PSD score?*).\n\n";
}

// Table 3 of the default network against the paper's, with a verdict per
// combination.
void WriteTable3Section(std::ostream& o, const StudyResult& r) {
  o << "## Table 3, paper and roadprof\n\n";
  o << "| comb. | train | test | paper r | roadprof r (mean of 4) | r left front | paper PSD r | "
       "PSD r log | PSD r lin | true class | est. class | rel. RMS error |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int beats = 0;
  std::string verdicts;
  for (const auto& c : r.combinations) {
    o << Table3Cells(c) << "\n";
    const bool time_ok = c.mean_time_correlation >= c.combination.paper_time_correlation &&
                         c.wheels[0].time_correlation >= c.combination.paper_time_correlation;
    const bool psd_ok = std::max(c.mean_psd_log_correlation, c.mean_psd_linear_correlation) >=
                        c.combination.paper_psd_correlation;
    const bool class_ok = Classes(c, false) == Classes(c, true);
    beats += time_ok && psd_ok;
    const double paper = c.combination.paper_time_correlation;
    verdicts += "- Combination " + std::to_string(c.combination.id) + ": time-domain r " +
                F(c.mean_time_correlation) + " (mean of 4 wheels)" +
                (c.mean_time_correlation >= paper ? "" : " **below**") + ", " +
                F(c.wheels[0].time_correlation) + " (left front)" +
                (c.wheels[0].time_correlation >= paper ? "" : " **below**") + ": " +
                (time_ok ? "meets or beats" : "**misses**") + " the paper's " + F(paper, 2) +
                "; PSD r " + F(c.mean_psd_log_correlation) + " (log) / " +
                F(c.mean_psd_linear_correlation) + " (linear)" +
                (psd_ok ? " meets or beats" : " **misses**") + " its " +
                F(c.combination.paper_psd_correlation, 2) + "; ISO class " +
                (class_ok ? "recovered (" + Classes(c, true) + ")"
                          : "**not** recovered (true " + Classes(c, false) + ", estimated " +
                                Classes(c, true) + ")") +
                ".\n";
  }
  o << "\n"
    << beats << " of " << r.combinations.size()
    << " combinations meet or beat the paper in both the time and the PSD correlation.\n\n"
    << verdicts << "\n";
}

// Table 3 of the paper's network, trained the MATLAB way.
void WritePaperNetworkTable(std::ostream& o, const StudyResult& r) {
  if (r.paper_network.empty()) return;
  o << "## Table 3, the paper's network (open loop, then closed loop)\n\n";
  o << "The paper's NARX (inputs 0:2, feedback 1:2) trained as MATLAB users do: open loop, "
       "then closed loop with dynamic derivatives; scored in closed loop like the rows "
       "above.\n\n";
  o << "| comb. | train | test | paper r | r (mean of 4) | r left front | paper PSD r | PSD r "
       "log | "
       "PSD r lin | true class | est. class | rel. RMS error | roadprof default r |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < r.paper_network.size(); ++i) {
    const auto& c = r.paper_network[i];
    o << Table3Cells(c) << " "
      << (i < r.combinations.size() ? F(r.combinations[i].mean_time_correlation) : "–") << " |\n";
  }
  int beats = 0;
  for (const auto& c : r.paper_network)
    beats += c.mean_time_correlation >= c.combination.paper_time_correlation;
  o << "\nIn closed loop the paper's network meets the paper's time-domain r in " << beats << " of "
    << r.paper_network.size() << " combinations.\n\n";
}

// Table 3 of the Kalman smoother.
void WriteKalmanTable(std::ostream& o, const StudyResult& r) {
  if (r.kalman.empty()) return;
  o << "## Table 3, the Kalman smoother (no training)\n\n";
  o << "The model-based alternative to a network: a Kalman filter and a Rauch-Tung-Striebel "
       "smoother on the vehicle's linearised ride model, the road under each wheel an ISO 8608 "
       "shaping filter in distance (`roadprof estimate --method kalman`). Nothing is trained; "
       "its road prior is the training roads' roughness, never the test road's. Where tyres "
       "leave the road the linear model is wrong (the mean NIS, 7 for a consistent filter, "
       "says how wrong): the estimate there is the linear model's best fit.\n\n";
  o << "| comb. | train | test | r (mean of 4) | r left front | PSD r log | PSD r lin | true "
       "class | est. class | rel. RMS error | mean NIS | roadprof default r |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int wins = 0;
  for (size_t i = 0; i < r.kalman.size(); ++i) {
    const auto& c = r.kalman[i];
    const double rel = MeanRelativeRmsError(c);
    const bool have = i < r.combinations.size();
    wins += have && c.mean_time_correlation > r.combinations[i].mean_time_correlation;
    o << "| " << c.combination.id << " | " << c.train_classes << " | " << c.test_class << " | **"
      << F(c.mean_time_correlation) << "** | " << F(c.wheels[0].time_correlation) << " | "
      << F(c.mean_psd_log_correlation) << " | " << F(c.mean_psd_linear_correlation) << " | "
      << Classes(c, false) << " | " << Classes(c, true) << " | " << F(rel) << " | "
      << F(c.kalman_mean_nis, 1) << " | "
      << (have ? F(r.combinations[i].mean_time_correlation) : "–") << " |\n";
  }
  o << "\nThe smoother beats the default network's time-domain r in " << wins << " of "
    << r.kalman.size()
    << " combinations. The network was trained at this speed on this vehicle's own "
       "accelerations; the smoother knows only the vehicle's parameters, so it holds at other "
       "speeds too (docs/kalman.md).\n\n";
}

// The rows the null baseline is shown for: every network's Table 3 rows
// but the sensitivity row.
std::vector<const CombinationResult*> NullBaselineRows(const StudyResult& r) {
  std::vector<const CombinationResult*> rows;
  for (const auto& c : r.combinations) rows.push_back(&c);
  for (const auto& c : r.paper_network) rows.push_back(&c);
  for (const auto& c : r.kalman) rows.push_back(&c);
  return rows;
}

// The null baseline's table: estimate and guess side by side.
void WriteNullBaselineTable(std::ostream& o, const std::vector<const CombinationResult*>& rows) {
  o << "## How honest is the PSD score? The null baseline\n\n";
  o << "The *null baseline* of a test road is an independent road of the same ISO class and "
       "length (synthesised with another seed, used nowhere else; `roads/null_baseline/`), "
       "scored against the test road exactly as an estimate is: a guess that knows the class "
       "and nothing else. The *PSD level error* is |10 log10(G_est/G_true)| over the "
       "third-octave bands inside the band (mean / max, dB). Means of the four wheels:\n\n";
  o << "| network | comb. | test | r | null r | PSD r log | null | PSD r lin | null | PSD level "
       "error dB (mean / max) | null | IRI true → est. (m/km) | IRI error | null IRI error |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CombinationResult* cp : rows) {
    const CombinationResult& c = *cp;
    const score::WheelScores& e = c.scores;
    const score::WheelScores& n = c.null_baseline;
    o << "| "
      << (c.network == "default"  ? "default"
          : c.network == "kalman" ? "Kalman"
                                  : "paper NARX")
      << " | " << c.combination.id << " | " << c.test_class << " | " << F(e.mean_time_correlation)
      << " | " << F(n.mean_time_correlation) << " | " << F(e.mean_psd_log_correlation) << " | "
      << F(n.mean_psd_log_correlation) << " | " << F(e.mean_psd_linear_correlation) << " | "
      << F(n.mean_psd_linear_correlation) << " | " << F(e.mean_psd_level_error_mean_db, 1) << " / "
      << F(e.mean_psd_level_error_max_db, 1) << " | " << F(n.mean_psd_level_error_mean_db, 1)
      << " / " << F(n.mean_psd_level_error_max_db, 1) << " | " << F(e.mean_iri_true_m_per_km, 2)
      << " → " << F(e.mean_iri_estimate_m_per_km, 2) << " | " << F(e.mean_iri_mean_abs_error_pct, 0)
      << " % | " << F(n.mean_iri_mean_abs_error_pct, 0) << " % |\n";
  }
}

// What the null baseline's rows show, in numbers: the ranges of its PSD r
// and how often the guess scores as well as the estimate.
struct NullBaselineSummary {
  double null_log_min = 1, null_log_max = -1, null_lin_min = 1, null_lin_max = -1;
  double null_r_max = 0, est_log_min = 1, est_log_max = -1;
  int n_rows = 0, null_psd = 0, null_level = 0, null_iri = 0, null_beats_paper = 0;
  double est_r_min = 1;
};

NullBaselineSummary SummarizeNullBaseline(const StudyResult& r,
                                          const std::vector<const CombinationResult*>& rows) {
  NullBaselineSummary x;
  for (const CombinationResult* cp : rows) {
    const CombinationResult& c = *cp;
    const score::WheelScores& e = c.scores;
    const score::WheelScores& n = c.null_baseline;
    x.null_log_min = std::min(x.null_log_min, n.mean_psd_log_correlation);
    x.null_log_max = std::max(x.null_log_max, n.mean_psd_log_correlation);
    x.null_lin_min = std::min(x.null_lin_min, n.mean_psd_linear_correlation);
    x.null_lin_max = std::max(x.null_lin_max, n.mean_psd_linear_correlation);
    x.null_r_max = std::max(x.null_r_max, std::abs(n.mean_time_correlation));
    if (c.network == "default") {
      x.est_log_min = std::min(x.est_log_min, e.mean_psd_log_correlation);
      x.est_log_max = std::max(x.est_log_max, e.mean_psd_log_correlation);
    }
  }
  // How often the guess does as well as the estimate, score by score.
  for (const auto* cp : rows) {
    const score::WheelScores& e = cp->scores;
    const score::WheelScores& n = cp->null_baseline;
    ++x.n_rows;
    x.null_psd += std::max(n.mean_psd_log_correlation, n.mean_psd_linear_correlation) >=
                  std::max(e.mean_psd_log_correlation, e.mean_psd_linear_correlation);
    x.null_level += n.mean_psd_level_error_mean_db <= e.mean_psd_level_error_mean_db;
    x.null_iri += n.mean_iri_mean_abs_error_pct <= e.mean_iri_mean_abs_error_pct;
    x.est_r_min = std::min(x.est_r_min, e.mean_time_correlation);
  }
  for (const auto& c : r.combinations)
    x.null_beats_paper += std::max(c.null_baseline.mean_psd_log_correlation,
                                   c.null_baseline.mean_psd_linear_correlation) >=
                          c.combination.paper_psd_correlation;
  return x;
}

// What the null baseline shows: the PSD scores reward knowing the class.
void WriteNullBaselineFindings(std::ostream& o, const StudyResult& r,
                               const NullBaselineSummary& x) {
  o << "\n- **What the null baseline shows.** A road that is not the test road, only of its "
       "class, scores PSD r "
    << F(x.null_log_min) << "–" << F(x.null_log_max) << " (log) and " << F(x.null_lin_min) << "–"
    << F(x.null_lin_max) << " (linear), against the estimates' " << F(x.est_log_min) << "–"
    << F(x.est_log_max) << " (log, default network), and meets the "
    << "paper's PSD r in " << x.null_beats_paper << " of " << r.combinations.size()
    << " combinations. Of the " << x.n_rows << " rows above, the guess scores a PSD r as high as "
    << "the estimate's in " << x.null_psd << ", a PSD level error as low in " << x.null_level
    << " and an IRI error as low in " << x.null_iri
    << ". The PSD correlation measures the spectrum's shape, which every road of a class "
       "shares (and is blind to its level: the truth at half amplitude scores 1.000); the "
       "level error and the segment IRI measure the level, which the class fixes too. All "
       "three reward knowing the road's class, not the road. Only the time-domain r tells an "
       "estimate from a guess: null |r| ≤ "
    << F(x.null_r_max, 2) << ", estimates r ≥ " << F(x.est_r_min, 2)
    << ". The paper's PSD r is kept because it is the paper's metric; read it beside the null "
       "column.\n";
}

// Why the study's IRI is that of the band-limited profile.
void WriteBandLimitedIri(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  const double lo = s.roads.front().synthesis.n_min_cpm, hi = s.roads.front().synthesis.n_max_cpm;
  o << "- **IRI** (ASTM E1926, per 100 m segment, mean absolute error in % of the true "
       "segment IRI) is computed on the profiles in the study band, "
    << FormatNumber(lo) << "–" << FormatNumber(hi) << " cycle/m (wavelengths "
    << FormatNumber(1 / hi) << "–" << FormatNumber(1 / lo)
    << " m). The golden car responds to wavelengths of about 1.2–30 m, most near 2.4 and 15 m, "
       "so this IRI is that of the band-limited profile, not the road's: it omits the long "
       "waves above "
    << FormatNumber(1 / lo) << " m and the short ones below " << FormatNumber(1 / hi)
    << " m, and is comparable only between profiles limited to the same band.\n\n";
}

// The null baseline section: an independent road of the test road's class
// scored as if it were the estimate, and the scores it does not fool.
void WriteNullBaseline(std::ostream& o, const StudyResult& r) {
  const std::vector<const CombinationResult*> rows = NullBaselineRows(r);
  WriteNullBaselineTable(o, rows);
  WriteNullBaselineFindings(o, r, SummarizeNullBaseline(r, rows));
  WriteBandLimitedIri(o, r);
}

// The vehicle model's sensitivity: the other reading of the rear spring and
// dampers.
void WriteSensitivity(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  if (s.sensitivity_vehicle_file.empty()) return;
  o << "## Sensitivity to the vehicle model\n\n";
  if (r.sensitivity.empty()) {
    o << "The sensitivity row was " << r.sensitivity_note << ".\n\n";
  } else {
    const CombinationResult& c = r.sensitivity.front();
    const CombinationResult* base = nullptr;
    for (const auto& b : r.combinations)
      if (b.combination.id == c.combination.id) base = &b;
    o << "Combination " << c.combination.id << " again, its training and test runs simulated "
      << "with `" << s.sensitivity_vehicle_file
      << "` (the other reading of the jeep's rear spring and dampers) instead of "
      << r.vehicle_description << ", trained and scored the same way (default network):\n\n";
    o << "| vehicle | r (mean of 4) | r left front | PSD r log | PSD r lin | PSD level error dB "
         "(mean) | est. class | IRI error | tyres airborne (test road) |\n";
    o << "|---|---|---|---|---|---|---|---|---|\n";
    auto line = [&](const CombinationResult& x, const std::string& name, double air) {
      o << "| " << name << " | " << F(x.mean_time_correlation) << " | "
        << F(x.wheels[0].time_correlation) << " | " << F(x.mean_psd_log_correlation) << " | "
        << F(x.mean_psd_linear_correlation) << " | " << F(x.scores.mean_psd_level_error_mean_db, 1)
        << " | " << Classes(x, true) << " | " << F(x.scores.mean_iri_mean_abs_error_pct, 0)
        << " % | " << F(100 * air, 1) << " % |\n";
    };
    auto airborne = [&](const std::vector<RoadRunSummary>& v) {
      for (const auto& rs : v)
        if (rs.name == c.combination.test_road) return rs.airborne_fraction;
      return std::nan("");
    };
    if (base != nullptr) line(*base, base->vehicle + " (the study's)", airborne(r.roads));
    line(c, c.vehicle, airborne(r.sensitivity_roads));
    if (base != nullptr)
      o << "\nThe other reading changes the closed-loop r of combination " << c.combination.id
        << " by " << (c.mean_time_correlation >= base->mean_time_correlation ? "+" : "")
        << F(c.mean_time_correlation - base->mean_time_correlation) << ": the study's conclusions "
        << (std::abs(c.mean_time_correlation - base->mean_time_correlation) < 0.05
                ? "do not hinge on the reading"
                : "depend on the reading; compare both")
        << ".\n\n";
  }
}

// Where roadprof misses: the wheels leave the road.
void WriteAirborneMiss(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  double e_air = 0, f_air = 0;
  int ne = 0, nf = 0;
  for (size_t i = 0; i < s.roads.size() && i < r.roads.size(); ++i) {
    if (s.roads[i].synthesis.road_class == 'E') e_air += r.roads[i].airborne_fraction, ++ne;
    if (s.roads[i].synthesis.road_class == 'F') f_air += r.roads[i].airborne_fraction, ++nf;
  }
  // Mean closed-loop r of the combinations testing on E and on F roads.
  double re = 0, rf = 0;
  int ce = 0, cf = 0;
  for (const auto& c : r.combinations) {
    if (c.test_class == "E") re += c.mean_time_correlation, ++ce;
    if (c.test_class == "F") rf += c.mean_time_correlation, ++cf;
  }
  if (ne + nf > 0) {
    o << "- **The wheels leave the road.** At " << FormatNumber(s.speed_m_per_s)
      << " m/s on these roads the jeep's tyres are off the ground "
      << (ne ? F(100 * e_air / ne, 0) + " % of the time on the E roads" : std::string())
      << (ne && nf ? " and " : "")
      << (nf ? F(100 * f_air / nf, 0) + " % on the F roads" : std::string())
      << " (set-up table). An airborne wheel's acceleration says nothing about the road under "
         "it, so part of every profile is unobservable from the accelerations.";
    if (ce && cf)
      o << " The test roads of class F score r = " << F(rf / cf) << " on average, those of "
        << "class E r = " << F(re / ce)
        << (rf / cf < re / ce ? " (the paper, too, scored F lower)" : "") << ".";
    o << "\n";
  }
}

// Where roadprof misses: closed loop against the paper's open-loop score.
void WriteClosedLoopMiss(std::ostream& o, const StudyResult& r) {
  for (const auto& row : r.comparison) {
    if (row.open_loop_mean_time_correlation < -0.5) continue;
    double paper = -1;
    for (const auto& c : r.combinations)
      if (c.combination.id == row.combination) paper = c.combination.paper_time_correlation;
    const CombinationResult* retrained = nullptr;
    for (const auto& c : r.paper_network)
      if (c.combination.id == row.combination) retrained = &c;
    o << "- **Closed loop is the honest test, and the hard one.** The paper's own network, "
         "trained open loop only, scores r = "
      << F(row.open_loop_mean_time_correlation)
      << " in open loop (true past profiles fed back) but r = " << F(row.mean_time_correlation)
      << " in closed loop on the same test road (combination " << row.combination
      << ", paper: " << F(paper, 2) << ")";
    if (retrained != nullptr)
      o << "; retrained in closed loop, as MATLAB users do, it scores r = "
        << F(retrained->mean_time_correlation) << " (its Table 3 rows above)";
    o << ". roadprof's headline numbers are all closed loop, with a network whose input "
         "window replaces the feedback.\n";
  }
}

// Where roadprof misses: the PSD correlation; and the ISO class recovered.
void WritePsdMiss(std::ostream& o, const StudyResult& r) {
  // PSD misses, with the run's numbers.
  std::string psd_misses;
  int classes_ok = 0;
  for (const auto& c : r.combinations) {
    const double best = std::max(c.mean_psd_log_correlation, c.mean_psd_linear_correlation);
    if (best < c.combination.paper_psd_correlation)
      psd_misses += (psd_misses.empty() ? "" : ", ") + std::to_string(c.combination.id) + " (" +
                    F(best) + " against " + F(c.combination.paper_psd_correlation, 2) + ")";
    classes_ok += Classes(c, false) == Classes(c, true);
  }
  o << "- **PSD correlation.** The paper does not say over which band, with which spectral "
       "estimate, or whether of log or linear PSD it correlated; roadprof gives both over the "
       "road's band, from Welch estimates of the scored record. ";
  if (psd_misses.empty())
    o << "Every combination meets the paper's PSD correlation.";
  else
    o << "It misses the paper's in combination(s) " << psd_misses
      << ": the estimated PSD follows the true one inside the band (figures) but departs from "
         "it near the band's ends, where the road has least power relative to the error.";
  o << " The ISO class is recovered in " << classes_ok << " of " << r.combinations.size()
    << " combinations.\n";
}

// What saw the test roads (only their accelerations).
void WriteWhatSawTheTestRoads(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.study;
  o << "- **What saw the test roads.** The weights and the early stop see only the training "
       "roads (their validation blocks stop training); the test roads enter only through their "
       "accelerations, in closed loop.";
  if (nn::DelaysText(s.network.input_delays) == "-20:2:20" && s.network.feedback_delays.empty())
    o << " roadprof's default input window (-20:2:20, no feedback) was chosen during "
         "development on the default study's roads; `data/studies/paper_new_seeds.toml` reruns "
         "the study on four new roads to show the choice holds (README).";
  o << "\n\n";
}

// Why, from this run's own numbers.
void WriteMisses(std::ostream& o, const StudyResult& r) {
  o << "### Where roadprof misses, and why\n\n";
  WriteAirborneMiss(o, r);
  WriteClosedLoopMiss(o, r);
  WritePsdMiss(o, r);
  WriteWhatSawTheTestRoads(o, r);
}

// The figures of each combination and the training curves.
void WriteFigureSection(std::ostream& o, const StudyResult& r) {
  o << "## Figures\n\n";
  for (const auto& c : r.combinations) {
    const std::string id = std::to_string(c.combination.id);
    o << "### Combination " << id << " (train " << c.train_classes << ", test " << c.test_class
      << ")\n\n";
    o << "![time trace](figures/combination_" << id << "_time.png)\n\n";
    o << "![PSD](figures/combination_" << id << "_psd.png)\n\n";
    o << "Training: " << BriefWithoutTime(c.training) << "\n\n";
  }
  o << "### Training curves\n\n![training curves](figures/training_curves.png)\n\n";
}

// The trainers and the paper's own network on one combination.
void WriteTrainerComparison(std::ostream& o, const StudyResult& r) {
  if (r.comparison.empty()) return;
  o << "## Trainers and the paper's own network (combination " << r.comparison[0].combination
    << ")\n\n";
  o << "The paper tried three trainers and kept Levenberg–Marquardt; roadprof trains "
       "combination "
    << r.comparison[0].combination
    << " with each. The last row is the paper's exact network (inputs 0:2, feedback 1:2), "
       "trained the paper's way (open loop) and scored honestly in closed loop; its open-loop "
       "score, with the *true* past profiles fed back, is shown only as a diagnostic: a "
       "vehicle in use cannot run it.\n\n";
  o << "| network | inputs | feedback | r closed loop (mean of 4) | r left front | PSD r log | "
       "r open loop (diagnostic) | epochs | stop |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r.comparison)
    o << "| " << row.label << " | " << row.input_delays << " | " << row.feedback_delays << " | "
      << F(row.mean_time_correlation) << " | " << F(row.left_front_time_correlation) << " | "
      << F(row.mean_psd_log_correlation) << " | "
      << (row.open_loop_mean_time_correlation >= -0.5 ? F(row.open_loop_mean_time_correlation)
                                                      : std::string("–"))
      << " | " << row.training.epochs << " | " << train::TerminationName(row.training.termination)
      << " |\n";
  o << "\n![trainer comparison](figures/trainer_comparison.png)\n\n";
}

// Where the timings are, and the files of the results folder.
void WriteTimingsAndFiles(std::ostream& o) {
  o << "## Timings\n\nWall-clock times are in `timings.json`, kept out of this report and "
       "of table3.csv / table3.json so that two runs of one study give identical files.\n\n";
  o << "## Files\n\n`table3.csv`, `table3.json` (scores), `roads/` (road CSVs), `runs/` "
       "(simulated runs: accelerations and true profiles), `models/` (trained networks, JSON), "
       "`estimates/` (closed-loop estimates; `paper_narx_*` by the paper's network, "
       "`sensitivity_*` with the other vehicle), `figures/` (PNG and SVG), `study.toml` (the study "
       "definition, to rerun with `roadprof reproduce --study study.toml`).\n";
}

}  // namespace

void WriteReport(const StudyResult& r, const std::string& out_dir) {
  std::ostringstream o;
  WriteIntro(o, r);
  WriteRoadsTable(o, r);
  WriteSetupNotes(o, r);
  WriteTable3Section(o, r);
  WritePaperNetworkTable(o, r);
  WriteKalmanTable(o, r);
  WriteNullBaseline(o, r);
  WriteSensitivity(o, r);
  WriteMisses(o, r);
  WriteFigureSection(o, r);
  WriteTrainerComparison(o, r);
  WriteTimingsAndFiles(o);
  io::WriteFileAtomic(out_dir + "/report.md", o.str());
}

}  // namespace roadprof::study
