// What the three trainers share: names, option checks, the one-line report.
#include "roadprof/train/trainer.h"

#include <cmath>
#include <cstdio>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"

namespace roadprof::train {

const char* TerminationName(Termination t) {
  switch (t) {
    case Termination::kMinGradient:
      return "minimum gradient";
    case Termination::kGoal:
      return "goal reached";
    case Termination::kMaxEpochs:
      return "maximum epochs";
    case Termination::kValidationStop:
      return "validation stop";
    case Termination::kMuMax:
      return "mu above mu_max";
    case Termination::kNoProgress:
      return "no progress";
    case Termination::kTimeLimit:
      return "time limit";
    case Termination::kUserStop:
      return "user stop";
  }
  return "unknown";
}

Termination ParseTermination(std::string_view name, std::string_view field) {
  for (int k = 0; k < kTerminationCount; ++k)
    if (name == TerminationName(static_cast<Termination>(k))) return static_cast<Termination>(k);
  throw InputError({"", 0, std::string(field)}, "unknown termination " + QuoteForMessage(name));
}

void RequireDenseParameters(Trainer trainer, long num_parameters) {
  if (trainer == Trainer::kScg || num_parameters <= kMaxDenseParameters) return;
  throw InputError({"", 0, "hidden"},
                   "a network of " + std::to_string(num_parameters) + " weights is above the " +
                       std::to_string(kMaxDenseParameters) + " that " + TrainerName(trainer) +
                       " can train (it keeps " + std::to_string(num_parameters) + " x " +
                       std::to_string(num_parameters) +
                       " matrices): use fewer delays or neurons, or the scg trainer");
}

void CommonOptions::Validate() const {
  Require(max_epochs >= 1, "max_epochs", "must be >= 1, got " + std::to_string(max_epochs));
  Require(max_fail >= 1, "max_fail", "must be >= 1, got " + std::to_string(max_fail));
  Require(min_grad >= 0.0, "min_grad", "must be >= 0, got " + FormatNumber(min_grad, 3));
  Require(goal >= 0.0, "goal", "must be >= 0, got " + FormatNumber(goal, 3));
  Require(time_limit_s > 0.0, "time_limit_s", "must be > 0, got " + FormatNumber(time_limit_s, 3));
}

void LmOptions::Validate() const {
  CommonOptions::Validate();
  Require(mu > 0.0 && std::isfinite(mu), "mu",
          "must be > 0 and finite, got " + FormatNumber(mu, 3));
  Require(mu_dec > 0.0 && mu_dec < 1.0, "mu_dec",
          "must be in (0, 1), got " + FormatNumber(mu_dec, 3));
  Require(mu_inc > 1.0 && std::isfinite(mu_inc), "mu_inc",
          "must be > 1 and finite, got " + FormatNumber(mu_inc, 3));
  Require(mu_max > mu, "mu_max",
          "must be > mu (" + FormatNumber(mu, 3) + "), got " + FormatNumber(mu_max, 3));
}

void BfgsOptions::Validate() const {
  CommonOptions::Validate();
  Require(armijo_c1 > 0.0 && armijo_c1 < 1.0, "armijo_c1",
          "must be in (0, 1), got " + FormatNumber(armijo_c1, 3));
  Require(max_line_search >= 1, "max_line_search",
          "must be >= 1, got " + std::to_string(max_line_search));
  Require(wolfe_c2 > armijo_c1 && wolfe_c2 < 1.0, "wolfe_c2",
          "must be in (armijo_c1 = " + FormatNumber(armijo_c1, 3) + ", 1), got " +
              FormatNumber(wolfe_c2, 3));
}

void ScgOptions::Validate() const {
  CommonOptions::Validate();
  Require(sigma > 0.0 && std::isfinite(sigma), "sigma",
          "must be > 0, got " + FormatNumber(sigma, 3));
  Require(lambda > 0.0 && std::isfinite(lambda), "lambda",
          "must be > 0, got " + FormatNumber(lambda, 3));
}

std::string TrainSummary::BriefReport() const {
  std::string s =
      algorithm + ": " + std::to_string(epochs) + " epochs, " + TerminationName(termination);
  if (termination == Termination::kValidationStop && !history.empty()) {
    s += " (" + std::to_string(epochs - best_epoch) + " fails)";
  }
  s += ", train mse " + FormatNumber(initial_train_error, 3) + " -> " +
       FormatNumber(final_train_error, 3);
  if (best_validation_error >= 0.0) s += ", val " + FormatNumber(best_validation_error, 3);
  if (best_epoch != epochs) s += " (best epoch " + std::to_string(best_epoch) + ")";
  char t[32];
  std::snprintf(t, sizeof t, ", %.2g s", time_s);
  return s + t;
}

}  // namespace roadprof::train
