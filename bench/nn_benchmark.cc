// NARX training and estimation speed for the paper's network: 7 inputs with
// delays 0:2, 4 outputs fed back with delays 1:2, hidden 6,6 tanh, linear
// output: 29 network inputs, p = 250 weights. Training data: 6000 samples
// (24 000 residuals), e.g. 960 m at 30 m/s sampled at ~190 Hz.
//
//   build/bench/bench_nn --benchmark_min_time=1
//
// BM_NormalEquations: J^T J and J^T r by the Kronecker-structured products
// (narx_problem.h), args chunk and threads; BM_LookAheadNormalEquations: the
// same for the 958-weight look-ahead network. BM_DenseJacobianNormalEquations: the same by forming
// J and one matrix product, for comparison. BM_LmEpochs: whole trainlm epochs (normal equations,
// Cholesky solves, trial evaluations), items = epochs. BM_ClosedLoop / BM_StreamingEstimator:
// estimation, items = samples.
#include <benchmark/benchmark.h>

#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_closed_problem.h"
#include "roadprof/nn/narx_problem.h"
#include "roadprof/nn/test/test_util.h"
#include "roadprof/train/trainer.h"

namespace {

using namespace roadprof;
using namespace roadprof::nn;

struct Setup {
  NarxModel model;
  Mat u, y;
  NarxRegressors data;
};

Setup MakeSetup(long n) {
  Setup s;
  s.model = testutil::RandomModel(7, 4, {0, 1, 2}, {1, 2}, {6, 6}, 1);
  s.u = testutil::RandomInput(n + 2, 7, 2);
  s.y = testutil::RandomInput(n + 2, 4, 3, -0.1, 0.2);
  AppendRegressors(s.model, s.u, s.y, {0, NumUsableSamples(s.model, n + 2)}, &s.data);
  return s;
}

void BM_NormalEquations(benchmark::State& state) {
  Setup s = MakeSetup(6000);
  NarxProblem p(s.model.shape, s.data,
                NarxProblemOptions{.chunk = static_cast<int>(state.range(0)),
                                   .threads = static_cast<int>(state.range(1))});
  Mat JtJ;
  Vec Jtr;
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.NormalEquations(s.model.weights, &JtJ, &Jtr));
  }
  state.counters["p"] = p.num_parameters();
  state.counters["m"] = p.num_residuals();
}
// Args: chunk, threads. Wall time (several threads).
BENCHMARK(BM_NormalEquations)
    ->ArgsProduct({{64, 128, 256, 512}, {1}})
    ->Args({128, 2})
    ->Args({256, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The look-ahead network (the CLI's default): 7 inputs at delays -20:2:20,
// no feedback, hidden 6,6: 147 network inputs, 958 weights; 20 000 samples
// gathered from the sequences (as TrainNarx does). items = samples, so an LM
// epoch on 10^6 samples takes about 10^6 / items_per_second (plus ~15 % for
// the trial residuals). Args: threads.
void BM_LookAheadNormalEquations(benchmark::State& state) {
  const long n = 20000;
  std::vector<int> din;
  for (int d = -20; d <= 20; d += 2) din.push_back(d);
  const NarxModel model = testutil::RandomModel(7, 4, din, {}, {6, 6}, 1);
  const auto us =
      std::make_shared<const Mat>(model.input_scaling.ApplyColumns(testutil::RandomInput(n, 7, 2)));
  const auto ys = std::make_shared<const Mat>(
      model.output_scaling.ApplyColumns(testutil::RandomInput(n, 4, 3, -0.1, 0.2)));
  NarxProblem p(model, {{us, ys, {0, NumUsableSamples(model, n)}}},
                NarxProblemOptions{.threads = static_cast<int>(state.range(0))});
  Mat JtJ;
  Vec Jtr;
  for (auto _ : state) benchmark::DoNotOptimize(p.NormalEquations(model.weights, &JtJ, &Jtr));
  state.SetItemsProcessed(state.iterations() * p.num_samples());
  state.counters["p"] = p.num_parameters();
}
BENCHMARK(BM_LookAheadNormalEquations)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_DenseJacobianNormalEquations(benchmark::State& state) {
  Setup s = MakeSetup(6000);
  NarxProblem p(s.model.shape, s.data);
  Mat J, JtJ;
  Vec r, Jtr;
  for (auto _ : state) {
    p.Residuals(s.model.weights, &r);
    p.Jacobian(s.model.weights, &J);
    JtJ.setZero(J.cols(), J.cols());
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    Jtr.noalias() = J.transpose() * r;
    benchmark::DoNotOptimize(JtJ.data());
  }
}
BENCHMARK(BM_DenseJacobianNormalEquations)->Unit(benchmark::kMillisecond);

void BM_Gradient(benchmark::State& state) {
  Setup s = MakeSetup(6000);
  NarxProblem p(s.model.shape, s.data);
  Vec g;
  for (auto _ : state) benchmark::DoNotOptimize(p.Gradient(s.model.weights, &g));
}
BENCHMARK(BM_Gradient)->Unit(benchmark::kMillisecond);

void BM_LmEpochs(benchmark::State& state) {
  Setup s = MakeSetup(6000);
  NarxProblem p(s.model.shape, s.data,
                NarxProblemOptions{.chunk = 128, .threads = static_cast<int>(state.range(0))});
  int epochs = 0;
  for (auto _ : state) {
    Vec w = s.model.weights;
    train::LmOptions o;
    o.max_epochs = 50;
    o.min_grad = 0.0;
    const train::TrainSummary sum = train::TrainLevenbergMarquardt(p, &w, o);
    epochs += sum.epochs;
  }
  state.SetItemsProcessed(epochs);
}
// Arg: threads. items_per_second = LM epochs per second of wall time.
BENCHMARK(BM_LmEpochs)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Closed-loop fine-tuning: RTRL Jacobian (dense) and J^T J, 6000 samples in
// 5 s windows of 1000 samples (200 Hz).
void BM_ClosedLoopNormalEquations(benchmark::State& state) {
  Setup s = MakeSetup(6000);
  std::vector<NarxBlock> blocks;
  const auto us = std::make_shared<const Mat>(s.model.input_scaling.ApplyColumns(s.u));
  const auto ys = std::make_shared<const Mat>(s.model.output_scaling.ApplyColumns(s.y));
  for (int b = 0; b < 6000; b += 1000) blocks.push_back({us, ys, {b, b + 1000}});
  NarxClosedLoopProblem p(s.model, blocks);
  Mat JtJ;
  Vec Jtr;
  for (auto _ : state) benchmark::DoNotOptimize(p.NormalEquations(s.model.weights, &JtJ, &Jtr));
}
BENCHMARK(BM_ClosedLoopNormalEquations)->Unit(benchmark::kMillisecond);

void BM_ClosedLoop(benchmark::State& state) {
  Setup s = MakeSetup(100000);
  for (auto _ : state) {
    const Mat y = EstimateClosedLoop(s.model, s.u);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * s.u.rows());
}
BENCHMARK(BM_ClosedLoop)->Unit(benchmark::kMillisecond);

void BM_StreamingEstimator(benchmark::State& state) {
  Setup s = MakeSetup(100000);
  NarxEstimator est(s.model);
  const Mat ut = s.u.transpose();  // a sample contiguous
  double y[4];
  for (auto _ : state) {
    est.Reset();
    for (long t = 0; t < ut.cols(); ++t) est.Push(ut.col(t).data(), y);
    benchmark::DoNotOptimize(y[0]);
  }
  state.SetItemsProcessed(state.iterations() * ut.cols());
}
BENCHMARK(BM_StreamingEstimator)->Unit(benchmark::kMillisecond);

}  // namespace
