#pragma once
// The trainers: Levenberg-Marquardt (MATLAB trainlm semantics), BFGS
// quasi-Newton (trainbfg-like, with a line search) and Moller's scaled
// conjugate gradient (trainscg). Each takes a problem (problem.h), the start
// weights (overwritten with the result), an Options struct and optional
// validation and per-epoch callbacks, and returns a Summary. Hitting an
// epoch limit or an early stop is a result, not an exception; Validate()
// throws InputError for options out of range.
//
// With a validation function, training stops after `max_fail` consecutive
// epochs whose validation error is not below the best so far, and the
// weights of the best validation epoch are returned (MATLAB's behaviour).
// The validation function is called once per epoch after the step, and once
// at the start weights (epoch 0, the first best). The best-validation
// weights are returned whatever ends training.
//
// Gradient norm (EpochReport::gradient_norm, tested against min_grad): the
// 2-norm of the gradient of the mean squared error E(w)/m, i.e.
// ||dE/dw||_2 / m = ||2 J^T r||_2 / m, at the weights of that epoch.
//
// After each epoch (and at epoch 0) the tests run in this order, the first
// that holds naming the termination: a trainer-specific stop (LM mu >
// mu_max, no progress), goal, min_grad, validation, the callback returning
// false, max_epochs, time limit. At epoch 0 only goal and min_grad apply.
// The epoch callback is called after epochs 1..N (not for epoch 0, which is
// in Summary::history[0]).
//
// Levenberg-Marquardt (MATLAB trainlm): per epoch J^T J and J^T r are formed
// once (problem.NormalEquations); then (J^T J + mu I) dw = J^T r is solved by
// Cholesky and E(w - dw) evaluated; a decrease is accepted with mu *= mu_dec
// and ends the epoch, otherwise (or if the Cholesky fails) mu *= mu_inc and
// the solve is retried, until mu > mu_max: then the epoch is counted with the
// weights unchanged and training stops (kMuMax). EpochReport::mu is the
// damping after the epoch's update (the value the next epoch starts from);
// epoch 0 reports the initial mu. mu is floored at 1e-20.
//
// BFGS and SCG minimise the mean squared error E(w)/m (MATLAB's default
// performance function, which their line search and scaling constants
// assume); see bfgs.cc and scg.cc.
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/train/problem.h"

namespace roadprof::train {

// The three trainers, by the names the CLI, study files and summaries use.
enum class Trainer { kLm, kBfgs, kScg };
inline const char* TrainerName(Trainer t) {
  switch (t) {
    case Trainer::kLm:
      return "lm";
    case Trainer::kBfgs:
      return "bfgs";
    case Trainer::kScg:
      return "scg";
  }
  return "unknown";
}
// "lm", "bfgs" or "scg"; throws InputError naming `field` otherwise.
inline Trainer ParseTrainer(std::string_view name, std::string_view field) {
  for (Trainer t : {Trainer::kLm, Trainer::kBfgs, Trainer::kScg})
    if (name == TrainerName(t)) return t;
  throw InputError({"", 0, std::string(field)}, "must be lm, bfgs or scg");
}

enum class Termination {
  kMinGradient,     // ||gradient|| < min_grad
  kGoal,            // E(w)/m <= goal
  kMaxEpochs,       // max_epochs reached
  kValidationStop,  // max_fail validation rises in a row
  kMuMax,           // LM: mu > mu_max
  kNoProgress,      // line search / step found no decrease
  kTimeLimit,       // time_limit_s reached
  kUserStop,        // the epoch callback returned false
};
// Number of Termination values (they run 0 .. kTerminationCount - 1).
inline constexpr int kTerminationCount = static_cast<int>(Termination::kUserStop) + 1;
const char* TerminationName(Termination t);  // "unknown" for a value outside the enum
// The Termination of a TerminationName; throws InputError naming `field` otherwise.
Termination ParseTermination(std::string_view name, std::string_view field);

// Options every trainer shares. Errors are mean squared residuals E(w)/m.
struct CommonOptions {
  int max_epochs = 1000;   // >= 1
  int max_fail = 6;        // >= 1; validation rises in a row before stopping
  double min_grad = 1e-7;  // >= 0; stop when ||dE/dw||_2 / m < min_grad
  double goal = 0.0;       // >= 0; stop when E(w)/m <= goal
  double time_limit_s = std::numeric_limits<double>::infinity();  // > 0
  void Validate() const;
};

struct LmOptions : CommonOptions {
  double mu = 1e-3;      // > 0; initial damping
  double mu_dec = 0.1;   // in (0, 1); mu *= mu_dec after a successful step
  double mu_inc = 10.0;  // > 1; mu *= mu_inc after a failed step
  double mu_max = 1e10;  // > mu; stop when mu exceeds it
  void Validate() const;
};

struct BfgsOptions : CommonOptions {
  // Line search: bracketing and cubic zoom (Nocedal & Wright, Alg. 3.5/3.6)
  // for the strong Wolfe conditions along d, with f = E/m:
  //   f(w + a d) <= f(w) + armijo_c1 a g^T d     (Armijo, always met)
  //   |g(w + a d)^T d| <= wolfe_c2 |g^T d|       (curvature, if reached)
  // If max_line_search trials do not meet both, the trial with the lowest f
  // that meets Armijo is taken.
  double armijo_c1 = 1e-4;   // in (0, 1)
  int max_line_search = 20;  // >= 1 trial steps (gradient evaluations) per epoch
  double wolfe_c2 = 0.9;     // in (armijo_c1, 1)
  void Validate() const;
};

struct ScgOptions : CommonOptions {
  double sigma = 5e-5;   // > 0; finite-difference step for the curvature (Moller's sigma)
  double lambda = 5e-7;  // > 0; initial regularisation (Moller's lambda)
  void Validate() const;
};

struct TrainSummary {
  std::string algorithm;  // "lm", "bfgs", "scg"
  Termination termination = Termination::kMaxEpochs;
  std::string message;                  // human-readable reason
  int epochs = 0;                       // epochs performed
  int best_epoch = 0;                   // epoch of the returned weights
  double initial_train_error = 0.0;     // E(w0)/m
  double final_train_error = 0.0;       // E/m at the returned weights
  double best_validation_error = -1.0;  // V at the returned weights, -1 if none
  double time_s = 0.0;                  // wall time
  std::vector<EpochReport> history;     // one per epoch (epoch 0 = start)
  std::string BriefReport() const;      // one line
};

// LM keeps J^T J and its damped factor, BFGS its inverse Hessian: p x p
// matrices. At most 8192 weights for them (two matrices of 512 MiB); SCG
// keeps vectors only and has no such limit. RequireDenseParameters throws
// InputError naming "hidden" (the network's size is the user's choice) when
// `trainer` keeps p x p matrices and `num_parameters` is above the limit;
// the trainers check it before allocating, callers may check it earlier.
inline constexpr long kMaxDenseParameters = 8192;
void RequireDenseParameters(Trainer trainer, long num_parameters);

TrainSummary TrainLevenbergMarquardt(LeastSquaresProblem& problem, Vec* w, const LmOptions& options,
                                     const ValidationFunction& validation = {},
                                     const EpochCallback& callback = {});
TrainSummary TrainBfgs(LeastSquaresProblem& problem, Vec* w, const BfgsOptions& options,
                       const ValidationFunction& validation = {},
                       const EpochCallback& callback = {});
TrainSummary TrainScg(LeastSquaresProblem& problem, Vec* w, const ScgOptions& options,
                      const ValidationFunction& validation = {},
                      const EpochCallback& callback = {});

}  // namespace roadprof::train
