#include "roadprof/train/problem.h"

#include "roadprof/common/error.h"

namespace roadprof::train {

// A problem used with a trainer that needs J must give it (or override
// NormalEquations and Gradient): calling this is roadprof's own bug.
void LeastSquaresProblem::Jacobian(const Vec&, Mat*) {
  FailCheck("Jacobian overridden",
            "this problem has no Jacobian: override Jacobian, or "
            "NormalEquations and Gradient",
            __FILE__, __LINE__);
}

double LeastSquaresProblem::NormalEquations(const Vec& w, Mat* JtJ, Vec* Jtr) {
  const double e = Residuals(w, &r_workspace_);
  Jacobian(w, &j_workspace_);
  JtJ->noalias() = j_workspace_.transpose() * j_workspace_;
  Jtr->noalias() = j_workspace_.transpose() * r_workspace_;
  return e;
}

double LeastSquaresProblem::Gradient(const Vec& w, Vec* g) {
  const double e = Residuals(w, &r_workspace_);
  Jacobian(w, &j_workspace_);
  g->noalias() = j_workspace_.transpose() * r_workspace_;
  *g *= 2.0;
  return e;
}

}  // namespace roadprof::train
