#include "roadprof/nn/run_data.h"

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/io/csv.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::nn {

RunData ReadRunFile(const std::string& path, const std::vector<std::string>& inputs,
                    const std::vector<std::string>& outputs, bool require_outputs) {
  const io::CsvTable table = io::ReadCsv(path);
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

std::vector<std::string> AccChannelNames() { return {kAccChannels.begin(), kAccChannels.end()}; }
std::vector<std::string> RoadChannelNames() { return {kRoadChannels.begin(), kRoadChannels.end()}; }

}  // namespace roadprof::nn
