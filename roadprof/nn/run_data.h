#pragma once
// Reading the columns a NARX network needs from a run file (DESIGN.md,
// "Files": t_s, x_m, speed_m_per_s, acc_fl .. acc_roll, road_fl .. road_rr).
// The file is checked by the run file's one reader, vehicle::RunFromCsvTable
// (t_s uniformly spaced, its spacing the sample rate; the seven acc_*
// columns; speed > 0; road_* all four or none), then t_s, the optional x_m
// and speed_m_per_s and the named input / output columns are taken.
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/io/csv.h"
#include "roadprof/nn/narx.h"
#include "roadprof/vehicle/gps.h"

namespace roadprof::nn {

struct RunData {
  std::string path;
  Vec t_s;                   // [n]
  Vec x_m;                   // [n], or empty if the file has no x_m column
  Vec speed_m_per_s;         // [n], or empty if the file has no speed_m_per_s column
  Vec lat_deg, lon_deg;      // [n] WGS 84 track (held fixes interpolated), or empty
  vehicle::TrackInfo track;  // how the track (and x_m from it) was read
  Mat inputs;                // [n x inputs]
  Mat outputs;               // [n x outputs], or n x 0 if not read
  double sample_rate_hz = 0.0;
  int header_line = 0;                // for messages
  std::vector<std::string> comments;  // the file's '#' lines (what made it, its road's identity)
  long rows() const { return t_s.size(); }
};

// Throws InputError naming file, line and column for a missing column, a
// bad number or an uneven t_s. Output columns are read when all are
// present, and required when `require_outputs`.
RunData ReadRunFile(const std::string& path, const std::vector<std::string>& inputs,
                    const std::vector<std::string>& outputs, bool require_outputs);

// The same from a table already parsed (a file's, or columns in memory);
// `table.source` names it in errors.
RunData RunDataFromTable(const io::CsvTable& table, const std::vector<std::string>& inputs,
                         const std::vector<std::string>& outputs, bool require_outputs);
// Refuses a run the model cannot estimate: another sample rate than the
// model's, or fewer rows than its delays need. Errors name the run's
// source and `model_source`.
void RequireRunFitsModel(const RunData& run, const NarxModel& model,
                         const std::string& model_source);
std::vector<std::string> AccChannelNames();   // kAccChannels as strings
std::vector<std::string> RoadChannelNames();  // kRoadChannels as strings

}  // namespace roadprof::nn
