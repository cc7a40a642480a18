// roadprof train: fit a NARX network mapping the seven accelerations to the
// four road profiles on one or more run files (each its own sequence).
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/nn/run_data.h"

namespace {

using namespace roadprof;

struct TrainArgs {
  std::vector<std::string> data;
  // The training settings, their defaults and flags NarxOptions's own; the
  // command line trains one network, so its threads default to every core.
  nn::NarxOptions options = [] {
    nn::NarxOptions o;
    o.threads = 0;
    return o;
  }();
  std::string out;
  bool quiet = false;
};

std::vector<nn::NarxSequence> ReadSequences(const std::vector<std::string>& paths,
                                            double* sample_rate_hz) {
  const auto inputs = nn::AccChannelNames();
  const auto outputs = nn::RoadChannelNames();
  std::vector<nn::NarxSequence> seqs;
  double& fs = *sample_rate_hz;
  for (const auto& path : paths) {
    nn::RunData d = nn::ReadRunFile(path, inputs, outputs, /*require_outputs=*/true);
    if (seqs.empty()) {
      fs = d.sample_rate_hz;
    } else if (std::abs(d.sample_rate_hz - fs) > 1e-6 * fs) {
      throw InputError({path, d.header_line + 1, "t_s"},
                       "sample rate " + FormatNumber(d.sample_rate_hz) + " Hz differs from " +
                           FormatNumber(fs) + " Hz of " + paths.front());
    }
    seqs.push_back({path, std::move(d.inputs), std::move(d.outputs)});
  }
  return seqs;
}

// Per-epoch progress lines on stderr (none with --quiet).
nn::NarxEpochCallback ProgressLines(const TrainArgs& a) {
  return [&a](int r, const train::EpochReport& e) {
    if (a.quiet) return true;
    if (r >= 0)
      std::fprintf(stderr,
                   "train: restart %d/%d%s epoch %d train %.6g val %.6g grad %.3g mu %.3g\n", r + 1,
                   a.options.restarts, r >= a.options.restarts ? " (replaces a collapsed one)" : "",
                   e.epoch, e.train_error, e.validation_error, e.gradient_norm, e.mu);
    else
      std::fprintf(stderr, "train: closed loop epoch %d train %.6g val %.6g grad %.3g mu %.3g\n",
                   e.epoch, e.train_error, e.validation_error, e.gradient_norm, e.mu);
    return true;
  };
}

void RequireHealthy(const nn::NarxTrainResult& res) {
  if (res.healthy) return;
  throw ComputationError(
      "training collapsed: every one of " + std::to_string(res.restarts.size()) +
      " restarts ended with a dead network (" + FormatNumber(100 * res.health.saturated_share, 3) +
      " % of hidden neurons saturated, output variance " +
      FormatNumber(res.health.output_variance_ratio, 3) +
      " of the target's); no model written. Try other --seed, --restarts or --hidden");
}

// On stderr when the model goes to stdout (--out -), so the JSON stays clean.
void PrintSummary(const TrainArgs& a, const nn::NarxTrainResult& res) {
  std::FILE* log = cli::SummaryStream({a.out});
  std::fprintf(
      log,

      "%s\nbest restart %d of %d; samples train %d, validation %d, test %d; test mse %.6g\n"
      "wrote %s\n",
      res.summary.BriefReport().c_str(), res.best_restart + 1,
      static_cast<int>(res.restarts.size()), res.train_samples, res.validation_samples,
      res.test_samples, res.test_error, a.out.c_str());
  if (res.dead_restarts > 0)
    std::fprintf(log,
                 "%d restart(s) collapsed to a dead network (saturated neurons, constant output) "
                 "and were replaced by restarts from other seeds\n",
                 res.dead_restarts);
  if (a.options.closed_loop_epochs > 0)
    std::fprintf(log, "closed-loop fine-tuning: %s\n",
                 res.closed_loop_summary.BriefReport().c_str());
}

void Run(const TrainArgs& a) {
  cli::ValidateFlags(a.options);
  io::OutputSet outputs({{"--out", a.out}});
  double fs = 0.0;
  const std::vector<nn::NarxSequence> seqs = ReadSequences(a.data, &fs);
  nn::NarxTrainResult res = nn::TrainNarx(seqs, fs, nn::AccChannelNames(), nn::RoadChannelNames(),
                                          a.options, ProgressLines(a));
  RequireHealthy(res);
  res.model.training["command"] = "roadprof train";
  nn::SaveNarx(a.out, res.model);
  outputs.Commit();
  PrintSummary(a, res);
}

constexpr const char* kDefaultsHelp =
    "Defaults: hidden 6,6 tanh, LM, input delays -20:2:20 (the accelerations 0.1 s before and "
    "after each instant at 200 Hz), no feedback. Without feedback the network's closed loop is "
    "its open loop, so estimation from accelerations alone cannot drift: trained on a 1400 m "
    "class E road and estimated on another, mean r = 0.96. The paper's NARX (--input-delays 0:2 "
    "--feedback-delays 1:2) trained open loop drifts in closed loop (r = 0.25 on that case); "
    "add --closed-loop-epochs 50 --restarts 3 to fine-tune it in closed loop, as MATLAB's "
    "closeloop and retrain does (r = 0.85). Look-ahead needs the whole record (offline).";

void Setup(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  app.footer(kDefaultsHelp);
  app.add_option("--data", a->data,
                 "Run CSV file(s) with t_s, acc_fl..acc_roll, road_fl..road_rr; each file is its "
                 "own sequence (repeat --data)")
      ->required()
      ->check(CLI::ExistingFile);
  const std::function<void()> convert = cli::AddFlags(app, &a->options);
  app.add_option("--out", a->out, "Model file to write (JSON)")->required();
  app.add_flag("--quiet", a->quiet, "No per-epoch progress lines on stderr");
  app.callback([a, convert] {
    convert();
    Run(*a);
  });
}

}  // namespace

ROADPROF_COMMAND(40, "train", "Train a NARX network: accelerations -> road profiles", Setup);
