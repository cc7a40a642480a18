// roadprof reproduce: the paper's study end to end (study/reproduce.h).
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/study/definition.h"
#include "roadprof/study/field_definition.h"
#include "roadprof/study/reproduce.h"

namespace roadprof::cli::cmd_reproduce {
namespace {

struct ReproduceArgs {
  std::string study_file;
  std::string out = "results";
  bool quick = false;
  bool quiet = false;
  bool no_figures = false;
  bool print_study = false;
  int threads = 0;
  // Training jobs (study/reproduce.h, docs/study.md).
  bool plan = false;
  std::string only;
  bool merge = false;
};

study::ReproduceOptions OptionsOf(const ReproduceArgs& a) {
  study::ReproduceOptions o;
  o.out_dir = a.out;
  o.progress = !a.quiet;
  o.write_figures = !a.no_figures;
  o.threads = a.threads;
  return o;
}

// A field study (study/field_definition.h): one speed-aware model, robustness table.
void RunField(const ReproduceArgs& a) {
  const study::FieldStudyDefinition def = study::ReadFieldStudyToml(a.study_file);
  if (a.print_study) {
    std::fputs(study::FieldStudyToToml(def).c_str(), stdout);
    return;
  }
  const study::FieldStudyResult r = study::RunFieldStudy(def, OptionsOf(a));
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

// A word for a POSIX shell command line, quoted only when it must be.
std::string ShellWord(const std::string& s) {
  bool plain = !s.empty();
  for (const char c : s)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_-./=:,+@%", c));
  if (plain) return s;
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The study arguments a job's command line repeats (the same definition).
std::string StudyArgs(const ReproduceArgs& a) {
  if (a.quick) return " --quick";
  if (a.study_file.empty()) return "";
  return " --study " +
         ShellWord(std::filesystem::absolute(a.study_file).lexically_normal().string());
}

// OUT.plan: one line per training job, each a complete shell command (run
// from the working folder, where the study's relative vehicle paths hold).
void WritePlan(const ReproduceArgs& a, const study::StudyDefinition& def) {
  const std::vector<study::TrainingJob> jobs = study::PlanTrainingJobs(def);
  const std::string plan = study::BesideOut(a.out, ".plan");
  std::error_code ec;
  std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec || exe.empty()) exe = "roadprof";
  const std::string out = std::filesystem::absolute(study::BesideOut(a.out, "")).string();
  const std::string prefix = "cd " + ShellWord(std::filesystem::current_path().string()) + " && " +
                             ShellWord(exe) + " reproduce" + StudyArgs(a);
  std::string text;
  for (const auto& job : jobs)
    text += prefix + " --only " + job.name + " --out " + ShellWord(out) +
            (a.quiet ? " --quiet" : "") + "\n";
  io::OutputSet outputs({{"--out", plan}});
  io::WriteFileAtomic(plan, text);
  outputs.Commit();
  for (const auto& job : jobs) std::printf("%-24s %s\n", job.name.c_str(), job.description.c_str());
  std::printf(
      "wrote %s: %zu training jobs, one shell command a line, to run in any order on machines "
      "sharing this folder, e.g.\n  xargs -d '\\n' -P 2 -n 1 sh -c < %s\nthen merge them:\n  "
      "roadprof reproduce%s --merge --out %s\n",
      plan.c_str(), jobs.size(), ShellWord(plan).c_str(), StudyArgs(a).c_str(),
      ShellWord(a.out).c_str());
}

void RunJob(const ReproduceArgs& a, const study::StudyDefinition& def,
            const study::ReproduceOptions& o) {
  const study::TrainingJobSummary s = study::RunTrainingJob(def, a.only, o);
  std::printf("job %s: %s%s\nwrote %s/ (model.json, job.json, study.toml)\n", s.name.c_str(),
              s.training.BriefReport().c_str(), s.healthy ? "" : " (COLLAPSED)", s.folder.c_str());
}

void PrintResults(const ReproduceArgs& a, const study::StudyResult& r) {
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

void Run(const ReproduceArgs& a) {
  if (!a.study_file.empty() && study::IsFieldStudyFile(a.study_file)) {
    if (a.quick) throw InputError({"", 0, "--quick"}, "cannot be combined with --study");
    if (a.plan || a.merge || !a.only.empty())
      throw InputError({"", 0,
                        a.plan    ? "--plan"
                        : a.merge ? "--merge"
                                  : "--only"},
                       "is for the paper-style study; " + a.study_file +
                           " is a field study (kind = \"field\"), which trains one network: run "
                           "it without --plan, --only and --merge");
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
  study::ReproduceOptions o = OptionsOf(a);
  o.merge = a.merge;
  if (a.plan) return WritePlan(a, def);
  if (!a.only.empty()) return RunJob(a, def, o);
  PrintResults(a, study::Reproduce(def, o));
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
  auto* plan = app.add_flag(
      "--plan", a->plan,
      "Write OUT.plan and exit: one line per training job (each network of the study), each a "
      "complete shell command 'roadprof reproduce ... --only JOB --out OUT' for GNU parallel, "
      "xargs -P or a Slurm array job (examples/, docs/study.md)");
  auto* only =
      app.add_option(
             "--only", a->only,
             "Train only the job JOB of the plan (same study options as the plan) and write it to "
             "OUT.jobs/JOB/ (model.json, job.json, study.toml), whole or not at all")
          ->type_name("JOB");
  auto* merge = app.add_flag(
      "--merge", a->merge,
      "Run the study taking every trained network from OUT.jobs/ instead of training it; "
      "refused, writing nothing, if a job's output is missing or was made from another study "
      "definition. The results are those of the single-process run");
  plan->excludes(only)->excludes(merge);
  only->excludes(merge);
  for (auto* o : {plan, only, merge}) o->excludes("--print-study");
  app.callback([a] { Run(*a); });
}

}  // namespace

ROADPROF_COMMAND(70, "reproduce",
                 "Run the paper's study end to end: roads, vehicle, NARX training, closed-loop "
                 "estimation, Table 3, figures, report",
                 Setup);

}  // namespace roadprof::cli::cmd_reproduce
