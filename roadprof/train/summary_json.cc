#include "roadprof/train/summary_json.h"

#include <cmath>
#include <limits>
#include <string>

#include "roadprof/common/error.h"

namespace roadprof::train {
namespace {

const nlohmann::json& At(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key)) throw InputError({"", 0, key}, "missing");
  return j.at(key);
}

template <typename T>
T Get(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json& v = At(j, key);
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError({"", 0, key}, "has the wrong type");
  }
}

double Number(const nlohmann::json& j, const std::string& key) {
  return NumberFromJson(At(j, key), key);
}

}  // namespace

nlohmann::json JsonNumber(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}

double NumberFromJson(const nlohmann::json& j, const std::string& key) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw InputError({"", 0, key}, "must be a number (or \"nan\", \"inf\", \"-inf\")");
}

nlohmann::json SummaryToJson(const TrainSummary& s) {
  nlohmann::json h = nlohmann::json::array();
  for (const auto& r : s.history)
    h.push_back({r.epoch, JsonNumber(r.train_error), JsonNumber(r.validation_error),
                 JsonNumber(r.gradient_norm), JsonNumber(r.mu)});
  return {{"algorithm", s.algorithm},
          {"termination", TerminationName(s.termination)},
          {"message", s.message},
          {"epochs", s.epochs},
          {"best_epoch", s.best_epoch},
          {"initial_train_error", JsonNumber(s.initial_train_error)},
          {"final_train_error", JsonNumber(s.final_train_error)},
          {"best_validation_error", JsonNumber(s.best_validation_error)},
          {"time_s", JsonNumber(s.time_s)},
          {"history_columns", {"epoch", "train_error", "validation_error", "gradient_norm", "mu"}},
          {"history", h}};
}

nlohmann::json SummaryToJson(const TrainSummary& s, const std::vector<std::string>& keys) {
  const nlohmann::json all = SummaryToJson(s);
  nlohmann::json part = nlohmann::json::object();
  for (const auto& k : keys) {
    ROADPROF_CHECK(all.contains(k), "not a key of the training summary: " + k);
    part[k] = all[k];
  }
  return part;
}

TrainSummary SummaryFromJson(const nlohmann::json& j) {
  TrainSummary s;
  s.algorithm = Get<std::string>(j, "algorithm");
  s.termination = ParseTermination(Get<std::string>(j, "termination"), "termination");
  s.message = Get<std::string>(j, "message");
  s.epochs = Get<int>(j, "epochs");
  s.best_epoch = Get<int>(j, "best_epoch");
  s.initial_train_error = Number(j, "initial_train_error");
  s.final_train_error = Number(j, "final_train_error");
  s.best_validation_error = Number(j, "best_validation_error");
  s.time_s = Number(j, "time_s");
  const nlohmann::json& history = At(j, "history");
  if (!history.is_array()) throw InputError({"", 0, "history"}, "must be an array");
  for (const auto& r : history) {
    if (!r.is_array() || r.size() != 5)
      throw InputError({"", 0, "history"}, "rows must have 5 values (history_columns)");
    EpochReport e;
    if (!r[0].is_number_integer()) throw InputError({"", 0, "history"}, "epoch must be an integer");
    e.epoch = r[0].get<int>();
    e.train_error = NumberFromJson(r[1], "history");
    e.validation_error = NumberFromJson(r[2], "history");
    e.gradient_norm = NumberFromJson(r[3], "history");
    e.mu = NumberFromJson(r[4], "history");
    s.history.push_back(e);
  }
  return s;
}

}  // namespace roadprof::train
