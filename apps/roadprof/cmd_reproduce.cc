// roadprof reproduce: the paper's study end to end (study/reproduce.h).
#include <cstdio>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/study/definition.h"
#include "roadprof/study/field_study.h"
#include "roadprof/study/reproduce.h"

namespace roadprof::cli {
namespace {

struct ReproduceArgs {
  std::string study_file;
  std::string out = "results";
  bool quick = false;
  bool quiet = false;
  bool no_figures = false;
  bool print_study = false;
  int threads = 0;
};

// A field study (study/field_study.h): one speed-aware model, robustness table.
void RunField(const ReproduceArgs& a) {
  const study::FieldStudyDefinition def = study::ReadFieldStudyToml(a.study_file);
  if (a.print_study) {
    std::fputs(study::FieldStudyToToml(def).c_str(), stdout);
    return;
  }
  study::ReproduceOptions o;
  o.out_dir = a.out;
  o.progress = !a.quiet;
  o.write_figures = !a.no_figures;
  o.threads = a.threads;
  const study::FieldStudyResult r = study::RunFieldStudy(def, o);
  std::printf("%-34s %9s %9s %9s %9s %9s\n", "row", "net_r", "net_iri%", "kal_r", "kal_iri%",
              "null_iri%");
  for (const auto& x : r.rows)
    std::printf("%-34s %9.3f %9.1f %9.3f %9.1f %9.1f\n", x.row.label.c_str(), x.network.in_band_r,
                x.network.iri_error_pct, x.kalman.in_band_r, x.kalman.iri_error_pct,
                x.null_baseline.iri_error_pct);
  std::printf(
      "wrote %s/report.md, field_table.csv, field_table.json, models/field.json%s (%.1f s)\n",
      a.out.c_str(), a.no_figures ? "" : ", figures/", r.total_time_s);
}

void Run(const ReproduceArgs& a) {
  if (!a.study_file.empty() && study::IsFieldStudyFile(a.study_file)) {
    if (a.quick) throw InputError({"", 0, "--quick"}, "cannot be combined with --study");
    return RunField(a);
  }
  if (a.quick && !a.study_file.empty())
    throw InputError({"", 0, "--quick"}, "cannot be combined with --study");
  const study::StudyDefinition def = !a.study_file.empty() ? study::ReadStudyToml(a.study_file)
                                     : a.quick             ? study::QuickStudy()
                                                           : study::PaperStudy();
  if (a.print_study) {
    def.Validate();
    std::fputs(study::StudyToToml(def).c_str(), stdout);
    return;
  }
  study::ReproduceOptions o;
  o.out_dir = a.out;
  o.progress = !a.quiet;
  o.write_figures = !a.no_figures;
  o.threads = a.threads;
  const study::StudyResult r = study::Reproduce(def, o);
  std::printf("comb  train   test  paper_r  r_mean   r_fl  paper_psd  psd_log  psd_lin  class\n");
  for (const auto& c : r.combinations) {
    std::printf("%4d  %-6s  %-4s  %7.2f  %6.3f  %5.3f  %9.2f  %7.3f  %7.3f  %c->%c\n",
                c.combination.id, c.train_classes.c_str(), c.test_class.c_str(),
                c.combination.paper_time_correlation, c.mean_time_correlation,
                c.wheels[0].time_correlation, c.combination.paper_psd_correlation,
                c.mean_psd_log_correlation, c.mean_psd_linear_correlation,
                c.wheels[0].truth_fit.road_class, c.wheels[0].estimate_fit.road_class);
  }
  for (const auto& row : r.comparison)
    std::printf("variant %s on combination %d: closed-loop r_mean %.3f, %d epochs, %.2f s\n",
                row.label.c_str(), row.combination, row.mean_time_correlation, row.training.epochs,
                row.training.time_s);
  for (const auto& c : r.paper_network)
    std::printf(
        "paper's NARX (closed-loop trained) on combination %d: r_mean %.3f, r_fl %.3f, "
        "psd_log %.3f\n",
        c.combination.id, c.mean_time_correlation, c.wheels[0].time_correlation,
        c.mean_psd_log_correlation);
  for (const auto& c : r.kalman)
    std::printf(
        "Kalman smoother (no training) on combination %d: r_mean %.3f, r_fl %.3f, psd_log %.3f, "
        "mean NIS %.1f\n",
        c.combination.id, c.mean_time_correlation, c.wheels[0].time_correlation,
        c.mean_psd_log_correlation, c.kalman_mean_nis);
  for (const auto& c : r.sensitivity)
    std::printf("sensitivity (vehicle %s) on combination %d: r_mean %.3f\n", c.vehicle.c_str(),
                c.combination.id, c.mean_time_correlation);
  if (!r.sensitivity_note.empty()) std::printf("sensitivity row %s\n", r.sensitivity_note.c_str());
  std::printf(
      "wrote %s/report.md, table3.csv, table3.json%s, timings.json (%.1f s before "
      "figures)\n",
      a.out.c_str(), a.no_figures ? "" : ", figures/", r.total_time_s);
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  app.add_option("--study", a->study_file,
                 "Study definition (TOML); a file with kind = \"field\" is a field study "
                 "(data/studies/field.toml: one speed-aware model, robustness table); default: "
                 "the paper's study (Tables 1-2: four 1000 m "
                 "ISO 8608 roads E, F, E, F in 0.1-1 cycle/m, the jeep at 30 m/s, 200 Hz, "
                 "five combinations)");
  app.add_option("--out", a->out,
                 "Output folder; written whole at the end (an existing results folder is "
                 "replaced, any other existing folder refused)")
      ->capture_default_str();
  app.add_flag("--quick", a->quick,
               "A shortened study (250 m roads, 25 epochs, two combinations) for smoke tests");
  app.add_flag("--print-study", a->print_study,
               "Print the study definition (TOML) and exit: a starting point for --study");
  app.add_flag("--no-figures", a->no_figures, "Skip the figures (no gnuplot needed)");
  app.add_option("--threads", a->threads,
                 "Networks trained at once, 0.." +
                     std::to_string(study::ReproduceOptions::kMaxThreads) +
                     " (0: one per core; never more than there are networks); results do not "
                     "depend on it")
      ->capture_default_str();
  app.add_flag("--quiet", a->quiet, "No progress lines on stderr");
  app.callback([a] { Run(*a); });
}

}  // namespace

ROADPROF_COMMAND(70, "reproduce",
                 "Run the paper's study end to end: roads, vehicle, NARX training, closed-loop "
                 "estimation, Table 3, figures, report",
                 Setup);

}  // namespace roadprof::cli
