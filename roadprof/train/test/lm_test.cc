#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/train/test/test_problems.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {
namespace {

using testing::LinearProblem;
using testing::Misra1a;
using testing::Misra1aInfo;
using testing::Rosenbrock;
using testing::ScriptedProblem;
using testing::Thurber;
using testing::ThurberInfo;
using testing::ToVec;

// Relative error of each parameter against NIST's certified value.
double MaxRelativeError(const Vec& w, const std::vector<double>& certified) {
  double e = 0;
  for (int i = 0; i < w.size(); ++i) {
    e = std::max(e, std::abs(w(i) - certified[i]) / std::abs(certified[i]));
  }
  return e;
}

TEST(LmTest, SolvesMisra1aFromNistStart1) {
  auto problem = Misra1a();
  const auto info = Misra1aInfo();
  Vec w = ToVec(info.start1);
  const TrainSummary s = TrainLevenbergMarquardt(problem, &w, LmOptions{});
  // 4 significant digits asked; LM gets far more on this problem.
  EXPECT_LT(MaxRelativeError(w, info.certified), 1e-7) << w.transpose() << "\n" << s.BriefReport();
  EXPECT_NEAR(s.final_train_error * 14, info.certified_sse, 1e-9 * info.certified_sse);
  EXPECT_TRUE(s.termination == Termination::kMinGradient || s.termination == Termination::kMuMax)
      << s.BriefReport();
  EXPECT_LT(s.epochs, 200);
  EXPECT_EQ(s.history.size(), static_cast<size_t>(s.epochs) + 1);
  EXPECT_EQ(s.best_epoch, s.epochs);
}

TEST(LmTest, SolvesMisra1aFromNistStart2) {
  auto problem = Misra1a();
  const auto info = Misra1aInfo();
  Vec w = ToVec(info.start2);
  const TrainSummary s = TrainLevenbergMarquardt(problem, &w, LmOptions{});
  EXPECT_LT(MaxRelativeError(w, info.certified), 1e-7) << w.transpose() << "\n" << s.BriefReport();
}

TEST(LmTest, SolvesThurberFromBothNistStarts) {
  // Thurber: higher difficulty, observed data, 7-parameter rational model.
  const auto info = ThurberInfo();
  for (const auto& start : {info.start1, info.start2}) {
    auto problem = Thurber();
    Vec w = ToVec(start);
    const TrainSummary s = TrainLevenbergMarquardt(problem, &w, LmOptions{});
    EXPECT_LT(MaxRelativeError(w, info.certified), 1e-6) << w.transpose() << "\n"
                                                         << s.BriefReport();
    EXPECT_NEAR(s.final_train_error * 37, info.certified_sse, 1e-9 * info.certified_sse);
    EXPECT_LT(s.epochs, 100);
  }
}

TEST(LmTest, FirstStepIsTheDampedGaussNewtonStep) {
  Mat a(4, 3);
  a << 1, 2, 0, 0, 1, 3, 2, 0, 1, 1, 1, 1;
  Vec b(4);
  b << 1, -2, 0.5, 3;
  LinearProblem problem(a, b);
  Vec w0(3);
  w0 << 0.3, -0.7, 2.0;
  LmOptions options;
  options.max_epochs = 1;
  options.mu = 0.37;
  Vec w = w0;
  const TrainSummary s = TrainLevenbergMarquardt(problem, &w, options);
  ASSERT_EQ(s.epochs, 1);
  EXPECT_EQ(s.termination, Termination::kMaxEpochs);
  // W_new = W - (J^T J + mu I)^-1 J^T e, solved here by QR, not Cholesky.
  const Vec e = a * w0 - b;
  const Mat damped = a.transpose() * a + 0.37 * Mat::Identity(3, 3);
  const Vec expected = w0 - damped.colPivHouseholderQr().solve(a.transpose() * e);
  EXPECT_LT((w - expected).norm(), 1e-13 * expected.norm()) << w.transpose();
  EXPECT_DOUBLE_EQ(s.history[1].mu, 0.37 * 0.1);
  // Reported gradient norm: ||2 J^T r||_2 / m at the reported weights.
  EXPECT_NEAR(s.history[0].gradient_norm, 2.0 * (a.transpose() * e).norm() / 4, 1e-12);
}

TEST(LmTest, MuSequenceIsTrainlms) {
  // Trials: accept | reject, reject, accept | accept | reject forever.
  ScriptedProblem problem({true, false, false, true, true});
  std::vector<double> seen;
  Vec w = Vec::Zero(1);
  const TrainSummary s =
      TrainLevenbergMarquardt(problem, &w, LmOptions{}, {}, [&](const EpochReport& r) {
        seen.push_back(r.mu);
        return true;
      });
  // Expected, multiplied out the way trainlm does it.
  double mu = 1e-3;
  std::vector<double> expected = {mu};
  mu *= 0.1;  // epoch 1: success at 1e-3
  expected.push_back(mu);
  mu *= 10, mu *= 10, mu *= 0.1;  // epoch 2: two failures, then success
  expected.push_back(mu);
  mu *= 0.1;  // epoch 3: success
  expected.push_back(mu);
  int last_trials = 0;  // epoch 4: failures until mu > mu_max
  while (mu <= 1e10) mu *= 10, ++last_trials;
  expected.push_back(mu);

  EXPECT_EQ(last_trials, 15);
  EXPECT_EQ(problem.trials, 1 + 3 + 1 + last_trials);
  ASSERT_EQ(s.history.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_DOUBLE_EQ(s.history[i].mu, expected[i]) << "epoch " << i;
  }
  ASSERT_EQ(seen.size(), expected.size() - 1);  // the callback sees epochs 1..N
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_DOUBLE_EQ(seen[i], expected[i + 1]);
  EXPECT_EQ(s.termination, Termination::kMuMax);
  EXPECT_GT(s.history.back().mu, 1e10);
  EXPECT_EQ(s.epochs, 4);
  // The failed last epoch leaves the weights of epoch 3.
  EXPECT_DOUBLE_EQ(s.final_train_error, 0.125);
}

TEST(LmTest, StopsWhenMuExceedsASmallMuMax) {
  ScriptedProblem problem({});  // every trial fails
  LmOptions options;
  options.mu_max = 1.0;
  Vec w = Vec::Zero(1);
  const TrainSummary s = TrainLevenbergMarquardt(problem, &w, options);
  EXPECT_EQ(s.termination, Termination::kMuMax);
  EXPECT_EQ(problem.trials, 4);  // 1e-3, 1e-2, 1e-1, 1
  EXPECT_DOUBLE_EQ(s.history.back().mu, 1e-3 * 10 * 10 * 10 * 10);
  EXPECT_EQ(w(0), 0.0);
}

TEST(LmTest, NanValidationNeverCountsAsTheBest) {
  // V: NaN at the start, then 3, 2, NaN, 1, then rising: the best is the 1.
  const std::vector<double> values = {std::nan(""), 3, 2, std::nan(""), 1, 4, 5, 6, 7, 8, 9, 10};
  ScriptedProblem problem(std::vector<bool>(100, true));
  LmOptions options;
  options.max_fail = 3;
  Vec w = Vec::Zero(1);
  int calls = 0;
  const TrainSummary s =
      TrainLevenbergMarquardt(problem, &w, options, [&](const Vec&) { return values.at(calls++); });
  EXPECT_EQ(s.termination, Termination::kValidationStop);
  EXPECT_EQ(s.best_epoch, 4);
  EXPECT_EQ(s.epochs, 7);
  EXPECT_EQ(s.best_validation_error, 1.0);
}

TEST(LmTest, ReachesAGoalOnRosenbrock) {
  Rosenbrock problem;
  Vec w(2);
  w << -1.2, 1.0;
  LmOptions options;
  options.goal = 1e-12;
  const TrainSummary s = TrainLevenbergMarquardt(problem, &w, options);
  EXPECT_EQ(s.termination, Termination::kGoal) << s.BriefReport();
  EXPECT_LE(s.final_train_error, 1e-12);
  EXPECT_NEAR(w(0), 1.0, 1e-5);
  EXPECT_NEAR(w(1), 1.0, 1e-5);
}

}  // namespace
}  // namespace roadprof::train
