#pragma once
// Training a NARX network on recordings (DESIGN.md, "The network and its
// training"): open loop (series-parallel, true past outputs fed back, as
// MATLAB's narxnet before closeloop), each recording its own sequence with
// its own initial delay states, contiguous train / validation / test
// blocks per sequence (MATLAB's divideblock, 70/15/15), early stopping on
// the validation blocks, several restarts from different seeds keeping the
// network with the lowest validation error (train error without
// validation). Errors are mean squared residuals in scaled [-1, 1] units.
//
// Steps, in order:
//  1. drop the first skip_s seconds of each sequence (start-up transient);
//  2. fit the [-1, 1] min-max scaling of inputs and outputs on all the
//     remaining samples of all sequences (as MATLAB fits its mapminmax on
//     the data given to train, before division);
//  3. per sequence, the usable samples (those with a full delay history)
//     are divided into blocks; the regressors of all train blocks form one
//     least-squares problem (narx_problem.h), the validation blocks another;
//  4. for restart r = 0..restarts-1: Nguyen-Widrow initialisation with
//     seed Rng::Derive(seed, r), then LM, BFGS or SCG; a restart whose
//     network collapsed (NetworkHealth::dead) is not eligible and is
//     replaced by one more restart (seeds continue r = restarts, ...);
//  5. optionally (closed_loop_epochs > 0), closed-loop fine-tuning of
//     every restart right after its open-loop training; the restart kept
//     is then the best on closed-loop validation (MATLAB's narxnet, then
//     closeloop and train again).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "roadprof/io/fields.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_problem.h"
#include "roadprof/train/division.h"
#include "roadprof/train/trainer.h"

namespace roadprof::nn {

// One recording: u [n x nu] inputs and y [n x ny] true outputs, same n.
struct NarxSequence {
  std::string name;  // for messages (e.g. the file path)
  Mat u;
  Mat y;
};

// The one owner of the NARX training settings and their defaults
// (roadprof's: look-ahead inputs -20:2:20, no feedback; study::PaperNetwork()
// sets the paper's). `roadprof train` fills it from its flags and study files
// from their [network] tables, both through VisitFields.
struct NarxOptions {
  std::vector<int> hidden = {6, 6};  // hidden layer sizes, each in [1, kMaxHiddenLayerSize]
  Activation hidden_activation = Activation::kTanh;
  // The accelerations 0.1 s before and after each instant at 200 Hz (may be
  // negative: look-ahead, offline only); no feedback, so that estimation
  // from accelerations alone cannot drift (docs/train.md).
  std::vector<int> input_delays = {-20, -18, -16, -14, -12, -10, -8, -6, -4, -2, 0,
                                   2,   4,   6,   8,   10,  12,  14, 16, 18, 20};
  std::vector<int> feedback_delays = {};  // each >= 1
  train::Trainer algorithm = train::Trainer::kLm;
  // The stopping rules epochs and max_fail are owned here (for whichever
  // trainer runs); lm, bfgs and scg below own the others (min_grad, goal,
  // time limit) and must leave their max_epochs and max_fail at the
  // defaults (Validate refuses otherwise, rather than ignore them).
  int epochs = 1000;  // >= 1, max epochs per restart (open loop)
  int max_fail = 6;   // >= 1, validation rises in a row before stopping
  int restarts = 1;   // in [1, 1000]
  std::uint64_t seed = 1;
  double skip_s = 0.0;  // in [0, 1e6] s dropped at the start of each sequence
  // After open-loop training, epochs of closed-loop (parallel) fine-tuning
  // with the same algorithm (narx_closed_problem.h); 0 = none (MATLAB's
  // default narxnet workflow). Validation then uses closed-loop runs of the
  // validation blocks.
  int closed_loop_epochs = 0;  // >= 0
  // After Nguyen-Widrow, fit the linear output layer to the targets by
  // ridge least squares over the initial hidden features (FitOutputLayer).
  // Without it the random output layer makes the initial error many times
  // the target variance, and LM's first nearly undamped Gauss-Newton steps
  // chase that error with steps so large that they can pin every hidden
  // tanh at +-1: a dead network whose output is the target mean, stopped on
  // min_grad. MATLAB's initnw has no such step.
  bool fit_output_layer = true;
  // Closed-loop runs are cut into windows of this length, each started from
  // the true past outputs (bounds the growth of recurrent sensitivities in
  // a network that is unstable in closed loop); <= 0: whole blocks.
  double closed_loop_window_s = 5.0;
  // Worker threads of each least-squares evaluation (NarxProblemOptions:
  // slabs of samples; the results are identical for any count); 0: one per
  // hardware thread; in [0, kMaxTrainThreads]. 1 by default, since callers
  // such as the study train several networks at once.
  int threads = 1;
  train::DivisionOptions division;  // 0.70 / 0.15 / 0.15
  train::LmOptions lm;
  train::BfgsOptions bfgs;
  train::ScgOptions scg;
  // Throws InputError naming the field by its key (VisitFields).
  void Validate() const;

  // Each field read from files or flags, once: key, help with unit, where.
  // Study files hold the network's own settings; the run-file settings
  // (skip, division, threads) and the activation are the command line's.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{"hidden", "Hidden layer sizes, comma separated", io::kEverywhere, 1,
                kMaxHiddenLayerSize},
      hidden);
    v.Text(FieldInfo{"activation", "Hidden activation: tanh or logistic", kOnCommandLine},
           hidden_activation, ParseActivation,
           [](Activation a) { return std::string(ActivationName(a)); });
    v.Text(FieldInfo{"input_delays",
                     "Acceleration delays in samples (0:2, 1,3,5; negative = look-ahead, "
                     "offline only)"},
           input_delays, ParseDelays, DelaysText);
    v.Text(FieldInfo{"feedback_delays", "Fed-back profile delays in samples, each >= 1, or 'none'"},
           feedback_delays, ParseDelays, DelaysText);
    v.Text(FieldInfo{"algorithm", "Trainer: lm, bfgs or scg"}, algorithm, train::ParseTrainer,
           [](train::Trainer t) { return std::string(train::TrainerName(t)); });
    v(FieldInfo{"epochs", "Maximum epochs per restart", io::kEverywhere, 1}, epochs);
    v(FieldInfo{"max_fail", "Validation rises in a row before stopping", io::kEverywhere, 1},
      max_fail);
    v(FieldInfo{"restarts",
                "Trainings from different seeds; best on validation kept (closed-loop "
                "validation with --closed-loop-epochs); a collapsed one is replaced by one more",
                io::kEverywhere, 1},
      restarts);
    v(FieldInfo{"seed", "Seed of the Nguyen-Widrow initialisation"}, seed);
    v(FieldInfo{"skip_s", "Start-up transient dropped from each file, s", kOnCommandLine}, skip_s);
    v(FieldInfo{"closed_loop_epochs",
                "Epochs of closed-loop (own outputs fed back) fine-tuning of each restart after "
                "its open-loop training; 0 = none",
                io::kEverywhere, 0},
      closed_loop_epochs);
    v(FieldInfo{"closed_loop_window_s",
                "Closed-loop fine-tuning runs windows of this length from true past profiles, s "
                "(<= 0: whole blocks)"},
      closed_loop_window_s);
    v(FieldInfo{"train_ratio", "Train block fraction of each file", kOnCommandLine},
      division.train_ratio);
    v(FieldInfo{"validation_ratio", "Validation block fraction", kOnCommandLine},
      division.validation_ratio);
    v(FieldInfo{"test_ratio", "Test block fraction", kOnCommandLine}, division.test_ratio);
    v(FieldInfo{"threads",
                "Worker threads of the training (the samples' J^T J in slabs; results are "
                "identical for any count); 0: one per hardware thread",
                kOnCommandLine},
      threads);
  }
};

// Whether a trained network still responds to its inputs. A collapsed
// network (every hidden tanh pinned at +-1, so every gradient through it
// vanishes and the trainers stop on min_grad) outputs a near-constant that
// fits only the mean of the targets; its train error is the target variance
// and looks like convergence.
struct NetworkHealth {
  // Share of hidden neurons that are saturated (|tanh| > 0.99, logistic
  // within 0.005 of 0 or 1, i.e. slope below 2 % of its peak) on at least
  // 99 % of the sampled training rows: constants, not features.
  double saturated_share = 0.0;
  // Smallest over output channels of var(network output) / var(target) on
  // the sampled rows (1 if a target is constant).
  double output_variance_ratio = 1.0;
  // saturated_share >= kMaxSaturatedShare or output_variance_ratio <
  // kMinOutputVarianceRatio.
  bool dead = false;
};
inline constexpr double kMaxSaturatedShare = 0.9;
inline constexpr double kMinOutputVarianceRatio = 0.01;
// z [m x shape.num_inputs()] scaled regressors, t [m x ny] scaled targets.
NetworkHealth AssessHealth(const MlpShape& shape, const Vec& w, const Mat& z, const Mat& t);

// Sets the linear output layer of w to the ridge least-squares fit of the
// targets rows.t over the hidden features of rows.z (the other layers kept);
// does nothing if the output layer is not linear.
void FitOutputLayer(const MlpShape& shape, const NarxRegressors& rows, Vec* w);

// Per-epoch progress: restart index (0-based; replacements of collapsed
// restarts continue the count; -1 for the closed-loop fine-tuning) and the
// trainer's report.
// Return false to stop this restart.
using NarxEpochCallback = std::function<bool(int restart, const train::EpochReport&)>;

inline constexpr int kMaxDeadReplacements = 5;
// Below this many training values per weight the fit is underdetermined
// (or nearly): any data, noise included, is fitted exactly.
inline constexpr int kMinValuesPerWeight = 2;

struct NarxTrainResult {
  NarxModel model;                          // the best network, with model.training filled
  train::TrainSummary summary;              // of the best restart (open loop)
  train::TrainSummary closed_loop_summary;  // of the best restart's fine-tuning (epochs 0 if none)
  std::vector<train::TrainSummary> restarts;  // one per restart
  int best_restart = 0;
  // Health of the returned network, and the restarts that collapsed (each
  // replaced by a restart from the next seed, at most kMaxDeadReplacements
  // times). healthy == false: every attempt collapsed; the model is the
  // least bad one and must not be used (the CLI refuses to write it).
  NetworkHealth health;
  int dead_restarts = 0;
  bool healthy = true;
  double test_error = -1.0;  // open-loop MSE on the test blocks, -1 if none
  int train_samples = 0, validation_samples = 0, test_samples = 0;
};

// Throws InputError for unusable data (sizes, non-finite values, fewer
// usable samples than the delays need, fewer training values -- samples
// times outputs -- than kMinValuesPerWeight per weight, unsafe or repeated
// channel names). input/output_channels name the
// columns of u and y (their counts must match).
//
// Fine-tuning (`init` given): the training starts from init's weights
// instead of Nguyen-Widrow, and keeps init's [-1, 1] scaling (refitted on
// the new data, the scaling would change what every weight means); init's
// channels, delays and shape must be the ones asked for, and options.restarts
// must be 1 (every restart would start from the same weights). Steps 2 and 4
// change accordingly; a collapsed result is not replaced by a fresh restart
// (that would be a training from scratch): it is flagged (healthy == false).
NarxTrainResult TrainNarx(const std::vector<NarxSequence>& sequences, double sample_rate_hz,
                          const std::vector<std::string>& input_channels,
                          const std::vector<std::string>& output_channels,
                          const NarxOptions& options, const NarxEpochCallback& callback = {},
                          const NarxModel* init = nullptr);

}  // namespace roadprof::nn
