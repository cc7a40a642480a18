#pragma once
// The training summary (trainer.h, TrainSummary) as JSON: the one writer
// and the one reader of the record that model files ("training"), a
// study's job records and table3.json carry.
//
//   {"algorithm": "lm", "termination": "validation stop", "message": ...,
//    "epochs": 16, "best_epoch": 10, "initial_train_error": ...,
//    "final_train_error": ..., "best_validation_error": ..., "time_s": ...,
//    "history_columns": ["epoch", "train_error", "validation_error",
//                        "gradient_norm", "mu"],
//    "history": [[0, ...], ...]}
//
// Doubles are JSON numbers (the shortest text that reads back to the same
// bits); the non-finite ones, which JSON lacks, are the strings "nan",
// "inf" and "-inf", so a record reads back to the summary it was written
// from.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/train/trainer.h"

namespace roadprof::train {

nlohmann::json SummaryToJson(const TrainSummary& summary);
// Only the named keys of SummaryToJson (for records that show a part of it:
// the restarts of a model file, table3.json); ROADPROF_CHECK that each exists.
nlohmann::json SummaryToJson(const TrainSummary& summary, const std::vector<std::string>& keys);
// Throws InputError naming the key for a missing key, a value of the wrong
// type or an unknown termination.
TrainSummary SummaryFromJson(const nlohmann::json& json);

// A double as the record writes it, and back (InputError naming `key` for
// anything but a number or one of the three strings).
nlohmann::json JsonNumber(double v);
double NumberFromJson(const nlohmann::json& j, const std::string& key);

}  // namespace roadprof::train
