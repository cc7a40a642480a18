#include "roadprof/nn/narx_closed_problem.h"

#include <algorithm>

namespace roadprof::nn {

NarxClosedLoopProblem::NarxClosedLoopProblem(const NarxModel& model, std::vector<NarxBlock> blocks)
    : model_(model), blocks_(std::move(blocks)), ny_(model.num_outputs()), m_(0) {
  for (const auto& b : blocks_) m_ += b.range.size();
}

double NarxClosedLoopProblem::Run(const Vec& w, Vec* r, const BlockSink& sink) {
  const MlpShape& shape = model_.shape;
  const int L = shape.num_layers(), p = shape.num_parameters();
  const int nu = model_.num_inputs(), ny = ny_;
  const int ndin = static_cast<int>(model_.input_delays.size());
  const int nfb = static_cast<int>(model_.feedback_delays.size());
  const int h = model_.history();
  r->resize(num_residuals());
  int max_len = 0;
  for (const auto& blk : blocks_) max_len = std::max(max_len, blk.range.size());
  Mat* J = sink ? &J_ : nullptr;  // this block's rows only
  if (J && (J->rows() != static_cast<long>(max_len) * ny || J->cols() != p))
    J->resize(static_cast<long>(max_len) * ny, p);
  std::vector<Vec> a(L), d(L);
  for (int l = 0; l < L; ++l) {
    a[l].resize(shape.size(l));
    d[l].resize(shape.size(l));
  }
  Vec z(shape.num_inputs()), zbar(shape.num_inputs() + 1);
  std::vector<Vec> delta(L);
  Mat dfdz(ny, shape.num_inputs());
  double err = 0.0;
  long row = 0;  // sample row in r / J
  for (const auto& blk : blocks_) {
    const long t0 = h + blk.range.begin;
    const int len = blk.range.size();
    Mat yhat(ny, len);  // own outputs of this block (scaled)
    const long row0 = row;
    if (J) J->topRows(static_cast<long>(len) * ny).setZero();
    for (int i = 0; i < len; ++i, ++row) {
      const long t = t0 + i;
      for (int a_ = 0; a_ < ndin; ++a_)
        z.segment(a_ * nu, nu) = blk.us->row(t - model_.input_delays[a_]).transpose();
      for (int b = 0; b < nfb; ++b) {
        const long tau = t - model_.feedback_delays[b];
        z.segment(ndin * nu + b * ny, ny) =
            tau >= t0 ? Vec(yhat.col(tau - t0)) : Vec(blk.ys->row(tau).transpose());
      }
      // Forward, keeping activations and derivatives.
      for (int l = 0; l < L; ++l) {
        const auto wb = shape.Layer(w.data(), l);
        const int R = shape.fan_in(l);
        a[l].noalias() = wb.leftCols(R) * (l == 0 ? z : a[l - 1]);
        a[l] += wb.col(R);
        auto arr = a[l].array();
        Activate(shape.layer(l).activation, arr);
        auto darr = d[l].array();
        ActivationDerivative(shape.layer(l).activation, a[l].array(), darr);
      }
      yhat.col(i) = a[L - 1];
      for (int o = 0; o < ny; ++o) {
        const double e = a[L - 1](o) - (*blk.ys)(t, o);
        (*r)(row * ny + o) = e;
        err += e * e;
      }
      if (!J) continue;
      // Direct Jacobian rows and input Jacobian, per output.
      for (int o = 0; o < ny; ++o) {
        delta[L - 1].setZero(shape.size(L - 1));
        delta[L - 1](o) = d[L - 1](o);
        for (int l = L - 2; l >= 0; --l)
          delta[l] =
              (shape.Layer(w.data(), l + 1).leftCols(shape.size(l)).transpose() * delta[l + 1])
                  .cwiseProduct(d[l]);
        auto Jrow = J->row(static_cast<long>(i) * ny + o);
        for (int l = 0; l < L; ++l) {
          const int S = shape.size(l), R = shape.fan_in(l), off = shape.offset(l);
          for (int j = 0; j <= R; ++j) {
            const double in = j == R ? 1.0 : (l == 0 ? z(j) : a[l - 1](j));
            for (int k = 0; k < S; ++k) Jrow(off + j * S + k) = delta[l](k) * in;
          }
        }
        dfdz.row(o) = (shape.Layer(w.data(), 0).leftCols(shape.num_inputs()).transpose() * delta[0])
                          .transpose();
      }
      // Recurrent part: S(t) += dF/dy(t-k) S(t-k) for fed-back own outputs.
      for (int b = 0; b < nfb; ++b) {
        const long tau = t - model_.feedback_delays[b];
        if (tau < t0) continue;
        const long prow = i - (t - tau);
        const Mat A = dfdz.middleCols(ndin * nu + b * ny, ny);  // ny x ny
        J->middleRows(static_cast<long>(i) * ny, ny) += A * J->middleRows(prow * ny, ny);
      }
    }
    if (J && len > 0) sink(row0 * ny, J->topRows(static_cast<long>(len) * ny));
  }
  return err;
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
