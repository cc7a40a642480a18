#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/train/division.h"
#include "roadprof/train/test/test_problems.h"
#include "roadprof/train/trainer.h"

namespace roadprof::train {
namespace {

// Expects Validate() to throw an InputError naming `field`.
template <typename Options>
void ExpectRefused(const std::string& field, const std::function<void(Options&)>& spoil) {
  Options o;
  EXPECT_NO_THROW(o.Validate());
  spoil(o);
  try {
    o.Validate();
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, field) << e.what();
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(OptionsTest, DefaultsAreMatlabs) {
  LmOptions lm;
  EXPECT_EQ(lm.mu, 1e-3);
  EXPECT_EQ(lm.mu_dec, 0.1);
  EXPECT_EQ(lm.mu_inc, 10.0);
  EXPECT_EQ(lm.mu_max, 1e10);
  EXPECT_EQ(lm.max_epochs, 1000);
  EXPECT_EQ(lm.min_grad, 1e-7);
  EXPECT_EQ(lm.max_fail, 6);
}

TEST(OptionsTest, CommonFieldsAreCheckedByEveryTrainer) {
  ExpectRefused<LmOptions>("max_epochs", [](auto& o) { o.max_epochs = 0; });
  ExpectRefused<BfgsOptions>("max_fail", [](auto& o) { o.max_fail = 0; });
  ExpectRefused<ScgOptions>("min_grad", [](auto& o) { o.min_grad = -1; });
  ExpectRefused<LmOptions>("goal", [](auto& o) { o.goal = -1e-3; });
  ExpectRefused<ScgOptions>("time_limit_s", [](auto& o) { o.time_limit_s = 0; });
}

TEST(OptionsTest, LmFields) {
  ExpectRefused<LmOptions>("mu", [](auto& o) { o.mu = 0; });
  ExpectRefused<LmOptions>("mu_dec", [](auto& o) { o.mu_dec = 1.0; });
  ExpectRefused<LmOptions>("mu_dec", [](auto& o) { o.mu_dec = 0.0; });
  ExpectRefused<LmOptions>("mu_inc", [](auto& o) { o.mu_inc = 1.0; });
  ExpectRefused<LmOptions>("mu_max", [](auto& o) { o.mu_max = 1e-4; });
}

TEST(OptionsTest, BfgsAndScgFields) {
  ExpectRefused<BfgsOptions>("armijo_c1", [](auto& o) { o.armijo_c1 = 0; });
  ExpectRefused<BfgsOptions>("armijo_c1", [](auto& o) { o.armijo_c1 = 1; });
  ExpectRefused<BfgsOptions>("max_line_search", [](auto& o) { o.max_line_search = 0; });
  ExpectRefused<BfgsOptions>("wolfe_c2", [](auto& o) { o.wolfe_c2 = 1e-5; });
  ExpectRefused<BfgsOptions>("wolfe_c2", [](auto& o) { o.wolfe_c2 = 1.0; });
  ExpectRefused<ScgOptions>("sigma", [](auto& o) { o.sigma = 0; });
  ExpectRefused<ScgOptions>("lambda", [](auto& o) { o.lambda = -1; });
}

TEST(OptionsTest, DivisionFields) {
  ExpectRefused<DivisionOptions>("train_ratio", [](auto& o) { o.train_ratio = 0; });
  ExpectRefused<DivisionOptions>("validation_ratio", [](auto& o) { o.validation_ratio = -0.1; });
  ExpectRefused<DivisionOptions>("test_ratio", [](auto& o) { o.test_ratio = -0.1; });
  // Ratios that do not sum to 1.
  ExpectRefused<DivisionOptions>("train_ratio", [](auto& o) { o.train_ratio = 0.6; });
}

TEST(TerminationTest, EveryReasonHasItsOwnName) {
  // Every value below kTerminationCount has a distinct name; the first value
  // past it has none, so the count cannot fall behind the enum unnoticed.
  std::set<std::string> names;
  for (int i = 0; i < kTerminationCount; ++i) {
    const std::string n = TerminationName(static_cast<Termination>(i));
    EXPECT_NE(n, "unknown") << i;
    EXPECT_TRUE(names.insert(n).second) << "repeated name " << n;
  }
  EXPECT_STREQ(TerminationName(static_cast<Termination>(kTerminationCount)), "unknown");
  EXPECT_STREQ(TerminationName(Termination::kValidationStop), "validation stop");
}

}  // namespace
}  // namespace roadprof::train
