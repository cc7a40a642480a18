#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/train/test/test_problems.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {
namespace {

using testing::Misra1a;
using testing::Misra1aInfo;
using testing::Rosenbrock;
using testing::Thurber;
using testing::ThurberInfo;
using testing::ToVec;

TEST(BfgsTest, EveryEpochDecreasesTheErrorOnRosenbrock) {
  Rosenbrock problem;
  Vec w(2);
  w << -1.2, 1.0;
  BfgsOptions options;
  options.min_grad = 1e-10;
  const TrainSummary s = TrainBfgs(problem, &w, options);
  EXPECT_EQ(s.termination, Termination::kMinGradient) << s.BriefReport();
  EXPECT_NEAR(w(0), 1.0, 1e-6) << s.BriefReport();
  EXPECT_NEAR(w(1), 1.0, 1e-6);
  EXPECT_LT(s.epochs, 100);
  EXPECT_EQ(s.algorithm, "bfgs");
  EXPECT_EQ(s.history.size(), static_cast<size_t>(s.epochs) + 1);
  for (size_t i = 1; i < s.history.size(); ++i) {
    EXPECT_LT(s.history[i].train_error, s.history[i - 1].train_error);  // Armijo: decrease
    EXPECT_EQ(s.history[i].mu, 0.0);
  }
}

TEST(BfgsTest, SolvesMisra1aFromNistStart1) {
  auto problem = Misra1a();
  const auto info = Misra1aInfo();
  Vec w = ToVec(info.start1);
  BfgsOptions options;
  options.min_grad = 0;
  const TrainSummary s = TrainBfgs(problem, &w, options);
  SCOPED_TRACE(s.BriefReport());
  // The Wolfe line search's expansion copes with the 5 decades between b1
  // and b2; BFGS then runs into roundoff (no Armijo decrease left).
  EXPECT_NEAR(w(0), info.certified[0], 1e-7 * info.certified[0]) << w.transpose();
  EXPECT_NEAR(w(1), info.certified[1], 1e-7 * info.certified[1]);
  EXPECT_NEAR(s.final_train_error * 14, info.certified_sse, 1e-9 * info.certified_sse);
  EXPECT_EQ(s.termination, Termination::kNoProgress);
  EXPECT_LT(s.epochs, 200);
}

TEST(BfgsTest, SolvesThurberFromNistStart1) {
  auto problem = Thurber();
  const auto info = ThurberInfo();
  Vec w = ToVec(info.start1);
  const TrainSummary s = TrainBfgs(problem, &w, BfgsOptions{});
  SCOPED_TRACE(s.BriefReport());
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(w(i), info.certified[i], 1e-6 * info.certified[i]);
  EXPECT_NEAR(s.final_train_error * 37, info.certified_sse, 1e-9 * info.certified_sse);
}

}  // namespace
}  // namespace roadprof::train
