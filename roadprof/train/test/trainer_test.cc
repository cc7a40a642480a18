// What trainer.h promises of every trainer, as typed tests run for LM, BFGS
// and SCG alike: the shared stopping rules, early stopping with the
// best-validation weights, option and weight checks, no allocation in the
// epochs, and the NIST problems all three solve. Each trainer's own
// behaviour is in lm_test.cc, bfgs_test.cc and scg_test.cc.
#include "roadprof/train/trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/testing/allocation_counter.h"
#include "roadprof/train/test/test_problems.h"

namespace roadprof::train {
namespace {

using testing::LinearProblem;
using testing::LyingRosenbrock;
using testing::Mgh09;
using testing::Mgh09Info;
using testing::Misra1a;
using testing::Misra1aInfo;
using testing::Rosenbrock;
using testing::ToVec;

// Each trainer with its options and what its tests need to know of it.
struct Lm {
  using Options = LmOptions;
  static constexpr const char* kName = "lm";
  static constexpr double kMgh09Tolerance = 1e-6;  // relative, per parameter
  static void SpoilOwnOption(Options& o) { o.mu_inc = 0.5; }
  static TrainSummary Train(LeastSquaresProblem& p, Vec* w, const Options& o,
                            const ValidationFunction& v = {}, const EpochCallback& c = {}) {
    return TrainLevenbergMarquardt(p, w, o, v, c);
  }
};
struct Bfgs {
  using Options = BfgsOptions;
  static constexpr const char* kName = "bfgs";
  static constexpr double kMgh09Tolerance = 1e-6;
  static void SpoilOwnOption(Options& o) { o.wolfe_c2 = 1.0; }
  static TrainSummary Train(LeastSquaresProblem& p, Vec* w, const Options& o,
                            const ValidationFunction& v = {}, const EpochCallback& c = {}) {
    return TrainBfgs(p, w, o, v, c);
  }
};
struct Scg {
  using Options = ScgOptions;
  static constexpr const char* kName = "scg";
  static constexpr double kMgh09Tolerance = 1e-5;  // SCG is not scale invariant
  static void SpoilOwnOption(Options& o) { o.sigma = 0; }
  static TrainSummary Train(LeastSquaresProblem& p, Vec* w, const Options& o,
                            const ValidationFunction& v = {}, const EpochCallback& c = {}) {
    return TrainScg(p, w, o, v, c);
  }
};

template <typename T>
class TrainerTest : public ::testing::Test {};
using Trainers = ::testing::Types<Lm, Bfgs, Scg>;
TYPED_TEST_SUITE(TrainerTest, Trainers);

// The trainers that step along the gradient (LM solves the normal equations).
template <typename T>
class GradientTrainerTest : public ::testing::Test {};
using GradientTrainers = ::testing::Types<Bfgs, Scg>;
TYPED_TEST_SUITE(GradientTrainerTest, GradientTrainers);

Vec RosenbrockStart() {
  Vec w(2);
  w << -1.2, 1.0;
  return w;
}

TYPED_TEST(TrainerTest, MinimisesRosenbrock) {
  Rosenbrock problem;
  Vec w = RosenbrockStart();
  typename TypeParam::Options options;
  options.min_grad = 1e-10;
  const TrainSummary s = TypeParam::Train(problem, &w, options);
  SCOPED_TRACE(s.BriefReport());
  EXPECT_EQ(s.algorithm, TypeParam::kName);
  EXPECT_NEAR(w(0), 1.0, 1e-6);
  EXPECT_NEAR(w(1), 1.0, 1e-6);
  EXPECT_NE(s.termination, Termination::kMaxEpochs);
  EXPECT_EQ(s.history.size(), static_cast<size_t>(s.epochs) + 1);
  for (size_t i = 1; i < s.history.size(); ++i)
    EXPECT_LE(s.history[i].train_error, s.history[i - 1].train_error) << "epoch " << i;
}

TYPED_TEST(TrainerTest, SolvesMgh09FromBothNistStarts) {
  // MGH09 is of NIST's higher difficulty; start 1 is far out (b = 25, 39,
  // 41.5, 39) with a local minimum at infinity nearby. min_grad = 0: each
  // trainer runs until it can no longer improve (MATLAB's absolute 1e-7
  // stops LM at 5e-4 relative error on this small-residual problem).
  const auto info = Mgh09Info();
  for (const auto& start : {info.start1, info.start2}) {
    auto problem = Mgh09();
    Vec w = ToVec(start);
    typename TypeParam::Options options;
    options.min_grad = 0;
    options.max_epochs = 20000;
    const TrainSummary s = TypeParam::Train(problem, &w, options);
    SCOPED_TRACE(s.BriefReport());
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(w(i), info.certified[i], TypeParam::kMgh09Tolerance * info.certified[i]);
    EXPECT_NEAR(s.final_train_error * 11, info.certified_sse, 1e-9 * info.certified_sse);
    EXPECT_NE(s.termination, Termination::kMaxEpochs);
  }
}

// Validation error of the c-th call (c = 0 at the start weights):
// falls until call k, then rises.
struct VShaped {
  int k;
  int calls = 0;
  std::map<int, Vec> weights;  // by call number
  double operator()(const Vec& w) {
    weights[calls] = w;
    const double c = calls++;
    return 1.0 + (c - k) * (c - k);
  }
};

TYPED_TEST(TrainerTest, EarlyStoppingReturnsTheBestValidationWeights) {
  for (int k : {0, 1, 5}) {
    for (int max_fail : {1, 3, 6}) {
      SCOPED_TRACE("k " + std::to_string(k) + " max_fail " + std::to_string(max_fail));
      auto problem = Misra1a();  // no trainer is done with it in 11 epochs
      Vec w = ToVec(Misra1aInfo().start1);
      VShaped v{k, 0, {}};
      typename TypeParam::Options options;
      options.max_fail = max_fail;
      const TrainSummary s =
          TypeParam::Train(problem, &w, options, [&](const Vec& x) { return v(x); });
      EXPECT_EQ(s.termination, Termination::kValidationStop) << s.BriefReport();
      EXPECT_EQ(s.epochs, k + max_fail);
      EXPECT_EQ(v.calls, s.epochs + 1);  // once per epoch, epoch 0 included
      EXPECT_EQ(s.best_epoch, k);
      EXPECT_EQ(w, v.weights.at(k));
      EXPECT_DOUBLE_EQ(s.best_validation_error, 1.0);
      EXPECT_DOUBLE_EQ(s.final_train_error, s.history[static_cast<size_t>(k)].train_error);
      EXPECT_NE(s.BriefReport().find("validation stop (" + std::to_string(max_fail) + " fails)"),
                std::string::npos)
          << s.BriefReport();
    }
  }
}

TYPED_TEST(TrainerTest, WithValidationReturnsBestWeightsAtAnyTermination) {
  auto problem = Misra1a();
  Vec w = ToVec(Misra1aInfo().start1);
  VShaped v{2, 0, {}};
  typename TypeParam::Options options;
  options.max_epochs = 4;  // stops before max_fail rises
  const TrainSummary s = TypeParam::Train(problem, &w, options, [&](const Vec& x) { return v(x); });
  EXPECT_EQ(s.termination, Termination::kMaxEpochs);
  EXPECT_EQ(s.epochs, 4);
  EXPECT_EQ(s.best_epoch, 2);
  EXPECT_EQ(w, v.weights.at(2));
}

TYPED_TEST(TrainerTest, UserStopMaxEpochsTimeLimitAndGoalAtTheStart) {
  using Options = typename TypeParam::Options;
  {
    auto problem = Misra1a();
    Vec w = ToVec(Misra1aInfo().start1);
    int calls = 0;
    const TrainSummary s = TypeParam::Train(problem, &w, Options{}, {}, [&](const EpochReport& r) {
      EXPECT_EQ(r.epoch, ++calls);
      EXPECT_LT(r.validation_error, 0);
      return r.epoch < 3;
    });
    EXPECT_EQ(s.termination, Termination::kUserStop);
    EXPECT_EQ(s.epochs, 3);
  }
  {
    auto problem = Misra1a();
    Vec w = ToVec(Misra1aInfo().start1);
    Options options;
    options.max_epochs = 2;
    const TrainSummary s = TypeParam::Train(problem, &w, options);
    EXPECT_EQ(s.termination, Termination::kMaxEpochs);
    EXPECT_EQ(s.history.size(), 3u);
    EXPECT_LT(s.final_train_error, s.initial_train_error);
  }
  {
    auto problem = Misra1a();
    Vec w = ToVec(Misra1aInfo().start1);
    Options options;
    options.time_limit_s = 1e-12;
    const TrainSummary s = TypeParam::Train(problem, &w, options);
    EXPECT_EQ(s.termination, Termination::kTimeLimit);
    EXPECT_EQ(s.epochs, 1);
  }
  {
    // Already at the minimum of a linear problem: zero error at epoch 0.
    Mat a = Mat::Identity(2, 2);
    Vec b(2);
    b << 1, 2;
    LinearProblem problem(a, b);
    Vec w = b;
    const TrainSummary s = TypeParam::Train(problem, &w, Options{});
    EXPECT_EQ(s.termination, Termination::kGoal);
    EXPECT_EQ(s.epochs, 0);
  }
}

TYPED_TEST(TrainerTest, BriefReportIsOneInformativeLine) {
  auto problem = Misra1a();
  Vec w = ToVec(Misra1aInfo().start1);
  typename TypeParam::Options options;
  options.max_epochs = 5;
  const TrainSummary s = TypeParam::Train(problem, &w, options);
  const std::string line = s.BriefReport();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.rfind(std::string(TypeParam::kName) + ": 5 epochs, maximum epochs, train mse ", 0),
            0u)
      << line;
  EXPECT_NE(line.find(" s"), std::string::npos);
}

TYPED_TEST(TrainerTest, WeightsOfTheWrongSizeAreTheCallersBug) {
  auto problem = Misra1a();
  Vec w = Vec::Zero(3);
  EXPECT_THROW(TypeParam::Train(problem, &w, typename TypeParam::Options{}), InternalError);
}

TYPED_TEST(TrainerTest, RefusesBadOptionsBeforeTouchingTheProblem) {
  // Options its Validate() refuses (one of the trainer's own, one shared):
  // InputError without evaluating the problem once, the weights untouched.
  typename TypeParam::Options own, shared;
  TypeParam::SpoilOwnOption(own);
  shared.max_epochs = 0;
  for (const auto& options : {own, shared}) {
    testing::CurveFitProblem problem = Misra1a();
    Vec w = ToVec(Misra1aInfo().start1);
    const Vec w0 = w;
    EXPECT_THROW(TypeParam::Train(problem, &w, options), InputError);
    EXPECT_EQ(problem.residual_calls, 0);
    EXPECT_EQ(w, w0);
  }
}

TYPED_TEST(GradientTrainerTest, StopsWithNoProgressWhenNoStepDecreases) {
  LyingRosenbrock problem;
  Vec w = RosenbrockStart();
  const Vec w0 = w;
  const TrainSummary s = TypeParam::Train(problem, &w, typename TypeParam::Options{});
  EXPECT_EQ(s.termination, Termination::kNoProgress) << s.BriefReport();
  EXPECT_EQ(w, w0);
  EXPECT_DOUBLE_EQ(s.final_train_error, s.initial_train_error);
}

// A mildly nonlinear problem with allocation-free Residuals() and
// Jacobian(); with `override_all` it also overrides NormalEquations() and
// Gradient() (as a network problem would), else it uses the defaults.
class QuietProblem : public LeastSquaresProblem {
 public:
  QuietProblem(int m, int p, bool override_all)
      : a_(m, p), b_(m), r_(m), override_all_(override_all) {
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < p; ++j) a_(i, j) = std::sin(1.0 + i * 0.7 + j * 1.3) + (i == j ? 2 : 0);
      b_(i) = std::cos(0.3 * i);
    }
  }
  int num_parameters() const override { return static_cast<int>(a_.cols()); }
  int num_residuals() const override { return static_cast<int>(a_.rows()); }
  double Residuals(const Vec& w, Vec* r) override {
    r->noalias() = a_ * w;
    *r -= b_;
    // A nonlinearity so that the trainers need many epochs.
    r->array() += 0.1 * w.array().square().sum();
    return r->squaredNorm();
  }
  double NormalEquations(const Vec& w, Mat* JtJ, Vec* Jtr) override {
    if (!override_all_) return LeastSquaresProblem::NormalEquations(w, JtJ, Jtr);
    const double e = Residuals(w, &r_);
    Jacobian(w, &j_);
    JtJ->noalias() = j_.transpose() * j_;
    Jtr->noalias() = j_.transpose() * r_;
    return e;
  }
  double Gradient(const Vec& w, Vec* g) override {
    if (!override_all_) return LeastSquaresProblem::Gradient(w, g);
    const double e = Residuals(w, &r_);
    Jacobian(w, &j_);
    g->noalias() = j_.transpose() * r_;
    *g *= 2.0;
    return e;
  }
  void Jacobian(const Vec& w, Mat* J) override {
    *J = a_;
    // Column by column: a rowwise broadcast would evaluate 0.2 w' into a
    // heap temporary (and this problem must allocate nothing of its own).
    for (Eigen::Index j = 0; j < J->cols(); ++j) J->col(j).array() += 0.2 * w(j);
  }

 private:
  Mat a_;
  Vec b_;
  Vec r_;
  Mat j_;
  bool override_all_;
};

// The epochs do not allocate once the first epoch is done (MuJoCo's rule: no
// heap allocation in the stepping loop). Counted between the callbacks of
// epoch 2 and of the last epoch: the whole of epochs 3..N (steps, validation,
// report, stopping tests), leaving out the set-up and the Summary built
// after the last epoch.
TYPED_TEST(TrainerTest, EpochsDoNotAllocate) {
  for (bool override_all : {true, false}) {
    SCOPED_TRACE(override_all ? "problem overrides all" : "problem uses the defaults");
    QuietProblem problem(40, 12, override_all);
    Vec w = Vec::Zero(12);
    typename TypeParam::Options options;
    options.max_epochs = 30;
    options.min_grad = 0;
    long at_epoch2 = -1, at_last = -1;
    roadprof::testing::AllocationCounter counter;
    const TrainSummary s = TypeParam::Train(
        problem, &w, options, [](const Vec& x) { return x.squaredNorm(); },
        [&](const EpochReport& r) {
          if (r.epoch == 2) at_epoch2 = roadprof::testing::g_allocations;
          at_last = roadprof::testing::g_allocations;
          return true;
        });
    counter.Stop();
    EXPECT_GT(s.epochs, 3) << s.BriefReport();
    EXPECT_GT(at_epoch2, 0);  // the set-up allocates: the counter works
    EXPECT_EQ(at_last - at_epoch2, 0);
  }
}

}  // namespace
}  // namespace roadprof::train
