#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/train/test/test_problems.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {
namespace {

using testing::Misra1a;
using testing::Misra1aInfo;
using testing::ScaledProblem;
using testing::Thurber;
using testing::ThurberInfo;
using testing::ToVec;

TEST(ScgTest, SolvesMisra1aInScaledParameters) {
  // SCG is not scale invariant: in Misra1a's own parameters (b1 ~ 240,
  // b2 ~ 5e-4) the finite-difference curvature step sigma / |p| is half of
  // b2. In units of the start values it converges.
  auto misra = Misra1a();
  const auto info = Misra1aInfo();
  const Vec scale = ToVec(info.start1);
  ScaledProblem problem(misra, scale);
  Vec u = Vec::Ones(2);
  ScgOptions options;
  options.min_grad = 0;
  const TrainSummary s = TrainScg(problem, &u, options);
  SCOPED_TRACE(s.BriefReport());
  const Vec b = scale.cwiseProduct(u);
  EXPECT_NEAR(b(0), info.certified[0], 1e-7 * info.certified[0]);
  EXPECT_NEAR(b(1), info.certified[1], 1e-7 * info.certified[1]);
  EXPECT_EQ(s.termination, Termination::kNoProgress);
}

TEST(ScgTest, UnscaledMisra1aIsReducedThenStopsWithNoProgress) {
  auto problem = Misra1a();
  Vec w = ToVec(Misra1aInfo().start1);
  const TrainSummary s = TrainScg(problem, &w, ScgOptions{});
  SCOPED_TRACE(s.BriefReport());
  // Measured (deterministic problem, no seed): final/initial 0.0018 after 20
  // epochs; thresholds 0.01 and 1000 leave 5x and 50x for other CPUs.
  EXPECT_LT(s.final_train_error, s.initial_train_error / 100);
  EXPECT_EQ(s.termination, Termination::kNoProgress);
  EXPECT_LT(s.epochs, 1000);
}

TEST(ScgTest, SolvesThurberInScaledParametersAndReducesItUnscaled) {
  const auto info = ThurberInfo();
  const Vec scale = ToVec(info.start1);
  {
    auto thurber = Thurber();
    ScaledProblem problem(thurber, scale);
    Vec u = Vec::Ones(7);
    ScgOptions options;
    options.min_grad = 0;
    options.max_epochs = 5000;
    const TrainSummary s = TrainScg(problem, &u, options);
    SCOPED_TRACE(s.BriefReport());
    const Vec b = scale.cwiseProduct(u);
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(b(i), info.certified[i], 1e-4 * info.certified[i]);
    EXPECT_NEAR(s.final_train_error * 37, info.certified_sse, 1e-6 * info.certified_sse);
  }
  {
    // Unscaled (b1 ~ 1e3, b7 ~ 5e-2): slow, but E falls strongly.
    auto problem = Thurber();
    Vec w = scale;
    ScgOptions options;
    options.max_epochs = 2000;
    const TrainSummary s = TrainScg(problem, &w, options);
    SCOPED_TRACE(s.BriefReport());
    EXPECT_EQ(s.termination, Termination::kMaxEpochs);
    // Measured: final/initial 0.0020 (threshold 0.01: 5x margin).
    EXPECT_LT(s.final_train_error, s.initial_train_error / 100);
  }
}

}  // namespace
}  // namespace roadprof::train
