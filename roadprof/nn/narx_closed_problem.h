#pragma once
// Closed-loop (parallel) NARX training as a least-squares problem, for
// fine-tuning an open-loop-trained network the way MATLAB users do after
// closeloop(net): the network's own past outputs are fed back, so that the
// error that is minimised is the one of estimation from inputs alone.
//
// Each block (a contiguous range of usable samples of one sequence) is run
// closed loop from its first sample; fed-back values from before the block
// are the true targets (MATLAB's initial delay states from the targets).
// Residuals r_{t,o} = yhat_o(t) - y_o(t) in scaled units, as open loop.
//
// Jacobian by real-time recurrent learning (Williams & Zipser 1989): with
// S(t) = d yhat(t) / dw [ny x p],
//
//   S(t) = dF/dw |_{z_t}  +  sum_k dF/dy(t-k) |_{z_t} S(t-k),
//
// the first term by backpropagation (the Kronecker rows of narx_problem.h),
// the input Jacobians dF/dy(t-k) [ny x ny] by backpropagating through the
// first layer. J^T J is formed densely, a block (window) at a time: only one
// block's rows of J (window x ny x p) are held, not all m ny x p. This
// problem is for a few fine-tuning epochs, not for the long open-loop run.
#include <functional>
#include <memory>
#include <vector>

#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_problem.h"  // NarxBlock
#include "roadprof/train/division.h"
#include "roadprof/train/problem.h"

namespace roadprof::nn {

class NarxClosedLoopProblem : public train::LeastSquaresProblem {
 public:
  // `model` gives delays, shape and scaling (its weights are not used).
  NarxClosedLoopProblem(const NarxModel& model, std::vector<NarxBlock> blocks);

  int num_parameters() const override { return model_.shape.num_parameters(); }
  int num_residuals() const override { return m_ * ny_; }
  double Residuals(const Vec& w, Vec* r) override;
  void Jacobian(const Vec& w, Mat* J) override;
  double NormalEquations(const Vec& w, Mat* JtJ, Vec* Jtr) override;
  double Gradient(const Vec& w, Vec* g) override;
  double MeanSquaredError(const Vec& w);

 private:
  // Jacobian rows [row, row + rows.rows()) of one block.
  using BlockSink = std::function<void(long row, const Eigen::Block<Mat>& rows)>;
  // Runs every block closed loop; fills r and, with a sink, hands it each
  // block's Jacobian rows (J_ holds one block's rows at a time).
  double Run(const Vec& w, Vec* r, const BlockSink& sink);
  // One block from its first sample: residuals from `row` on into r (and
  // their squares added to *err in sample order), Jacobian rows into J
  // when J is given.
  void RunBlock(const Vec& w, const NarxBlock& blk, long row, Vec* r, double* err, Mat* J);
  // The regressor of sample t (block starting at t0) into the pass's inputs:
  // own outputs fed back from t0 on, the true targets before.
  void FillRegressor(const NarxBlock& blk, long t0, long t);
  // Direct part of row block i of J (dF/dw at this regressor) and the
  // input Jacobian dfdz_, per output.
  void AddDirectJacobian(const Vec& w, int i, Mat* J);
  // Recurrent part: S(t) += dF/dy(t-k) S(t-k) for fed-back own outputs.
  void AddRecurrentJacobian(long t0, long t, int i, Mat* J);

  NarxModel model_;
  DelayLayout layout_;
  std::vector<NarxBlock> blocks_;
  int ny_, m_;
  MlpPass pass_;  // one sample
  Mat yhat_;      // [ny x longest block] own outputs of the block being run (scaled)
  Mat dfdz_;      // [ny x num_inputs] dF/dz of the current sample
  Mat dfdy_;      // [ny x ny] one feedback delay's block of dfdz_
  Vec dz_;        // [num_inputs] one output's row of dfdz_
  Vec r_;
  Mat J_;  // [longest block x ny, p]
};

}  // namespace roadprof::nn
