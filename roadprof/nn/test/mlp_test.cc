#include "roadprof/nn/mlp.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"
#include "roadprof/nn/delays.h"

namespace roadprof::nn {
namespace {

TEST(DelaysTest, ParsesRangesListsAndLookAhead) {
  EXPECT_EQ(ParseDelays("0:2", "d"), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(ParseDelays("1:2", "d"), (std::vector<int>{1, 2}));
  EXPECT_EQ(ParseDelays("1,3,5", "d"), (std::vector<int>{1, 3, 5}));
  EXPECT_EQ(ParseDelays("-2:0", "d"), (std::vector<int>{-2, -1, 0}));
  EXPECT_EQ(ParseDelays("0:2:6", "d"), (std::vector<int>{0, 2, 4, 6}));
  EXPECT_TRUE(ParseDelays("none", "d").empty());
  EXPECT_EQ(ParseDelays("5, 0,2:3", "d"), (std::vector<int>{0, 2, 3, 5}));
  EXPECT_EQ(FormatDelays({0, 1, 2}), "0:2");
  EXPECT_EQ(FormatDelays({1, 3, 5}), "1,3,5");
}

TEST(DelaysTest, RefusesMalformedLists) {
  for (const char* bad : {"", "a", "1:", ":2", "2:1", "1,,2", "1,1", "0:0:3", "1.5"}) {
    try {
      ParseDelays(bad, "input-delays");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().field, "input-delays") << bad;
    }
  }
}

// u(t) = (t, -t), y(t) = 10 t: every regressor entry names its sample.
TEST(DelaysTest, LayoutPlacesEachDelayAndFillsFromHistories) {
  const DelayLayout layout(2, 1, {-1, 0, 2}, {1, 3});
  EXPECT_EQ(layout.width(), 8);
  EXPECT_EQ(layout.input_width(), 6);
  EXPECT_EQ(layout.input_position(2), 4);
  EXPECT_EQ(layout.feedback_position(1), 7);
  const long n = 10;
  Mat u(n, 2), y(n, 1);
  for (long t = 0; t < n; ++t) {
    u.row(t) << t, -t;
    y(t, 0) = 10.0 * t;
  }
  Vec z(8);
  layout.Fill(
      5, [&](long tau, auto seg) { seg = u.row(tau).transpose(); },
      [&](long tau, auto seg) { seg = y.row(tau).transpose(); }, z.data());
  // t = 5: u(6), u(5), u(3), y(4), y(2).
  EXPECT_EQ(z, (Vec(8) << 6, -6, 5, -5, 3, -3, 40, 20).finished());
  // FillRows: the same regressors, a row per sample, at the row asked for.
  Mat rows = Mat::Zero(4, 8);
  layout.FillRows(u, y, 4, 2, &rows, 1);  // t = 4, 5 into rows 1, 2
  EXPECT_EQ(Vec(rows.row(2).transpose()), z);
  EXPECT_EQ(rows(1, 0), 5.0);
  EXPECT_EQ(rows.row(0).squaredNorm() + rows.row(3).squaredNorm(), 0.0);
}

// The batch form and the one-sample form of MlpPass compute the same
// network (to round-off), and the Jacobian rows and the input gradient are
// the derivatives of its outputs.
TEST(MlpTest, PassFormsAgreeAndDifferentiateTheNetwork) {
  const MlpShape shape(
      3, {{5, Activation::kTanh}, {4, Activation::kLogistic}, {2, Activation::kLinear}});
  Rng rng(3);
  Vec w;
  InitNguyenWidrow(shape, rng, &w);
  const int c = 3;
  Mat x(c, 3);
  for (int i = 0; i < x.size(); ++i) x(i) = rng.Uniform(-1, 1);
  MlpPass batch(shape, 8), one(shape, 1);
  batch.inputs().topLeftCorner(c, 3) = x;
  batch.Forward(w.data(), c);
  batch.Backward(w.data(), c);
  const Mat e = Mat::Random(c, 2);
  batch.BackwardWeighted(w.data(), e, c);
  const Mat weighted = batch.weighted(0).topRows(c);
  batch.CombineDeltas(e, c);
  EXPECT_LT((batch.weighted(0).topRows(c) - weighted).norm(), 1e-13);
  const auto output = [&](const Vec& wv, const Vec& xv, int o) {
    MlpPass p(shape, 1);
    p.inputs().leftCols(3) = xv.transpose();
    p.ForwardSample(wv.data(), false);
    return p.output()[o];
  };
  Mat J(1, shape.num_parameters()), Jb(1, shape.num_parameters());
  Vec g(3);
  for (int i = 0; i < c; ++i) {
    one.inputs().leftCols(3) = x.row(i);
    one.ForwardSample(w.data(), true);
    for (int o = 0; o < 2; ++o) {
      EXPECT_NEAR(one.output()[o], batch.abar(3)(i, o), 1e-14);
      one.BackwardSample(w.data(), o);
      one.JacobianRow(0, o, &J, 0);
      batch.JacobianRow(i, o, &Jb, 0);
      EXPECT_LT((J - Jb).norm(), 1e-14);
      one.InputGradientSample(w.data(), o, &g);
      const double h = 1e-6;
      for (int k = 0; k < shape.num_parameters(); k += 7) {
        Vec wp = w, wm = w;
        wp(k) += h;
        wm(k) -= h;
        const Vec xi = x.row(i).transpose();
        EXPECT_NEAR(J(0, k), (output(wp, xi, o) - output(wm, xi, o)) / (2 * h), 1e-8);
      }
      for (int k = 0; k < 3; ++k) {
        Vec xp = x.row(i).transpose(), xm = xp;
        xp(k) += h;
        xm(k) -= h;
        EXPECT_NEAR(g(k), (output(w, xp, o) - output(w, xm, o)) / (2 * h), 1e-8);
      }
    }
  }
  // The one-sample form reads row 0 as a vector: only a pass of one sample.
  EXPECT_THROW(batch.ForwardSample(w.data(), false), InternalError);
}

TEST(MlpTest, LayoutAndForwardMatchTheFormula) {
  const MlpShape shape(
      3, {{4, Activation::kTanh}, {2, Activation::kLogistic}, {1, Activation::kLinear}});
  EXPECT_EQ(shape.num_parameters(), 4 * 4 + 2 * 5 + 1 * 3);
  EXPECT_EQ(shape.offset(1), 16);
  Rng rng(3);
  Vec w(shape.num_parameters());
  for (int i = 0; i < w.size(); ++i) w(i) = rng.Uniform(-1, 1);
  const Vec x = (Vec(3) << 0.3, -0.5, 0.9).finished();
  // By hand: W(i, j) = w[off + j * S + i], b at column R.
  Mat W0(4, 3), W1(2, 4), W2(1, 2);
  Vec b0(4), b1(2), b2(1);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) W0(i, j) = w(j * 4 + i);
    b0(i) = w(12 + i);
  }
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 4; ++j) W1(i, j) = w(16 + j * 2 + i);
    b1(i) = w(16 + 8 + i);
  }
  W2 << w(26), w(27);
  b2 << w(28);
  const Vec a0 = (W0 * x + b0).array().tanh().matrix();
  const Vec a1 = (1.0 / (1.0 + (-(W1 * a0 + b1)).array().exp())).matrix();
  const Vec y = W2 * a1 + b2;
  MlpForward f(shape);
  double out = 0;
  f.Run(w.data(), x.data(), &out);
  EXPECT_NEAR(out, y(0), 1e-14);
}

TEST(MlpTest, NguyenWidrowIsSeededAndSpreadsTheActiveRegion) {
  const MlpShape shape(5, {{8, Activation::kTanh}, {3, Activation::kLinear}});
  Rng a(7), b(7), c(8);
  Vec wa, wb, wc;
  InitNguyenWidrow(shape, a, &wa);
  InitNguyenWidrow(shape, b, &wb);
  InitNguyenWidrow(shape, c, &wc);
  EXPECT_EQ(wa, wb);
  EXPECT_NE(wa, wc);
  // Row norms of the first layer: 2 * 0.7 * S^(1/R) (active region [-2, 2]).
  const auto l0 = shape.Layer(wa.data(), 0);
  const double beta = 2.0 * 0.7 * std::pow(8.0, 1.0 / 5.0);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(l0.row(i).leftCols(5).norm(), beta, 1e-12);
  // Biases spread from -beta to +beta in magnitude.
  EXPECT_NEAR(std::abs(l0(0, 5)), beta, 1e-12);
  EXPECT_NEAR(std::abs(l0(7, 5)), beta, 1e-12);
  const auto l1 = shape.Layer(wa.data(), 1);
  EXPECT_LE(l1.cwiseAbs().maxCoeff(), 1.0);
}

}  // namespace
}  // namespace roadprof::nn
