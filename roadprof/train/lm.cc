// Levenberg-Marquardt with MATLAB trainlm semantics: the epoch, the mu
// updates and the kMuMax stop are described once, in trainer.h. A Cholesky
// that fails (J^T J + mu I not numerically positive definite) or a
// non-finite E at the trial counts as a failed step.
//
// mu is floored at kMinMu after a success so that a long run of successes
// cannot underflow it to 0 (mu = 0 would make mu *= mu_inc a no-op and the
// retry loop endless on a singular J^T J).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "roadprof/common/error.h"
#include "roadprof/train/epoch_monitor.h"
#include "roadprof/train/trainer.h"

#ifdef ROADPROF_HAVE_OPENBLAS
// LAPACK of OpenBLAS (no LAPACKE header needed): Cholesky factor and solve.
extern "C" void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
extern "C" void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a,
                        const int* lda, double* b, const int* ldb, int* info);
extern "C" void openblas_set_num_threads(int num_threads);
#include <mutex>
#endif

namespace roadprof::train {
namespace {

constexpr double kMinMu = 1e-20;

// Solves (J^T J + mu I) dw = J^T r by Cholesky into dw; false if J^T J + mu I is not numerically
// positive definite. OpenBLAS's dpotrf when the build found it (its kernels are chosen for the CPU
// at run time; Eigen's LLT is SSE2 in a default build and was 1.9 ms of a 250-weight epoch),
// Eigen's LLT otherwise.
class DampedSolver {
 public:
#ifdef ROADPROF_HAVE_OPENBLAS
  explicit DampedSolver(int p) : damped_(p, p) {
    // One thread: trainings run in parallel (the study) or on our own threads.
    static std::once_flag once;
    std::call_once(once, [] { openblas_set_num_threads(1); });
  }
#else
  explicit DampedSolver(int p) : damped_(p, p), llt_(p) {}
#endif
  bool Solve(const Mat& jtj, double mu, const Vec& jtr, Vec* dw) {
    damped_ = jtj;
    damped_.diagonal().array() += mu;
#ifdef ROADPROF_HAVE_OPENBLAS
    const int n = static_cast<int>(jtj.rows()), one = 1;
    int info = 0;
    dpotrf_("L", &n, damped_.data(), &n, &info);
    if (info != 0) return false;
    *dw = jtr;
    dpotrs_("L", &n, &one, damped_.data(), &n, dw->data(), &n, &info);
    return info == 0 && dw->allFinite();
#else
    llt_.compute(damped_);
    if (llt_.info() != Eigen::Success) return false;
    *dw = llt_.solve(jtr);
    return true;
#endif
  }

 private:
  Mat damped_;  // [p x p] J^T J + mu I, then its factor
#ifndef ROADPROF_HAVE_OPENBLAS
  Eigen::LLT<Mat> llt_;
#endif
};

// One LM run: the weights, J^T J and J^T r at them, mu and the workspace
// (sized once: the epochs do not allocate).
class LmMinimizer {
 public:
  LmMinimizer(LeastSquaresProblem& problem, Vec* w, const LmOptions& options)
      : problem_(problem),
        options_(options),
        w_(*w),
        m_(problem.num_residuals()),
        jtj_(problem.num_parameters(), problem.num_parameters()),
        solver_(problem.num_parameters()),
        jtr_(problem.num_parameters()),
        dw_(problem.num_parameters()),
        w_trial_(problem.num_parameters()),
        r_(m_),
        mu_(options.mu) {
    sse_ = problem_.NormalEquations(w_, &jtj_, &jtr_);
  }

  double sse() const { return sse_; }
  double mu() const { return mu_; }
  // ||dE/dw||_2 / m with dE/dw = 2 J^T r.
  double gradient_norm() const { return 2.0 * jtr_.norm() / std::max(m_, 1); }

  // Epochs until the monitor stops them or no damping up to mu_max gives a
  // decrease.
  void Run(internal::EpochMonitor& monitor) {
    while (true) {
      if (!FindDecrease()) return StopAtMuMax(monitor);
      AcceptTrial();
      if (monitor.EndEpoch(w_, sse_, gradient_norm(), mu_)) return;
    }
  }

 private:
  // Raises mu (by mu_inc) from its current value until a damped step
  // decreases E; false once mu passes mu_max.
  bool FindDecrease() {
    while (mu_ <= options_.mu_max) {
      if (TryStep()) return true;
      mu_ *= options_.mu_inc;
    }
    return false;
  }

  // Solves for the step at the current mu and evaluates E at w - dw (into
  // w_trial_); true if E decreased. A failed Cholesky or a non-finite E is a
  // failed step.
  bool TryStep() {
    if (!solver_.Solve(jtj_, mu_, jtr_, &dw_)) return false;
    w_trial_ = w_ - dw_;
    const double sse_trial = problem_.Residuals(w_trial_, &r_);
    return std::isfinite(sse_trial) && sse_trial < sse_;
  }

  // Moves to the trial, lowers mu (floored at kMinMu) and forms the normal
  // equations at the new weights.
  void AcceptTrial() {
    w_.swap(w_trial_);  // exchanges buffers: no allocation
    mu_ = std::max(mu_ * options_.mu_dec, kMinMu);
    sse_ = problem_.NormalEquations(w_, &jtj_, &jtr_);
  }

  // The last epoch, counted with the weights unchanged. mu is a product of
  // factors, so it can exceed mu_max by an ulp (1.0000000000000002e10 >
  // 1e10, as in MATLAB): print enough digits.
  void StopAtMuMax(internal::EpochMonitor& monitor) {
    char a[32], b[32], msg[128];
    std::snprintf(a, sizeof a, "%.3g", mu_);
    std::snprintf(b, sizeof b, "%.3g", options_.mu_max);
    if (std::string_view(a) == b) std::snprintf(a, sizeof a, "%.17g", mu_);
    std::snprintf(msg, sizeof msg, "mu %s > mu_max %s: no step decreases E", a, b);
    monitor.EndEpoch(w_, sse_, gradient_norm(), mu_, Termination::kMuMax, msg);
  }

  LeastSquaresProblem& problem_;
  const LmOptions& options_;
  Vec& w_;  // [p] the weights being trained
  const int m_;
  Mat jtj_;              // [p x p] J^T J at w
  DampedSolver solver_;  // J^T J + mu I and its factor
  Vec jtr_;              // [p] J^T r at w
  Vec dw_;               // [p] step, w_trial = w - dw
  Vec w_trial_;          // [p]
  Vec r_;                // [m] residuals at the trial
  double mu_;
  double sse_ = 0.0;  // E at w
};

}  // namespace

TrainSummary TrainLevenbergMarquardt(LeastSquaresProblem& problem, Vec* w, const LmOptions& options,
                                     const ValidationFunction& validation,
                                     const EpochCallback& callback) {
  options.Validate();
  const int p = problem.num_parameters();
  ROADPROF_CHECK(w != nullptr && w->size() == p,
                 "start weights must have num_parameters() = " + std::to_string(p) + " entries");
  RequireDenseParameters(Trainer::kLm, p);
  LmMinimizer lm(problem, w, options);
  internal::EpochMonitor monitor("lm", options, problem.num_residuals(), validation, callback);
  if (!monitor.Start(*w, lm.sse(), lm.gradient_norm(), lm.mu())) lm.Run(monitor);
  return monitor.Finish(w);
}

}  // namespace roadprof::train
