// BFGS quasi-Newton on the mean squared error f(w) = E(w)/m (as MATLAB's
// trainbfg, whose performance function is mse by default).
//
// Inverse-Hessian form (Nocedal & Wright, Numerical Optimization, 2nd ed.,
// eq. 6.17): with s = w_{k+1} - w_k, y = g_{k+1} - g_k, rho = 1 / (s^T y),
//
//   H+ = (I - rho s y^T) H (I - rho y s^T) + rho s s^T
//      = H - rho (H y s^T + s y^T H) + (rho + rho^2 y^T H y) s s^T.
//
// H starts as I; after the first step from an identity H it is rescaled to
// (s^T y / y^T y) I before updating (N&W eq. 6.20), so the quasi-Newton steps
// have the scale of the problem. The update is skipped when the curvature
// s^T y is not safely positive (possible when the line search stops on
// Armijo alone), which keeps H positive definite.
//
// Direction d = -H g; when it is not a descent direction (g^T d >= 0, which
// roundoff can cause) H is reset to I and d = -g.
//
// Line search (N&W Algorithms 3.5 and 3.6): from alpha = 1 (1 / ||g|| for a
// steepest-descent step, a unit-length first trial) the step is expanded by 4
// until it brackets a point meeting the strong Wolfe conditions, then zoomed
// by safeguarded cubic interpolation of f and its slope g^T d. Expansion is
// what lets BFGS recover on badly scaled problems (Misra1a's two parameters
// differ by 5 orders of magnitude): a backtracking-only search never takes a
// step longer than H proposes, and an H that underestimates a direction's
// inverse curvature stays wrong forever. If max_line_search trials do not
// meet both conditions, the trial with the lowest f that meets the Armijo
// condition is accepted; if none meets it from a quasi-Newton direction, H
// is reset and the epoch retried along -g; along -g, training stops with
// kNoProgress. Non-finite f at a trial counts as "too far".
//
// One epoch = one accepted step; each trial costs one Gradient() call.
#include <algorithm>
#include <cmath>
#include <limits>

#include "roadprof/common/error.h"
#include "roadprof/train/epoch_monitor.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {
namespace {

// Minimiser of the cubic through (a, fa, da) and (b, fb, db) (value and
// slope), safeguarded into the middle 80 % of [a, b]; bisection when the
// cubic has no minimiser or the data are not finite.
double CubicStep(double a, double fa, double da, double b, double fb, double db) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double margin = 0.1 * (hi - lo);
  double x = 0.5 * (a + b);
  if (std::isfinite(fa) && std::isfinite(fb) && std::isfinite(da) && std::isfinite(db)) {
    const double d1 = da + db - 3.0 * (fa - fb) / (a - b);
    const double disc = d1 * d1 - da * db;
    if (disc >= 0.0) {
      const double d2 = std::copysign(std::sqrt(disc), b - a);
      const double denom = db - da + 2.0 * d2;
      if (denom != 0.0) {
        const double c = b - (b - a) * (db + d2 - d1) / denom;
        if (std::isfinite(c)) x = c;
      }
    }
  }
  return std::clamp(x, lo + margin, hi - margin);
}

// One BFGS run: the weights, f and g at them, H and the workspace (sized
// once: the epochs do not allocate).
class BfgsMinimizer {
 public:
  BfgsMinimizer(LeastSquaresProblem& problem, Vec* w, const BfgsOptions& options)
      : problem_(problem),
        options_(options),
        w_(*w),
        m_(problem.num_residuals()),
        inv_m_(1.0 / std::max(m_, 1)) {
    const int p = problem.num_parameters();
    h_ = Mat::Identity(p, p);
    for (Vec* v : {&g_, &d_, &s_, &y_, &hy_, &w_trial_, &g_trial_, &w_best_, &g_best_})
      v->resize(p);
    f_ = problem_.Gradient(w_, &g_) * inv_m_;
    g_ *= inv_m_;
  }

  double sse() const { return f_ * m_; }
  double gradient_norm() const { return g_.norm(); }

  // Epochs until the monitor or a failed line search along -g stops them.
  void Run(internal::EpochMonitor& monitor) {
    while (true) {
      const double slope0 = ChooseDirection();
      if (!SearchLine(slope0)) {
        if (!identity_) {  // retry this epoch along steepest descent
          ResetInverseHessian();
          continue;
        }
        monitor.StopNow(Termination::kNoProgress,
                        "line search found no decrease along -gradient in " +
                            std::to_string(trials_) + " trials");
        return;
      }
      AcceptBestTrial();
      UpdateInverseHessian();
      if (monitor.EndEpoch(w_, sse(), gradient_norm())) return;
    }
  }

 private:
  // f, its slope g^T d and alpha at one line-search trial.
  struct Trial {
    double alpha = 0.0, f = 0.0, slope = 0.0;
  };
  enum class Bracketing { kWolfe, kBracketed, kOutOfTrials };

  void ResetInverseHessian() {
    h_.setIdentity();
    identity_ = true;
  }

  // d = -H g, or -g (with H reset) when that is not a descent direction;
  // returns the slope g^T d.
  double ChooseDirection() {
    if (!identity_) {
      d_.noalias() = -h_ * g_;
      const double slope0 = g_.dot(d_);
      if (slope0 < 0.0) return slope0;
      ResetInverseHessian();
    }
    d_ = -g_;
    return -g_.squaredNorm();
  }

  // The strong Wolfe line search along d; true if some trial met Armijo
  // (the lowest is then in w_best_, g_best_, f_best_).
  bool SearchLine(double slope0) {
    slope0_ = slope0;
    f_best_ = f_;
    found_ = false;
    trials_ = 0;
    Trial lo, hi;
    if (Bracket(&lo, &hi) == Bracketing::kBracketed) Zoom(lo, hi);
    return found_;
  }

  // Expands alpha by 4 from its first trial until a trial meets the strong
  // Wolfe conditions or [lo, hi] brackets one (lo meets Armijo with the
  // lowest f seen, hi is the other end).
  Bracketing Bracket(Trial* lo, Trial* hi) {
    Trial prev{0.0, f_, slope0_};
    double alpha = identity_ ? 1.0 / std::sqrt(-slope0_) : 1.0;
    while (trials_ < options_.max_line_search) {
      const Trial t = Evaluate(alpha);
      if (!Armijo(t) || (prev.alpha > 0 && t.f >= prev.f)) {
        *lo = prev;
        *hi = t;
        return Bracketing::kBracketed;
      }
      Remember(t);
      if (MeetsCurvature(t)) return Bracketing::kWolfe;
      if (t.slope >= 0.0) {
        *lo = t;
        *hi = prev;
        return Bracketing::kBracketed;
      }
      prev = t;
      alpha *= 4.0;
    }
    return Bracketing::kOutOfTrials;
  }

  // Shrinks the bracket [lo, hi] by safeguarded cubic steps until a trial
  // meets the strong Wolfe conditions, the trials run out or the bracket
  // collapses.
  void Zoom(Trial lo, Trial hi) {
    while (trials_ < options_.max_line_search) {
      const Trial t = Evaluate(CubicStep(lo.alpha, lo.f, lo.slope, hi.alpha, hi.f, hi.slope));
      if (!Armijo(t) || t.f >= lo.f) {
        hi = t;
      } else {
        Remember(t);
        if (MeetsCurvature(t)) return;
        if (t.slope * (hi.alpha - lo.alpha) >= 0.0) hi = lo;
        lo = t;
      }
      if (std::abs(hi.alpha - lo.alpha) <= 1e-14 * std::max(std::abs(lo.alpha), std::abs(hi.alpha)))
        return;
    }
  }

  // f and slope at w + alpha d (one more trial); leaves w_trial_, g_trial_.
  Trial Evaluate(double alpha) {
    ++trials_;
    w_trial_ = w_ + alpha * d_;
    Trial t{alpha, problem_.Gradient(w_trial_, &g_trial_) * inv_m_, 0.0};
    g_trial_ *= inv_m_;
    t.slope = g_trial_.dot(d_);
    if (!std::isfinite(t.f)) t.f = std::numeric_limits<double>::infinity();
    return t;
  }

  bool Armijo(const Trial& t) const { return t.f <= f_ + options_.armijo_c1 * t.alpha * slope0_; }
  bool MeetsCurvature(const Trial& t) const {
    return std::abs(t.slope) <= -options_.wolfe_c2 * slope0_;
  }

  // Keeps the trial just evaluated if it has the lowest f so far.
  void Remember(const Trial& t) {
    if (t.f < f_best_) {
      f_best_ = t.f;
      w_best_ = w_trial_;
      g_best_ = g_trial_;
      found_ = true;
    }
  }

  // Moves to the best trial: s and y are the step and the gradient change.
  void AcceptBestTrial() {
    s_ = w_best_ - w_;
    y_ = g_best_ - g_;
    w_.swap(w_best_);
    g_.swap(g_best_);
    f_ = f_best_;
  }

  // The inverse-Hessian update (scaled first from an identity H), skipped
  // when the curvature s^T y is not safely positive.
  void UpdateInverseHessian() {
    const double sy = s_.dot(y_);
    if (!(sy > 1e-12 * s_.norm() * y_.norm() && sy > 0.0)) return;
    if (identity_) {
      h_ *= sy / y_.squaredNorm();
      identity_ = false;
    }
    hy_.noalias() = h_ * y_;
    const double rho = 1.0 / sy;
    const double coef = rho + rho * rho * y_.dot(hy_);
    h_.noalias() += coef * s_ * s_.transpose();
    h_.noalias() -= rho * hy_ * s_.transpose();
    h_.noalias() -= rho * s_ * hy_.transpose();
  }

  LeastSquaresProblem& problem_;
  const BfgsOptions& options_;
  Vec& w_;  // [p] the weights being trained
  const int m_;
  const double inv_m_;
  double f_ = 0.0;         // f at w
  bool identity_ = true;   // H is (unscaled) I: the step is steepest descent
  Mat h_;                  // [p x p] inverse Hessian approximation
  Vec g_;                  // [p] gradient of f at w
  Vec d_;                  // [p] search direction
  Vec s_;                  // [p] accepted step
  Vec y_;                  // [p] g_best - g
  Vec hy_;                 // [p] H y
  Vec w_trial_, g_trial_;  // [p] a line-search trial and its gradient
  Vec w_best_, g_best_;    // [p] the lowest Armijo trial so far
  // The current line search.
  double slope0_ = 0.0;  // g^T d at w
  double f_best_ = 0.0;  // lowest f among Armijo trials (f at w if none)
  bool found_ = false;   // some trial met Armijo
  int trials_ = 0;
};

}  // namespace

TrainSummary TrainBfgs(LeastSquaresProblem& problem, Vec* w, const BfgsOptions& options,
                       const ValidationFunction& validation, const EpochCallback& callback) {
  options.Validate();
  const int p = problem.num_parameters();
  ROADPROF_CHECK(w != nullptr && w->size() == p,
                 "start weights must have num_parameters() = " + std::to_string(p) + " entries");
  RequireDenseParameters(Trainer::kBfgs, p);
  BfgsMinimizer bfgs(problem, w, options);
  internal::EpochMonitor monitor("bfgs", options, problem.num_residuals(), validation, callback);
  if (!monitor.Start(*w, bfgs.sse(), bfgs.gradient_norm())) bfgs.Run(monitor);
  return monitor.Finish(w);
}

}  // namespace roadprof::train
