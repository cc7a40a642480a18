#include "roadprof/nn/run_data.h"

#include <cmath>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/csv.h"
#include "roadprof/nn/delays.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::nn {

RunData ReadRunFile(const std::string& path, const std::vector<std::string>& inputs,
                    const std::vector<std::string>& outputs, bool require_outputs) {
  return RunDataFromTable(io::ReadCsv(path), inputs, outputs, require_outputs);
}

RunData RunDataFromTable(const io::CsvTable& table, const std::vector<std::string>& inputs,
                         const std::vector<std::string>& outputs, bool require_outputs) {
  const std::string& path = table.source;
  // The run file's one reader checks the table: t_s, the seven
  // accelerations, speed > 0, road columns all four or none.
  const vehicle::Run run = vehicle::RunFromCsvTable(table);
  RunData d;
  d.path = path;
  d.header_line = table.header_line;
  d.comments = table.comments;
  d.t_s = run.t_s;
  d.sample_rate_hz = 1.0 / io::RequireUniformSpacing(table, kTimeColumn);  // as before
  d.x_m = run.x_m;
  d.speed_m_per_s = run.speed_m_per_s;
  d.lat_deg = run.lat_deg;
  d.lon_deg = run.lon_deg;
  d.track = run.track;
  d.inputs.resize(table.rows(), static_cast<long>(inputs.size()));
  for (size_t c = 0; c < inputs.size(); ++c)
    d.inputs.col(static_cast<long>(c)) = table.Column(inputs[c]);
  bool all = true;
  for (const auto& o : outputs) all = all && table.Has(o);
  if (require_outputs || all) {
    d.outputs.resize(table.rows(), static_cast<long>(outputs.size()));
    for (size_t c = 0; c < outputs.size(); ++c)
      d.outputs.col(static_cast<long>(c)) = table.Column(outputs[c]);  // throws naming the column
  } else {
    d.outputs.resize(table.rows(), 0);
  }
  return d;
}

void RequireRunFitsModel(const RunData& d, const NarxModel& model,
                         const std::string& model_source) {
  if (std::abs(d.sample_rate_hz - model.sample_rate_hz) > 1e-6 * model.sample_rate_hz)
    throw InputError({d.path, d.header_line + 1, std::string(kTimeColumn)},
                     "sample rate " + FormatNumber(d.sample_rate_hz) + " Hz differs from the " +
                         FormatNumber(model.sample_rate_hz) + " Hz the model " + model_source +
                         " was trained at; resample the data");
  const long need = model.history() + model.lookahead() + 1;
  if (d.rows() < need)
    throw InputError({d.path, d.header_line, ""},
                     std::to_string(d.rows()) + " rows are too few for the model's delays (input " +
                         FormatDelays(model.input_delays) + ", feedback " +
                         FormatDelays(model.feedback_delays) + "): need at least " +
                         std::to_string(need));
}

std::vector<std::string> AccChannelNames() { return {kAccChannels.begin(), kAccChannels.end()}; }
std::vector<std::string> RoadChannelNames() { return {kRoadChannels.begin(), kRoadChannels.end()}; }

}  // namespace roadprof::nn
