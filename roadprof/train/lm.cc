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

}  // namespace

TrainSummary TrainLevenbergMarquardt(LeastSquaresProblem& problem, Vec* w, const LmOptions& options,
                                     const ValidationFunction& validation,
                                     const EpochCallback& callback) {
  options.Validate();
  const int p = problem.num_parameters();
  const int m = problem.num_residuals();
  Require(w != nullptr && w->size() == p, "weights",
          "start weights must have num_parameters() = " + std::to_string(p) + " entries");

  // Workspace, sized once: the epochs below do not allocate.
  Mat jtj(p, p);  // [p x p] J^T J at w
  DampedSolver solver(p);
  Vec jtr(p);      // [p] J^T r at w
  Vec dw(p);       // [p] step, w_new = w - dw
  Vec w_trial(p);  // [p]
  Vec r(m);        // [m] residuals at the trial
  // ||dE/dw||_2 / m with dE/dw = 2 J^T r.
  const auto gradient_norm = [&] { return 2.0 * jtr.norm() / std::max(m, 1); };

  double mu = options.mu;
  double sse = problem.NormalEquations(*w, &jtj, &jtr);
  internal::EpochMonitor monitor("lm", options, m, validation, callback);
  if (!monitor.Start(*w, sse, gradient_norm(), mu)) {
    while (true) {
      bool accepted = false;
      while (mu <= options.mu_max) {
        if (solver.Solve(jtj, mu, jtr, &dw)) {
          w_trial = *w - dw;
          const double sse_trial = problem.Residuals(w_trial, &r);
          if (std::isfinite(sse_trial) && sse_trial < sse) {
            accepted = true;
            break;
          }
        }
        mu *= options.mu_inc;
      }
      if (accepted) {
        w->swap(w_trial);  // exchanges buffers: no allocation
        mu = std::max(mu * options.mu_dec, kMinMu);
        sse = problem.NormalEquations(*w, &jtj, &jtr);
        if (monitor.EndEpoch(*w, sse, gradient_norm(), mu)) break;
      } else {
        // mu is a product of factors, so it can exceed mu_max by an ulp
        // (1.0000000000000002e10 > 1e10, as in MATLAB): print enough digits.
        char a[32], b[32], msg[128];
        std::snprintf(a, sizeof a, "%.3g", mu);
        std::snprintf(b, sizeof b, "%.3g", options.mu_max);
        if (std::string_view(a) == b) std::snprintf(a, sizeof a, "%.17g", mu);
        std::snprintf(msg, sizeof msg, "mu %s > mu_max %s: no step decreases E", a, b);
        monitor.EndEpoch(*w, sse, gradient_norm(), mu, Termination::kMuMax, msg);
        break;
      }
    }
  }
  return monitor.Finish(w);
}

}  // namespace roadprof::train
