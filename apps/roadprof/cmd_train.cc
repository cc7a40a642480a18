// roadprof train: fit a NARX network mapping the seven accelerations to the
// four road profiles on one or more run files (each its own sequence).
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/nn/run_data.h"

namespace {

using namespace roadprof;

std::vector<int> ParseSizes(const std::string& text) {
  std::vector<int> v;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string part = text.substr(start, comma - start);
    size_t used = 0;
    int n = 0;
    try {
      n = std::stoi(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || n < 1)
      throw InputError(
          {"", 0, "--hidden"},
          "expected positive layer sizes separated by commas, like 6,6: \"" + text + "\"");
    v.push_back(n);
    start = comma + 1;
  }
  return v;
}

struct TrainArgs {
  std::vector<std::string> data;
  std::string hidden = "6,6";
  std::string activation = "tanh";
  // Defaults (issue 8.3): look-ahead inputs, no feedback; see kDefaultsHelp.
  std::string input_delays = "-20:2:20";
  std::string feedback_delays = "none";
  std::string algorithm = "lm";
  int epochs = 1000;
  int max_fail = 6;
  int restarts = 1;
  std::uint64_t seed = 1;
  double skip_s = 0.0;
  int closed_loop_epochs = 0;
  double closed_loop_window_s = 5.0;
  double train_ratio = 0.70, validation_ratio = 0.15, test_ratio = 0.15;
  int threads = 0;
  std::string out;
  bool quiet = false;
};

void Run(const TrainArgs& a) {
  nn::NarxOptions o;
  o.hidden = ParseSizes(a.hidden);
  o.hidden_activation = nn::ParseActivation(a.activation, "--activation");
  o.input_delays = nn::ParseDelays(a.input_delays, "--input-delays");
  o.feedback_delays = nn::ParseDelays(a.feedback_delays, "--feedback-delays");
  o.algorithm = a.algorithm;
  o.epochs = a.epochs;
  o.max_fail = a.max_fail;
  o.restarts = a.restarts;
  o.seed = a.seed;
  o.skip_s = a.skip_s;
  o.closed_loop_epochs = a.closed_loop_epochs;
  o.closed_loop_window_s = a.closed_loop_window_s;
  o.threads = a.threads;
  o.division.train_ratio = a.train_ratio;
  o.division.validation_ratio = a.validation_ratio;
  o.division.test_ratio = a.test_ratio;
  try {
    o.Validate();
  } catch (const InputError& e) {
    std::string f = e.where().field;
    for (auto& c : f)
      if (c == '_') c = '-';
    throw InputError({"", 0, "--" + f}, e.bare_message());
  }

  const auto inputs = nn::AccChannelNames();
  const auto outputs = nn::RoadChannelNames();
  std::vector<nn::NarxSequence> seqs;
  double fs = 0.0;
  for (const auto& path : a.data) {
    nn::RunData d = nn::ReadRunFile(path, inputs, outputs, /*require_outputs=*/true);
    if (seqs.empty()) {
      fs = d.sample_rate_hz;
    } else if (std::abs(d.sample_rate_hz - fs) > 1e-6 * fs) {
      throw InputError({path, d.header_line + 1, "t_s"},
                       "sample rate " + std::to_string(d.sample_rate_hz) + " Hz differs from " +
                           std::to_string(fs) + " Hz of " + a.data.front());
    }
    seqs.push_back({path, std::move(d.inputs), std::move(d.outputs)});
  }
  const nn::NarxEpochCallback cb = [&](int r, const train::EpochReport& e) {
    if (a.quiet) return true;
    if (r >= 0)
      std::fprintf(stderr,
                   "train: restart %d/%d%s epoch %d train %.6g val %.6g grad %.3g mu %.3g\n", r + 1,
                   a.restarts, r >= a.restarts ? " (replaces a collapsed one)" : "", e.epoch,
                   e.train_error, e.validation_error, e.gradient_norm, e.mu);
    else
      std::fprintf(stderr, "train: closed loop epoch %d train %.6g val %.6g grad %.3g mu %.3g\n",
                   e.epoch, e.train_error, e.validation_error, e.gradient_norm, e.mu);
    return true;
  };
  nn::NarxTrainResult res = nn::TrainNarx(seqs, fs, inputs, outputs, o, cb);
  if (!res.healthy)
    throw std::runtime_error(
        "training collapsed: every one of " + std::to_string(res.restarts.size()) +
        " restarts ended with a dead network (" +
        FormatNumber(100 * res.health.saturated_share, 3) +
        " % of hidden neurons saturated, output variance " +
        FormatNumber(res.health.output_variance_ratio, 3) +
        " of the target's); no model written. Try other --seed, --restarts or --hidden");
  res.model.training["command"] = "roadprof train";
  nn::SaveNarx(a.out, res.model);
  std::printf(
      "%s\nbest restart %d of %d; samples train %d, validation %d, test %d; test mse %.6g\n"
      "wrote %s\n",
      res.summary.BriefReport().c_str(), res.best_restart + 1,
      static_cast<int>(res.restarts.size()), res.train_samples, res.validation_samples,
      res.test_samples, res.test_error, a.out.c_str());
  if (res.dead_restarts > 0)
    std::printf(
        "%d restart(s) collapsed to a dead network (saturated neurons, constant output) "
        "and were replaced by restarts from other seeds\n",
        res.dead_restarts);
  if (a.closed_loop_epochs > 0)
    std::printf("closed-loop fine-tuning: %s\n", res.closed_loop_summary.BriefReport().c_str());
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
  app.add_option("--hidden", a->hidden, "Hidden layer sizes, comma separated")
      ->capture_default_str();
  app.add_option("--activation", a->activation, "Hidden activation: tanh or logistic")
      ->capture_default_str();
  app.add_option("--input-delays", a->input_delays,
                 "Acceleration delays in samples (0:2, 1,3,5; negative = look-ahead, offline only)")
      ->capture_default_str();
  app.add_option("--feedback-delays", a->feedback_delays,
                 "Fed-back profile delays in samples, each >= 1, or 'none'")
      ->capture_default_str();
  app.add_option("--algorithm", a->algorithm, "Trainer: lm, bfgs or scg")->capture_default_str();
  app.add_option("--epochs", a->epochs, "Maximum epochs per restart")->capture_default_str();
  app.add_option("--max-fail", a->max_fail, "Validation rises in a row before stopping")
      ->capture_default_str();
  app.add_option("--restarts", a->restarts,
                 "Trainings from different seeds; best on validation kept (closed-loop validation "
                 "with --closed-loop-epochs); a collapsed one is replaced by one more")
      ->capture_default_str();
  app.add_option("--seed", a->seed, "Seed of the Nguyen-Widrow initialisation")
      ->capture_default_str();
  app.add_option("--skip-s", a->skip_s, "Start-up transient dropped from each file, s")
      ->capture_default_str();
  app.add_option("--closed-loop-epochs", a->closed_loop_epochs,
                 "Epochs of closed-loop (own outputs fed back) fine-tuning of each restart after "
                 "its open-loop training; 0 = none")
      ->capture_default_str();
  app.add_option("--closed-loop-window-s", a->closed_loop_window_s,
                 "Closed-loop fine-tuning runs windows of this length from true past profiles, s "
                 "(<= 0: whole blocks)")
      ->capture_default_str();
  app.add_option("--train-ratio", a->train_ratio, "Train block fraction of each file")
      ->capture_default_str();
  app.add_option("--validation-ratio", a->validation_ratio, "Validation block fraction")
      ->capture_default_str();
  app.add_option("--test-ratio", a->test_ratio, "Test block fraction")->capture_default_str();
  app.add_option("--threads", a->threads,
                 "Worker threads of the training (the samples' J^T J in slabs; results are "
                 "identical for any count); 0: one per hardware thread")
      ->capture_default_str();
  app.add_option("--out", a->out, "Model file to write (JSON)")->required();
  app.add_flag("--quiet", a->quiet, "No per-epoch progress lines on stderr");
  app.callback([a] { Run(*a); });
}

}  // namespace

ROADPROF_COMMAND(40, "train", "Train a NARX network: accelerations -> road profiles", Setup);
