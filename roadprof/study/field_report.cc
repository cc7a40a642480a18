#include "roadprof/study/field_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/json_file.h"
#include "roadprof/plot/figure.h"
#include "roadprof/vehicle/sensors.h"

namespace roadprof::study {
namespace {

// The field study's targets for a row; empty when the row has none.
struct Target {
  double min_r = NAN;        // in-band r at least
  double max_iri_pct = NAN;  // mean |IRI error| at most
};

Target TargetOf(const FieldRow& row) {
  if (row.group == "speed" || row.group == "speed profile") return {0.90, 10};
  if (row.group == "measured") return {NAN, 10};
  if (row.group == "payload") return {NAN, 15};
  return {};
}

std::string Verdict(const FieldScore& s, const Target& t) {
  if (std::isnan(t.min_r) && std::isnan(t.max_iri_pct)) return "";
  const bool r_ok = std::isnan(t.min_r) || s.in_band_r >= t.min_r;
  const bool iri_ok = std::isnan(t.max_iri_pct) || s.iri_error_pct <= t.max_iri_pct;
  return r_ok && iri_ok ? "met" : "missed";
}

nlohmann::json ScoreJson(const FieldScore& s) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"in_band_r", num(s.in_band_r)},
          {"psd_level_error_db", num(s.psd_level_error_db)},
          {"iri_true_m_per_km", num(s.iri_true_m_per_km)},
          {"iri_estimate_m_per_km", num(s.iri_estimate_m_per_km)},
          {"iri_error_pct", num(s.iri_error_pct)},
          {"segments", s.segments},
          {"class_right_share", num(s.class_right_share)},
          {"true_class", s.true_class},
          {"estimate_class", s.estimate_class}};
}

}  // namespace

std::string FieldTableCsv(const FieldStudyResult& r) {
  std::ostringstream o;
  o << "row,label,group,class,speed_min_m_per_s,speed_max_m_per_s,noise_rms_m_per_s2,"
       "payload_fraction,airborne_fraction,estimator,in_band_r,psd_level_error_db,iri_true_m_per_"
       "km,"
       "iri_estimate_m_per_km,iri_error_pct,class_right_share,estimate_class,target\n";
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const FieldRowResult& x = r.rows[i];
    const Target t = TargetOf(x.row);
    auto line = [&](const char* est, const FieldScore& s, bool with_verdict) {
      o << i + 1 << ",\"" << x.row.label << "\"," << x.row.group << "," << x.row.iso_class << ","
        << FormatCell(x.speed_min_m_per_s, 4) << "," << FormatCell(x.speed_max_m_per_s, 4) << ","
        << FormatCell(x.row.noise_rms_m_per_s2, 4) << "," << FormatCell(x.row.payload_fraction, 4)
        << "," << FormatCell(x.airborne_fraction, 4) << "," << est << ","
        << FormatCell(s.in_band_r, 4) << "," << FormatCell(s.psd_level_error_db, 3) << ","
        << FormatCell(s.iri_true_m_per_km, 4) << "," << FormatCell(s.iri_estimate_m_per_km, 4)
        << "," << FormatCell(s.iri_error_pct, 3) << "," << FormatCell(s.class_right_share, 3) << ","
        << s.estimate_class << "," << (with_verdict ? Verdict(s, t) : "") << "\n";
    };
    line("field_network", x.network, true);
    if (r.study.kalman_rows) line("kalman", x.kalman, true);
    line("null_baseline", x.null_baseline, false);
  }
  return o.str();
}

namespace {

// With [calibration]: what was calibrated and found ("" without).
std::string CalibrationParagraph(const FieldStudyResult& r) {
  if (!r.calibration) return "";
  const CalibrationRunSpec& c = r.study.calibration;
  const calibrate::CalibrationSummary& s = *r.calibration;
  std::ostringstream o;
  o << "Calibration: the vehicle file calibrated (output error, calibrate/calibrate.h) on one "
    << FormatNumber(c.length_m) << " m class " << c.iso_class << " reference road (seed " << c.seed
    << ") driven once by the truth vehicle at " << FormatNumber(c.speed_m_per_s) << " m/s, noise "
    << FormatNumber(c.noise_rms_m_per_s2) << " m/s^2; " << s.BriefReport(/*with_time=*/false)
    << ". Identified (factors of the vehicle file, +- one standard error):";
  for (const auto& p : s.parameters)
    o << " " << p.spec.name << " " << FormatNumber(p.value, 4)
      << (p.identified ? " +- " + FormatNumber(p.sigma, 2) : std::string(" (held)")) << ";";
  o << " the corpus (so the network) and the Kalman smoother use the calibrated vehicle "
       "(calibrated_vehicle.toml, calibration.md).\n\n";
  return o.str();
}

std::string ReportMarkdown(const FieldStudyResult& r) {
  const FieldStudyDefinition& s = r.study;
  std::ostringstream o;
  o << "# Field study: " << s.name << "\n\n"
    << "One field network (field/field_model.h: distance domain, physics features, speed as an "
       "input) trained on "
    << s.corpus.runs << " broadband roads (classes";
  for (const auto& c : s.corpus.classes) o << " " << c;
  o << ", " << FormatNumber(s.corpus.length_m) << " m each, speeds "
    << FormatNumber(r.trained_speed_min, 3) << ".." << FormatNumber(r.trained_speed_max, 3)
    << " m/s, every " << s.corpus.varying_every << "th run changing speed, sensor noise";
  for (double n : s.corpus.noise_rms_m_per_s2) o << " " << FormatNumber(n);
  o << " m/s^2), then tested on roads it never saw, in closed loop from the accelerations and "
       "speed alone. The Kalman smoother (no training; prior = the corpus's mean roughness) runs "
       "on the same runs. Target band "
    << FormatNumber(s.band.band_min_cycle_per_m) << ".."
    << FormatNumber(s.band.band_max_cycle_per_m) << " cycle/m (wavelengths "
    << FormatNumber(1 / s.band.band_max_cycle_per_m) << ".."
    << FormatNumber(1 / s.band.band_min_cycle_per_m) << " m; IRI's 1.3-30 m inside). IRI per "
    << FormatNumber(s.iri_segment_m) << " m segment of the estimate against the true road's IRI; "
    << FormatNumber(s.skip_m) << " m dropped at each end.\n\n"
    << "Training: " << r.train_samples << " grid samples, " << r.training.epochs << " epochs, "
    << r.training.message << (r.healthy ? "" : " -- COLLAPSED") << ".\n\n"
    << CalibrationParagraph(r)
    << "| row | speed m/s | noise | airborne | network r | dB | IRI err % | class ok | Kalman r | "
       "dB | IRI "
       "err % | class ok | null IRI err % | IRI true | target |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& x : r.rows) {
    const Target t = TargetOf(x.row);
    std::string verdict = Verdict(x.network, t);
    if (!verdict.empty() && s.kalman_rows)
      verdict = "network " + verdict + ", Kalman " + Verdict(x.kalman, t);
    o << "| " << x.row.label << " | " << FormatNumber(x.speed_min_m_per_s, 3) << ".."
      << FormatNumber(x.speed_max_m_per_s, 3) << " | " << FormatNumber(x.row.noise_rms_m_per_s2)
      << " | " << FormatNumber(100 * x.airborne_fraction, 2) << " % | "
      << FormatCell(x.network.in_band_r, 3) << " | " << FormatCell(x.network.psd_level_error_db, 2)
      << " | " << FormatCell(x.network.iri_error_pct, 3) << " | "
      << FormatCell(x.network.class_right_share, 2) << " | " << FormatCell(x.kalman.in_band_r, 3)
      << " | " << FormatCell(x.kalman.psd_level_error_db, 2) << " | "
      << FormatCell(x.kalman.iri_error_pct, 3) << " | " << FormatCell(x.kalman.class_right_share, 2)
      << " | " << FormatCell(x.null_baseline.iri_error_pct, 3) << " | "
      << FormatCell(x.network.iri_true_m_per_km, 3) << " | " << verdict << " |\n";
    if (!x.warning.empty()) o << "\n> " << x.row.label << ": " << x.warning << "\n\n";
  }
  // Scored: what the sensors estimate (score::ScoredTracks).
  o << "\nr: in-band correlation, mean of the "
    << (r.estimated.rear_own ? "four wheels"
                             : "front wheels (the sensors do not tell the rear from the front: "
                               "the rear wheels roll over the front's tracks a wheelbase later "
                               "and are not scored twice)")
    << (r.estimated.left_right ? ""
                               : "; r, dB and IRI against the mean of the true left and right "
                                 "tracks, all the sensors can tell")
    << ". dB: PSD level error over third-octave "
       "bands in the target band. IRI err: mean |estimated - true| / true per segment and track. "
       "airborne: share of samples with a tyre off the road (the linear Kalman model and the "
       "network's physics features both assume contact). class ok: share of segments whose ISO "
       "8608 class (fitted in 0.1-1 cycle/m) is right. "
       "null: an independent synthetic road of the truth's fitted class, as if it were the "
       "estimate. Targets: r >= 0.90 and IRI within 10 % on classes B-E at every "
       "speed; the measured profile within 10 %; payload +-15 % (not in training) within 15 %.\n\n"
       "Files: models/field.json (`roadprof estimate --model models/field.json --data "
       "runs/test1.csv --out est.csv --iri-out iri.csv`), runs/ (the test runs, with their "
       "truth), field_table.csv/json, figures/.\n";
  return o.str();
}

// Estimated against true IRI per segment, both estimators; false (nothing
// written) when the study scored no whole segment.
bool WriteIriFigure(const FieldStudyResult& r, const std::string& dir) {
  plot::Figure iri;
  iri.title = "IRI per segment: estimated vs true";
  plot::Axes ax;
  ax.x_label = "true IRI (m/km)";
  ax.y_label = "estimated IRI (m/km)";
  ax.legend = "top left";
  ax.x_scale = ax.y_scale = plot::Scale::kLog;
  std::vector<double> tn, en, tk, ek;
  double top = 0, bottom = 1e300;
  for (const auto& x : r.rows) {
    for (long i = 0; i < x.iri_true.size(); ++i) {
      tn.push_back(x.iri_true(i));
      en.push_back(x.iri_network(i));
      top = std::max({top, x.iri_true(i), x.iri_network(i)});
      bottom = std::min({bottom, x.iri_true(i), x.iri_network(i)});
      if (i < x.iri_kalman.size()) {
        tk.push_back(x.iri_true(i));
        ek.push_back(x.iri_kalman(i));
      }
    }
  }
  auto vec = [](const std::vector<double>& v) { return Eigen::Map<const Vec>(v.data(), v.size()); };
  if (tn.empty()) return false;
  Vec line(2);
  line << 0.8 * bottom, 1.25 * top;
  ax.x_range = ax.y_range = std::make_pair(line(0), line(1));
  ax.Add(line, line, "equal", "lines").color = "#444444";
  for (double f : {1.1, 0.9}) {
    auto& b = ax.Add(line, f * line, f > 1 ? "+-10 %" : "", "lines");
    b.color = "#888888";
    b.dash = 2;
  }
  auto& sn = ax.Add(vec(tn), vec(en), "field network", "points");
  sn.color = "#1f77b4";
  if (!tk.empty()) ax.Add(vec(tk), vec(ek), "Kalman smoother", "points").color = "#d62728";
  iri.panels.push_back(ax);
  plot::SaveFigure(iri, dir + "/figures/field_iri.png");
  plot::SaveFigure(iri, dir + "/figures/field_iri.svg");
  return true;
}

// The left-front profile of a few rows, mid-run.
void WriteProfilesFigure(const FieldStudyResult& r, const std::string& dir) {
  plot::Figure prof;
  prof.title = "Left-front profile in the target band, 60 m mid-run";
  prof.columns = 2;
  prof.height_px = 900;
  for (const auto& x : r.rows) {
    if (x.row.label.rfind("C ", 0) != 0 && x.row.group != "measured") continue;
    if (x.row.group == "noise" || x.row.group == "payload") continue;
    plot::Axes p;
    p.title = plot::Literal(x.row.label);
    p.legend = prof.panels.empty() ? "bottom right" : "off";
    p.x_label = "x (m)";
    p.y_label = "height (mm)";
    const long n = x.x_m.size(), len = std::min<long>(n, static_cast<long>(600)), a = (n - len) / 2;
    p.x_range = std::make_pair(x.x_m(a), x.x_m(a + len - 1));
    p.Add(x.x_m.segment(a, len), 1e3 * x.truth_m.segment(a, len), "true", "lines").color =
        "#000000";
    p.Add(x.x_m.segment(a, len), 1e3 * x.network_m.segment(a, len), "field network", "lines")
        .color = "#1f77b4";
    if (x.kalman_m.size() == n)
      p.Add(x.x_m.segment(a, len), 1e3 * x.kalman_m.segment(a, len), "Kalman", "lines").color =
          "#d62728";
    prof.panels.push_back(p);
  }
  if (!prof.panels.empty()) {
    plot::SaveFigure(prof, dir + "/figures/field_profiles.png");
    plot::SaveFigure(prof, dir + "/figures/field_profiles.svg");
  }
}

void Figures(const FieldStudyResult& r, const std::string& dir) {
  if (WriteIriFigure(r, dir)) WriteProfilesFigure(r, dir);
}

}  // namespace

void WriteFieldResults(const FieldStudyResult& r, const field::FieldModel& model,
                       const std::vector<std::string>& run_names,
                       const std::vector<vehicle::Run>& test_runs, const std::string& dir,
                       bool figures) {
  io::MakeDirectories(dir + "/models");
  io::MakeDirectories(dir + "/runs");
  field::FieldModel m = model;
  m.network.training = nlohmann::json::object();  // times would differ between runs
  field::SaveField(dir + "/models/field.json", m);
  for (size_t i = 0; i < test_runs.size(); ++i) {
    const std::vector<std::string> comments = {"roadprof field study " + r.study.name +
                                               ": test row " + std::to_string(i + 1) + " (" +
                                               r.rows[i].row.label + ")"};
    const std::string path = dir + "/runs/" + run_names[i] + ".csv";
    if (model.sensors)
      vehicle::WriteSensorRunCsv(path, *model.sensors, test_runs[i], comments);
    else
      vehicle::WriteRunCsv(path, test_runs[i], comments);
  }
  io::WriteFileAtomic(dir + "/field_table.csv", FieldTableCsv(r));
  nlohmann::json j = {{"study", r.study.name}, {"rows", nlohmann::json::array()}};
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const FieldRowResult& x = r.rows[i];
    j["rows"].push_back({{"label", x.row.label},
                         {"group", x.row.group},
                         {"run", "runs/" + run_names[i] + ".csv"},
                         {"speed_min_m_per_s", x.speed_min_m_per_s},
                         {"speed_max_m_per_s", x.speed_max_m_per_s},
                         {"noise_rms_m_per_s2", x.row.noise_rms_m_per_s2},
                         {"payload_fraction", x.row.payload_fraction},
                         {"airborne_fraction", x.airborne_fraction},
                         {"field_network", ScoreJson(x.network)},
                         {"kalman", ScoreJson(x.kalman)},
                         {"null_baseline", ScoreJson(x.null_baseline)},
                         {"warning", x.warning}});
  }
  io::WriteJsonFile(dir + "/field_table.json", j);
  io::WriteFileAtomic(dir + "/report.md", ReportMarkdown(r));
  if (r.calibration) {
    const std::vector<std::string> header = {"roadprof field study " + r.study.name +
                                             ": the vehicle file calibrated to the truth vehicle"};
    io::WriteFileAtomic(dir + "/calibrated_vehicle.toml",
                        calibrate::CalibratedVehicleToml(*r.calibration, header, false));
    io::WriteFileAtomic(dir + "/calibration.md",
                        calibrate::CalibrationReportMarkdown(*r.calibration, header, false));
  }
  io::WriteFileAtomic(dir + "/study.toml", FieldStudyToToml(r.study));
  io::WriteJsonFile(dir + "/timings.json", {{"corpus_s", r.corpus_time_s},
                                            {"train_s", r.train_time_s},
                                            {"test_s", r.test_time_s},
                                            {"total_s", r.total_time_s}});
  if (figures) {
    io::MakeDirectories(dir + "/figures");
    Figures(r, dir);
  }
}

}  // namespace roadprof::study
