#include "roadprof/nn/narx_closed_problem.h"

#include <algorithm>

namespace roadprof::nn {

NarxClosedLoopProblem::NarxClosedLoopProblem(const NarxModel& model, std::vector<NarxBlock> blocks)
    : model_(model),
      layout_(model.layout()),
      blocks_(std::move(blocks)),
      ny_(model.num_outputs()),
      m_(0),
      pass_(model.shape, 1),
      dfdz_(ny_, model.shape.num_inputs()),
      dfdy_(ny_, ny_),
      dz_(model.shape.num_inputs()) {
  int max_len = 0;
  for (const auto& b : blocks_) {
    m_ += b.range.size();
    max_len = std::max(max_len, b.range.size());
  }
  yhat_.resize(ny_, max_len);
}

double NarxClosedLoopProblem::Run(const Vec& w, Vec* r, const BlockSink& sink) {
  r->resize(num_residuals());
  Mat* J = sink ? &J_ : nullptr;  // this block's rows only
  if (J) J->resize(static_cast<long>(yhat_.cols()) * ny_, num_parameters());
  double err = 0.0;
  long row = 0;  // sample row in r / J
  for (const auto& blk : blocks_) {
    const long rows = static_cast<long>(blk.range.size()) * ny_;
    if (J) J->topRows(rows).setZero();
    RunBlock(w, blk, row, r, &err, J);
    if (J && rows > 0) sink(row * ny_, J->topRows(rows));
    row += blk.range.size();
  }
  return err;
}

void NarxClosedLoopProblem::RunBlock(const Vec& w, const NarxBlock& blk, long row, Vec* r,
                                     double* err, Mat* J) {
  const long t0 = model_.history() + blk.range.begin;
  for (int i = 0; i < blk.range.size(); ++i, ++row) {
    const long t = t0 + i;
    FillRegressor(blk, t0, t);
    pass_.ForwardSample(w.data(), J != nullptr);
    const double* yhat = pass_.output();
    yhat_.col(i) = Eigen::Map<const Vec>(yhat, ny_);
    for (int o = 0; o < ny_; ++o) {
      const double e = yhat[o] - (*blk.ys)(t, o);
      (*r)(row * ny_ + o) = e;
      *err += e * e;
    }
    if (!J) continue;
    AddDirectJacobian(w, i, J);
    AddRecurrentJacobian(t0, t, i, J);
  }
}

void NarxClosedLoopProblem::FillRegressor(const NarxBlock& blk, long t0, long t) {
  layout_.Fill(
      t, [&](long tau, auto seg) { seg = blk.us->row(tau).transpose(); },
      [&](long tau, auto seg) {
        if (tau >= t0)
          seg = yhat_.col(tau - t0);
        else
          seg = blk.ys->row(tau).transpose();
      },
      pass_.inputs().data());
}

void NarxClosedLoopProblem::AddDirectJacobian(const Vec& w, int i, Mat* J) {
  for (int o = 0; o < ny_; ++o) {
    pass_.BackwardSample(w.data(), o);
    pass_.JacobianRow(0, o, J, static_cast<long>(i) * ny_ + o);
    pass_.InputGradientSample(w.data(), o, &dz_);
    dfdz_.row(o) = dz_.transpose();
  }
}

void NarxClosedLoopProblem::AddRecurrentJacobian(long t0, long t, int i, Mat* J) {
  for (size_t b = 0; b < layout_.feedback_delays().size(); ++b) {
    const long tau = t - layout_.feedback_delays()[b];
    if (tau < t0) continue;
    const long prow = i - (t - tau);
    dfdy_ = dfdz_.middleCols(layout_.feedback_position(b), ny_);
    J->middleRows(static_cast<long>(i) * ny_, ny_) += dfdy_ * J->middleRows(prow * ny_, ny_);
  }
}

double NarxClosedLoopProblem::Residuals(const Vec& w, Vec* r) { return Run(w, r, {}); }

void NarxClosedLoopProblem::Jacobian(const Vec& w, Mat* J) {
  J->setZero(num_residuals(), num_parameters());
  Run(w, &r_, [&](long row, const auto& rows) { J->middleRows(row, rows.rows()) = rows; });
}

// J^T J and J^T r accumulated block by block: J is never held whole.
double NarxClosedLoopProblem::NormalEquations(const Vec& w, Mat* JtJ, Vec* Jtr) {
  JtJ->setZero(num_parameters(), num_parameters());
  Jtr->setZero(num_parameters());
  const double e = Run(w, &r_, [&](long row, const auto& rows) {
    JtJ->selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
    Jtr->noalias() += rows.transpose() * r_.segment(row, rows.rows());
  });
  *JtJ = JtJ->selfadjointView<Eigen::Lower>();
  return e;
}

double NarxClosedLoopProblem::Gradient(const Vec& w, Vec* g) {
  g->setZero(num_parameters());
  const double e = Run(w, &r_, [&](long row, const auto& rows) {
    g->noalias() += 2.0 * (rows.transpose() * r_.segment(row, rows.rows()));
  });
  return e;
}

double NarxClosedLoopProblem::MeanSquaredError(const Vec& w) {
  if (m_ == 0) return 0.0;
  return Residuals(w, &r_) / num_residuals();
}

}  // namespace roadprof::nn
