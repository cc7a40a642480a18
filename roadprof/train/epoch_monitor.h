#pragma once
// The stopping logic every trainer shares, in one place: the epoch-0 record,
// the per-epoch report and callback, validation early stopping with the
// best-validation weights, the goal / min_grad / max_epochs / time limit
// tests, and the Summary. A trainer only computes its steps and tells the
// monitor what it reached:
//
//   EpochMonitor monitor("lm", options, m, validation, callback);
//   if (!monitor.Start(*w, sse, gradient_norm, mu)) {
//     while (true) {
//       ... one epoch: take a step, evaluate E and the gradient at the new w ...
//       if (monitor.EndEpoch(*w, sse, gradient_norm, mu)) break;
//     }
//   }
//   return monitor.Finish(w);
//
// Errors handed in are sums of squares E(w) = r^T r; the monitor reports them
// as mean squared residuals E/m. gradient_norm is ||dE/dw||_2 / m (the norm of
// the gradient of the mean squared error E/m), the quantity min_grad tests.
// The stopping rules it applies, and their order, are those of trainer.h.
#include <chrono>
#include <optional>
#include <string>

#include "roadprof/train/trainer.h"

namespace roadprof::train::internal {

class EpochMonitor {
 public:
  // `options`, `validation` and `callback` must outlive the monitor.
  EpochMonitor(const char* algorithm, const CommonOptions& options, int num_residuals,
               const ValidationFunction& validation, const EpochCallback& callback);

  // Records epoch 0 (the start weights; its validation error is the first
  // best). Returns true if training must stop already (goal, min_grad, or a
  // non-finite E(w0)).
  bool Start(const Vec& w, double sse, double gradient_norm, double mu = 0.0);

  // Records the epoch just finished at weights w. A trainer that must stop
  // after this epoch passes its reason in `trainer_stop`. Returns true when
  // training must stop.
  bool EndEpoch(const Vec& w, double sse, double gradient_norm, double mu = 0.0,
                std::optional<Termination> trainer_stop = std::nullopt,
                const std::string& trainer_message = "");

  // Stops without a new epoch (e.g. a line search that found no decrease).
  void StopNow(Termination termination, const std::string& message);

  // Writes the returned weights into *w (the best-validation weights when a
  // validation function is given, else the last ones) and builds the Summary.
  TrainSummary Finish(Vec* w);

  int epoch() const { return epoch_; }  // epochs finished so far
  double ElapsedSeconds() const;

 private:
  bool Check(double sse, double gradient_norm, std::optional<Termination> trainer_stop,
             const std::string& trainer_message);
  void Stop(Termination termination, std::string message);
  bool Record(const Vec& w, double sse, double gradient_norm, double mu);

  const CommonOptions& options_;
  const ValidationFunction& validation_;
  const EpochCallback& callback_;
  int num_residuals_;
  std::chrono::steady_clock::time_point start_;
  int epoch_ = 0;
  bool stopped_ = false;
  bool user_stop_ = false;  // the callback returned false at this epoch
  int validation_fails_ = 0;
  Vec best_w_;  // [p] weights of the best validation epoch (with validation)
  TrainSummary summary_;
};

}  // namespace roadprof::train::internal
