// Scaled conjugate gradient: M. F. Moller, "A scaled conjugate gradient
// algorithm for fast supervised learning", Neural Networks 6 (1993)
// 525-533, in the form of MATLAB's trainscg, on the mean squared error
// f(w) = E(w)/m (trainscg's default performance; sigma and lambda assume it).
//
// SCG avoids a line search: along the conjugate direction p it estimates the
// curvature p^T H p by a finite difference of gradients,
//
//   sigma_k = sigma / |p|,  s = (g(w + sigma_k p) - g(w)) / sigma_k,
//   delta = p^T s,
//
// regularised Levenberg-Marquardt style, delta += (lambda - lambda_bar)|p|^2,
// and made positive when it is not (lambda_bar = 2 (lambda - delta/|p|^2),
// delta = -delta + lambda |p|^2, lambda = lambda_bar). The step is
// alpha = mu / delta with mu = -p^T g, and the ratio of actual to predicted
// reduction
//
//   Delta = 2 delta (f(w) - f(w + alpha p)) / mu^2
//
// decides: Delta >= 0 accepts the step (new gradient; p restarts as -g every
// num_parameters epochs, else p = -g + beta p with Moller's
// beta = (|g+|^2 - g+^T g) / mu; Delta >= 0.75 gives lambda /= 4), Delta < 0
// rejects it (lambda_bar = lambda; the curvature is reused next epoch) and
// Delta < 0.25 gives lambda += delta (1 - Delta) / |p|^2.
//
// As in trainscg every iteration is an epoch, including a rejected step
// (weights unchanged, reported again). Beyond trainscg, a step that no
// longer changes w in floating point, or a curvature or lambda that is no
// longer finite, stops training with kNoProgress; a non-finite f at the trial
// counts as Delta = -1 (rejected).
#include <algorithm>
#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/train/epoch_monitor.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {

namespace {

// One SCG run: the weights, f and g at them, the conjugate direction, the
// regularisation and the workspace (sized once: the epochs do not allocate).
class ScgMinimizer {
 public:
  ScgMinimizer(LeastSquaresProblem& problem, Vec* w, const ScgOptions& options)
      : problem_(problem),
        options_(options),
        w_(*w),
        p_(problem.num_parameters()),
        m_(problem.num_residuals()),
        inv_m_(1.0 / std::max(m_, 1)),
        lambda_(options.lambda) {
    for (Vec* v : {&g_, &g_old_, &dir_, &w_trial_, &g_trial_, &curvature_}) v->resize(p_);
    r_.resize(m_);
    f_ = problem_.Gradient(w_, &g_) * inv_m_;
    g_ *= inv_m_;
  }

  double sse() const { return f_ * m_; }
  double gradient_norm() const { return g_.norm(); }

  // Epochs until the monitor stops them or the step degenerates.
  void Run(internal::EpochMonitor& monitor) {
    dir_ = -g_;
    dir_sq_ = dir_.squaredNorm();
    while (true) {
      const int epoch = monitor.epoch() + 1;
      if (success_) EstimateCurvature();
      RegulariseCurvature();
      const double mu = -dir_.dot(g_);
      const double alpha = mu / delta_;
      if (!std::isfinite(alpha) || !std::isfinite(lambda_)) {
        monitor.StopNow(Termination::kNoProgress, "curvature estimate is not finite");
        return;
      }
      w_trial_ = w_ + alpha * dir_;
      if (w_trial_ == w_) {
        monitor.StopNow(Termination::kNoProgress, "step below floating-point resolution");
        return;
      }
      const double ratio = ReductionRatio(mu);
      if (ratio >= 0.0) {
        AcceptStep(epoch, mu, ratio);
      } else {
        lambda_bar_ = lambda_;
        success_ = false;
      }
      if (ratio < 0.25) lambda_ += delta_ * (1.0 - ratio) / dir_sq_;
      if (monitor.EndEpoch(w_, sse(), gradient_norm())) return;
      if (dir_sq_ == 0.0) {  // g == 0 exactly with min_grad == 0
        monitor.StopNow(Termination::kMinGradient, "gradient is exactly zero");
        return;
      }
    }
  }

 private:
  // delta = p^T s with s ~ H p by a finite difference of gradients along p.
  void EstimateCurvature() {
    const double sigma_k = options_.sigma / std::sqrt(dir_sq_);
    w_trial_ = w_ + sigma_k * dir_;
    problem_.Gradient(w_trial_, &g_trial_);
    curvature_ = (g_trial_ * inv_m_ - g_) / sigma_k;
    delta_ = dir_.dot(curvature_);
  }

  // Adds the Levenberg-Marquardt term and makes delta positive.
  void RegulariseCurvature() {
    delta_ += (lambda_ - lambda_bar_) * dir_sq_;
    if (delta_ <= 0.0) {
      lambda_bar_ = 2.0 * (lambda_ - delta_ / dir_sq_);
      delta_ = -delta_ + lambda_ * dir_sq_;
      lambda_ = lambda_bar_;
    }
  }

  // Actual over predicted reduction at the trial w_trial_ (-1 if f is not finite there).
  double ReductionRatio(double mu) {
    const double f_trial = problem_.Residuals(w_trial_, &r_) * inv_m_;
    return std::isfinite(f_trial) ? 2.0 * delta_ * (f_ - f_trial) / (mu * mu) : -1.0;
  }

  // Moves to the trial and turns the direction (restarting it as -g every p epochs).
  void AcceptStep(int epoch, double mu, double ratio) {
    w_.swap(w_trial_);
    g_old_.swap(g_);
    f_ = problem_.Gradient(w_, &g_) * inv_m_;
    g_ *= inv_m_;
    lambda_bar_ = 0.0;
    success_ = true;
    if (epoch % p_ == 0) {
      dir_ = -g_;  // restart
    } else {
      const double beta = (g_.squaredNorm() - g_.dot(g_old_)) / mu;
      dir_ = -g_ + beta * dir_;
    }
    dir_sq_ = dir_.squaredNorm();
    if (ratio >= 0.75) lambda_ *= 0.25;
  }

  LeastSquaresProblem& problem_;
  const ScgOptions& options_;
  Vec& w_;  // [p] the weights being trained
  const int p_, m_;
  const double inv_m_;
  double f_ = 0.0;         // f at w
  Vec g_;                  // [p] gradient of f at w
  Vec g_old_;              // [p] previous gradient
  Vec dir_;                // [p] search direction p_k
  Vec w_trial_, g_trial_;  // [p]
  Vec curvature_;          // [p] s_k ~ H p_k
  Vec r_;                  // [m] residuals at a trial
  double dir_sq_ = 0.0;    // |p_k|^2
  double lambda_, lambda_bar_ = 0.0, delta_ = 0.0;
  bool success_ = true;  // the last step was accepted: estimate the curvature anew
};

}  // namespace

TrainSummary TrainScg(LeastSquaresProblem& problem, Vec* w, const ScgOptions& options,
                      const ValidationFunction& validation, const EpochCallback& callback) {
  options.Validate();
  const int p = problem.num_parameters();
  ROADPROF_CHECK(w != nullptr && w->size() == p,
                 "start weights must have num_parameters() = " + std::to_string(p) + " entries");
  ScgMinimizer scg(problem, w, options);
  internal::EpochMonitor monitor("scg", options, problem.num_residuals(), validation, callback);
  if (!monitor.Start(*w, scg.sse(), scg.gradient_norm())) scg.Run(monitor);
  return monitor.Finish(w);
}

}  // namespace roadprof::train
