// The trainers' epochs do not allocate once the first epoch is done
// (MuJoCo's rule: no heap allocation in the stepping loop). Global
// allocations are counted (roadprof/testing/allocation_counter.h).
#include <gtest/gtest.h>

#include "roadprof/testing/allocation_counter.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {
namespace {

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

// Allocations between the callbacks of epoch 2 and of the last epoch: the
// whole of epochs 3..N (steps, validation, report, stopping tests), leaving
// out the set-up and the Summary built after the last epoch.
template <typename Options, typename Trainer>
long AllocationsAfterEpoch2(Trainer train, bool override_all) {
  QuietProblem problem(40, 12, override_all);
  Vec w = Vec::Zero(12);
  Options options;
  options.max_epochs = 30;
  options.min_grad = 0;
  long at_epoch2 = -1, at_last = -1;
  roadprof::testing::AllocationCounter counter;
  const TrainSummary s = train(
      problem, &w, options, [](const Vec& x) { return x.squaredNorm(); },
      [&](const EpochReport& r) {
        if (r.epoch == 2) at_epoch2 = roadprof::testing::g_allocations;
        at_last = roadprof::testing::g_allocations;
        return true;
      });
  counter.Stop();
  EXPECT_GT(s.epochs, 3) << s.BriefReport();
  EXPECT_GT(at_epoch2, 0);  // the set-up allocates: the counter works
  return at_last - at_epoch2;
}

TEST(AllocationTest, LmEpochsDoNotAllocate) {
  for (bool override_all : {true, false}) {
    EXPECT_EQ(AllocationsAfterEpoch2<LmOptions>(TrainLevenbergMarquardt, override_all), 0);
  }
}
TEST(AllocationTest, BfgsEpochsDoNotAllocate) {
  for (bool override_all : {true, false}) {
    EXPECT_EQ(AllocationsAfterEpoch2<BfgsOptions>(TrainBfgs, override_all), 0);
  }
}
TEST(AllocationTest, ScgEpochsDoNotAllocate) {
  for (bool override_all : {true, false}) {
    EXPECT_EQ(AllocationsAfterEpoch2<ScgOptions>(TrainScg, override_all), 0);
  }
}

}  // namespace
}  // namespace roadprof::train
