#include "roadprof/nn/narx_problem.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"
#include "roadprof/nn/test/test_util.h"

namespace roadprof::nn {
namespace {

// Open-loop problem over one random sequence of a random network.
struct Case {
  NarxModel model;
  NarxRegressors data;
};

Case MakeCase(std::vector<int> din, std::vector<int> dfb, std::vector<int> hidden, Activation act,
              std::uint64_t seed, long n = 157) {
  Case c;
  c.model = testutil::RandomModel(3, 2, din, dfb, hidden, seed, act, 1.3);
  const Mat u = testutil::RandomInput(n, 3, seed + 1);
  const Mat y = testutil::RandomInput(n, 2, seed + 2, -0.1, 0.2);
  AppendRegressors(c.model, u, y, {0, NumUsableSamples(c.model, n)}, &c.data);
  return c;
}

Mat FiniteDifferenceJacobian(NarxProblem& p, const Vec& w) {
  const double h = 1e-5;
  Mat J(p.num_residuals(), p.num_parameters());
  Vec rp, rm;
  for (int j = 0; j < p.num_parameters(); ++j) {
    Vec wp = w, wm = w;
    wp(j) += h;
    wm(j) -= h;
    p.Residuals(wp, &rp);
    p.Residuals(wm, &rm);
    J.col(j) = (rp - rm) / (2 * h);
  }
  return J;
}

class JacobianTest : public ::testing::TestWithParam<int> {};

TEST_P(JacobianTest, EqualsFiniteDifferencesOnRandomNetworksWithDelays) {
  const int k = GetParam();
  const std::vector<std::vector<int>> dins = {{0, 1, 2}, {-2, 0, 3}, {1}, {-1, 0, 1, 2}};
  const std::vector<std::vector<int>> dfbs = {{1, 2}, {1, 3}, {2}, {}};
  const std::vector<std::vector<int>> hids = {{6, 6}, {4}, {3, 5, 2}, {5}};
  const Activation acts[] = {Activation::kTanh, Activation::kLogistic, Activation::kTanh,
                             Activation::kLogistic};
  Case c = MakeCase(dins[k], dfbs[k], hids[k], acts[k], 100 + k);
  // Chunk 16 with m not a multiple exercises partial chunks.
  NarxProblem p(c.model.shape, c.data, 16);
  Mat J;
  p.Jacobian(c.model.weights, &J);
  const Mat Jfd = FiniteDifferenceJacobian(p, c.model.weights);
  ASSERT_EQ(J.rows(), p.num_residuals());
  const double rel = (J - Jfd).norm() / Jfd.norm();
  EXPECT_LT(rel, 1e-6) << "case " << k;
  // And entrywise, relative to the column scale.
  for (int j = 0; j < J.cols(); ++j)
    EXPECT_LT((J.col(j) - Jfd.col(j)).norm(), 1e-6 * (Jfd.col(j).norm() + 1e-8)) << "col " << j;

  // Normal equations and gradient agree with the dense Jacobian.
  Vec r;
  const double e = p.Residuals(c.model.weights, &r);
  EXPECT_NEAR(e, r.squaredNorm(), 1e-12 * e);
  Mat JtJ;
  Vec Jtr, g;
  const double e2 = p.NormalEquations(c.model.weights, &JtJ, &Jtr);
  EXPECT_NEAR(e2, e, 1e-12 * e);
  const Mat ref = J.transpose() * J;
  EXPECT_LT((JtJ - ref).norm(), 1e-12 * ref.norm());
  EXPECT_LT((Jtr - J.transpose() * r).norm(), 1e-12 * (J.transpose() * r).norm());
  const double e3 = p.Gradient(c.model.weights, &g);
  EXPECT_NEAR(e3, e, 1e-12 * e);
  EXPECT_LT((g - 2.0 * J.transpose() * r).norm(), 1e-12 * g.norm());
}

INSTANTIATE_TEST_SUITE_P(RandomNetworks, JacobianTest, ::testing::Range(0, 4));

// Threads: the slabs' partial sums are added in a fixed order, so
// E, J^T J, J^T r and the gradient are bit-identical for any thread count,
// and they match the dense J to round-off. 25 network inputs give 351 input
// pairs on the first block, more than one Q panel (kQPanelColumns).
TEST(NarxProblemTest, NormalEquationsAreIdenticalForAnyThreadCount) {
  Case c = MakeCase({-3, -2, -1, 0, 1, 2, 3}, {1, 2}, {5, 4}, Activation::kTanh, 7, 3000);
  ASSERT_EQ(c.model.shape.num_inputs(), 25);
  ASSERT_GT((c.model.shape.num_inputs() + 1) * (c.model.shape.num_inputs() + 2) / 2,
            kQPanelColumns);
  Mat JtJ1, J;
  Vec Jtr1, g1, r1;
  NarxProblem one(c.model.shape, c.data, NarxProblemOptions{.chunk = 37, .threads = 1});
  ASSERT_GT(one.num_samples(), kNarxSlabs * 37);  // every slab has chunks
  const double e1 = one.NormalEquations(c.model.weights, &JtJ1, &Jtr1);
  const double eg1 = one.Gradient(c.model.weights, &g1);
  const double er1 = one.Residuals(c.model.weights, &r1);
  for (int threads : {2, 3, 5}) {
    NarxProblem p(c.model.shape, c.data, NarxProblemOptions{.chunk = 37, .threads = threads});
    EXPECT_EQ(p.threads(), threads);
    Mat JtJ;
    Vec Jtr, g, r;
    EXPECT_EQ(p.NormalEquations(c.model.weights, &JtJ, &Jtr), e1) << threads;
    EXPECT_TRUE(JtJ == JtJ1) << threads;
    EXPECT_TRUE(Jtr == Jtr1) << threads;
    EXPECT_EQ(p.Gradient(c.model.weights, &g), eg1) << threads;
    EXPECT_TRUE(g == g1) << threads;
    EXPECT_EQ(p.Residuals(c.model.weights, &r), er1) << threads;
    EXPECT_TRUE(r == r1) << threads;
  }
  one.Jacobian(c.model.weights, &J);
  const Mat ref = J.transpose() * J;
  EXPECT_LT((JtJ1 - ref).norm(), 1e-12 * ref.norm());
  EXPECT_LT((Jtr1 - J.transpose() * r1).norm(), 1e-12 * (J.transpose() * r1).norm());
  EXPECT_NEAR(e1, r1.squaredNorm(), 1e-12 * e1);
  // 0 threads: one per hardware thread, at least 1, at most one per slab.
  NarxProblem all(c.model.shape, c.data, NarxProblemOptions{.threads = 0});
  EXPECT_GE(all.threads(), 1);
  EXPECT_LE(all.threads(), kNarxSlabs);
}

// Rows gathered a chunk at a time from the scaled sequences are the rows
// AppendRegressors materialises, in the same order, so every sum is the same.
TEST(NarxProblemTest, RowsGatheredFromBlocksEqualMaterialisedRows) {
  const NarxModel m =
      testutil::RandomModel(3, 2, {-2, 0, 1}, {1, 3}, {4, 3}, 21, Activation::kTanh, 1.1);
  const Mat u1 = testutil::RandomInput(700, 3, 22), y1 = testutil::RandomInput(700, 2, 23);
  const Mat u2 = testutil::RandomInput(300, 3, 24), y2 = testutil::RandomInput(300, 2, 25);
  const auto su1 = std::make_shared<const Mat>(m.input_scaling.ApplyColumns(u1));
  const auto sy1 = std::make_shared<const Mat>(m.output_scaling.ApplyColumns(y1));
  const auto su2 = std::make_shared<const Mat>(m.input_scaling.ApplyColumns(u2));
  const auto sy2 = std::make_shared<const Mat>(m.output_scaling.ApplyColumns(y2));
  const int n2 = NumUsableSamples(m, 300);
  // Chunks of 29 straddle the blocks; one block is empty.
  const std::vector<NarxBlock> blocks = {
      {su1, sy1, {0, 410}}, {su1, sy1, {500, 500}}, {su1, sy1, {520, 600}}, {su2, sy2, {0, n2}}};
  NarxRegressors rows;
  AppendRegressors(m, u1, y1, {0, 410}, &rows);
  AppendRegressors(m, u1, y1, {520, 600}, &rows);
  AppendRegressors(m, u2, y2, {0, n2}, &rows);
  for (int threads : {1, 2}) {
    const NarxProblemOptions o{.chunk = 29, .threads = threads};
    NarxProblem gathered(m, blocks, o), materialised(m.shape, rows, o);
    ASSERT_EQ(gathered.num_samples(), rows.rows());
    Mat A, B;
    Vec a, b, ra, rb;
    EXPECT_EQ(gathered.NormalEquations(m.weights, &A, &a),
              materialised.NormalEquations(m.weights, &B, &b));
    EXPECT_TRUE(A == B);
    EXPECT_TRUE(a == b);
    EXPECT_EQ(gathered.Residuals(m.weights, &ra), materialised.Residuals(m.weights, &rb));
    EXPECT_TRUE(ra == rb);
    const NarxRegressors s = gathered.SampleRows(100);
    const int k = rows.rows() / 100;
    ASSERT_EQ(s.rows(), (rows.rows() + k - 1) / k);
    for (int i = 0; i < s.rows(); ++i) {
      EXPECT_TRUE(s.z.row(i) == rows.z.row(i * k)) << i;
      EXPECT_TRUE(s.t.row(i) == rows.t.row(i * k)) << i;
    }
  }
  // A range past the sequence's usable samples is refused.
  EXPECT_THROW(NarxProblem(m, {{su2, sy2, {0, n2 + 1}}}, NarxProblemOptions{}), InternalError);
}

TEST(NarxProblemTest, OptionsAreValidated) {
  Case c = MakeCase({0, 1}, {1}, {3}, Activation::kTanh, 9, 40);
  EXPECT_THROW(NarxProblem(c.model.shape, c.data, NarxProblemOptions{.threads = -1}), InputError);
  EXPECT_THROW(
      NarxProblem(c.model.shape, c.data, NarxProblemOptions{.threads = kMaxTrainThreads + 1}),
      InputError);
  EXPECT_THROW(NarxProblem(c.model.shape, c.data, NarxProblemOptions{.chunk = 0}), InputError);
  // A tiny problem uses no more threads than it has slabs.
  NarxProblem p(c.model.shape, c.data, NarxProblemOptions{.chunk = 128, .threads = 8});
  EXPECT_EQ(p.threads(), 1);
}

TEST(NarxProblemTest, RegressorsFollowTheDelayLayout) {
  NarxModel m = testutil::RandomModel(2, 1, {-1, 0, 2}, {1, 3}, {3}, 5);
  m.input_scaling = MinMaxScaling::Identity(2);
  m.output_scaling = MinMaxScaling::Identity(1);
  const long n = 10;
  Mat u(n, 2), y(n, 1);
  for (long t = 0; t < n; ++t) {
    u(t, 0) = 0.01 * t;
    u(t, 1) = -0.01 * t;
    y(t, 0) = 0.05 * t;
  }
  EXPECT_EQ(m.history(), 3);
  EXPECT_EQ(m.lookahead(), 1);
  ASSERT_EQ(NumUsableSamples(m, n), 6);  // t = 3 .. 8
  NarxRegressors d;
  AppendRegressors(m, u, y, {1, 3}, &d);  // t = 4, 5
  ASSERT_EQ(d.rows(), 2);
  // t = 4: u(5), u(4), u(2), y(3), y(1).
  const Vec expect = (Vec(8) << 0.05, -0.05, 0.04, -0.04, 0.02, -0.02, 0.15, 0.05).finished();
  EXPECT_LT((d.z.row(0).transpose() - expect).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(d.t(0, 0), 0.20);
  EXPECT_DOUBLE_EQ(d.t(1, 0), 0.25);
}

}  // namespace
}  // namespace roadprof::nn

#include "roadprof/nn/narx_closed_problem.h"

namespace roadprof::nn {
namespace {

TEST(NarxClosedLoopProblemTest, RecurrentJacobianEqualsFiniteDifferences) {
  for (int k = 0; k < 2; ++k) {
    const NarxModel m = testutil::RandomModel(
        3, 2, k ? std::vector<int>{-1, 0, 2} : std::vector<int>{0, 1}, {1, 3},
        k ? std::vector<int>{4, 3} : std::vector<int>{5}, 60 + k, Activation::kTanh, 1.2);
    const long n = 90;
    const Mat us = m.input_scaling.ApplyColumns(testutil::RandomInput(n, 3, 61 + k));
    const Mat ys = m.output_scaling.ApplyColumns(testutil::RandomInput(n, 2, 62 + k, -0.1, 0.2));
    const auto pu = std::make_shared<const Mat>(us), py = std::make_shared<const Mat>(ys);
    std::vector<NarxBlock> blocks = {{pu, py, {0, 40}}, {pu, py, {50, 80}}};
    NarxClosedLoopProblem p(m, blocks);
    Mat J;
    p.Jacobian(m.weights, &J);
    const double h = 1e-5;
    Mat Jfd(p.num_residuals(), p.num_parameters());
    Vec rp, rm;
    for (int j = 0; j < p.num_parameters(); ++j) {
      Vec wp = m.weights, wm = m.weights;
      wp(j) += h;
      wm(j) -= h;
      p.Residuals(wp, &rp);
      p.Residuals(wm, &rm);
      Jfd.col(j) = (rp - rm) / (2 * h);
    }
    EXPECT_LT((J - Jfd).norm() / Jfd.norm(), 1e-6) << "case " << k;
    // The normal equations and gradient, accumulated a block at a time
    // (J never held whole), agree with the whole J.
    {
      Vec r0, Jtr, g;
      const double e0 = p.Residuals(m.weights, &r0);
      Mat JtJ;
      EXPECT_NEAR(p.NormalEquations(m.weights, &JtJ, &Jtr), e0, 1e-12 * e0);
      const Mat ref = J.transpose() * J;
      EXPECT_LT((JtJ - ref).norm(), 1e-12 * ref.norm()) << "case " << k;
      EXPECT_LT((Jtr - J.transpose() * r0).norm(), 1e-12 * (J.transpose() * r0).norm());
      EXPECT_NEAR(p.Gradient(m.weights, &g), e0, 1e-12 * e0);
      EXPECT_LT((g - 2.0 * J.transpose() * r0).norm(), 1e-12 * g.norm());
    }
    // The closed-loop residuals of a block equal a closed-loop run started
    // from the true initial states: the first residual equals the open loop's.
    Vec r;
    p.Residuals(m.weights, &r);
    NarxRegressors d;
    AppendRegressors(m, m.input_scaling.InvertColumns(us), m.output_scaling.InvertColumns(ys),
                     {0, 40}, &d);
    NarxProblem open(m.shape, d);
    Vec ro;
    open.Residuals(m.weights, &ro);
    EXPECT_NEAR(r(0), ro(0), 1e-12);
    EXPECT_NEAR(r(1), ro(1), 1e-12);
    EXPECT_GT((r.head(80) - ro).norm(), 1e-6);  // later samples differ: own outputs fed back
  }
}

}  // namespace
}  // namespace roadprof::nn
