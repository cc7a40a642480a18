#include "roadprof/score/estimate_file.h"

#include "roadprof/common/channels.h"
#include "roadprof/io/csv.h"

namespace roadprof::score {

const char kOpenLoopField[] =
    "feedback: truth (open-loop diagnostic: the true road profiles were fed back; not an "
    "estimate from accelerations alone)";

namespace {

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// The field's key, and the comment `roadprof estimate --open-loop` wrote
// before the field existed.
bool IsOpenLoopLine(const std::string& comment) {
  return StartsWith(comment, "feedback: truth") || StartsWith(comment, "OPEN LOOP DIAGNOSTIC");
}

}  // namespace

int EstimateFile::LineOf(int row) const {
  if (row < 0 || row >= static_cast<int>(line_of_row.size())) return header_line;
  return line_of_row[row];
}

void WriteEstimateFile(const std::string& path, const EstimateFile& f) {
  const bool has_x = f.x_m.size() > 0;
  std::vector<std::string> names = {std::string(kTimeColumn)};
  if (has_x) names.emplace_back(kDistanceColumn);
  names.insert(names.end(), f.channels.begin(), f.channels.end());
  Mat cols(f.t_s.size(), static_cast<long>(names.size()));
  cols.col(0) = f.t_s;
  if (has_x) cols.col(1) = f.x_m;
  cols.rightCols(f.road_m.cols()) = f.road_m;
  std::vector<std::string> comments = f.comments;
  if (f.open_loop) comments.emplace_back(kOpenLoopField);
  if (f.run) comments.push_back(RunIdentityComment(*f.run));
  if (f.road) comments.push_back(RoadIdentityComment(*f.road));
  io::WriteCsv(path, names, cols, comments);
}

EstimateFile ReadEstimateFile(const std::string& path, bool require_x_m) {
  const io::CsvTable t = io::ReadCsv(path);
  EstimateFile f;
  f.source = t.source;
  f.line_of_row = t.line_of_row;
  f.header_line = t.header_line;
  if (t.Has(kTimeColumn)) f.t_s = t.Column(kTimeColumn);
  if (require_x_m || t.Has(kDistanceColumn)) f.x_m = t.Column(kDistanceColumn);
  f.road_m.resize(t.rows(), static_cast<long>(kRoadChannels.size()));
  for (size_t w = 0; w < kRoadChannels.size(); ++w) {
    f.channels.emplace_back(kRoadChannels[w]);
    f.road_m.col(static_cast<long>(w)) = t.Column(kRoadChannels[w]);
  }
  f.run = FindRunIdentity(t.comments, &f.run_identity_malformed);
  f.road = FindRoadIdentity(t.comments, &f.road_identity_malformed);
  for (const std::string& c : t.comments) {
    if (IsOpenLoopLine(c)) f.open_loop = true;
    if (StartsWith(c, "feedback: ") || (f.run && c == RunIdentityComment(*f.run)) ||
        (f.road && c == RoadIdentityComment(*f.road)))
      continue;
    f.comments.push_back(c);
  }
  return f;
}

}  // namespace roadprof::score
