#include "roadprof/train/summary_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roadprof/common/error.h"

namespace roadprof::train {
namespace {

TrainSummary Example() {
  TrainSummary s;
  s.algorithm = "lm";
  s.termination = Termination::kValidationStop;
  s.message = "validation error did not improve for 6 epochs";
  s.epochs = 3;
  s.best_epoch = 1;
  s.initial_train_error = 0.25;
  s.final_train_error = 0.125;
  s.best_validation_error = std::numeric_limits<double>::quiet_NaN();
  s.time_s = 1.5;
  s.history = {{0, 0.25, 0.3, 1.0, 1e-3},
               {1, 0.2, std::numeric_limits<double>::infinity(), 0.5, 1e-4}};
  return s;
}

// The reader reads back every field the writer wrote, the non-finite
// numbers included.
TEST(SummaryJsonTest, RoundTripsEveryField) {
  const TrainSummary s = Example();
  const nlohmann::json j = nlohmann::json::parse(SummaryToJson(s).dump());
  EXPECT_EQ(j["best_validation_error"], "nan");
  EXPECT_EQ(j["termination"], "validation stop");
  const TrainSummary b = SummaryFromJson(j);
  EXPECT_EQ(b.algorithm, s.algorithm);
  EXPECT_EQ(b.termination, s.termination);
  EXPECT_EQ(b.message, s.message);
  EXPECT_EQ(b.epochs, s.epochs);
  EXPECT_EQ(b.best_epoch, s.best_epoch);
  EXPECT_EQ(b.initial_train_error, s.initial_train_error);
  EXPECT_EQ(b.final_train_error, s.final_train_error);
  EXPECT_TRUE(std::isnan(b.best_validation_error));
  EXPECT_EQ(b.time_s, s.time_s);
  ASSERT_EQ(b.history.size(), 2u);
  EXPECT_EQ(b.history[1].epoch, 1);
  EXPECT_EQ(b.history[1].train_error, 0.2);
  EXPECT_EQ(b.history[1].validation_error, std::numeric_limits<double>::infinity());
  EXPECT_EQ(b.history[1].mu, 1e-4);
}

TEST(SummaryJsonTest, APartHoldsOnlyTheNamedKeys) {
  const nlohmann::json j = SummaryToJson(Example(), {"epochs", "termination"});
  EXPECT_EQ(j.size(), 2u);
  EXPECT_EQ(j["epochs"], 3);
}

TEST(SummaryJsonTest, RefusesAnUnknownTerminationOrAMissingKeyNamingIt) {
  nlohmann::json j = SummaryToJson(Example());
  j["termination"] = "tired";
  try {
    SummaryFromJson(j);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "termination");
  }
  j = SummaryToJson(Example());
  j.erase("epochs");
  try {
    SummaryFromJson(j);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "epochs");
  }
  j = SummaryToJson(Example());
  j["final_train_error"] = "lots";
  EXPECT_THROW(SummaryFromJson(j), InputError);
}

TEST(SummaryJsonTest, EveryTerminationNameParsesBack) {
  for (int k = 0; k < kTerminationCount; ++k) {
    const auto t = static_cast<Termination>(k);
    EXPECT_EQ(ParseTermination(TerminationName(t), "termination"), t);
  }
  EXPECT_THROW(ParseTermination("unknown", "termination"), InputError);
}

}  // namespace
}  // namespace roadprof::train
