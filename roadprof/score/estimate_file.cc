#include "roadprof/score/estimate_file.h"

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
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

const char kEstimatedKey[] = "estimated: ";

}  // namespace

EstimatedTracks EstimatedBy(const vehicle::SensorSet& sensors) {
  return {sensors.SeparatesLeftRight(), sensors.HasWheelChannels()};
}

std::string EstimatedComment(const EstimatedTracks& t) {
  std::string s = std::string(kEstimatedKey) + "tracks=" + (t.left_right ? "left,right" : "mean") +
                  "; rear=" + (t.rear_own ? "own" : "tied") + " (";
  s += t.left_right ? "left and right tracks" : "the mean of the left and right tracks, under both";
  s += t.rear_own ? "; the rear wheels from their own axle's channels"
                  : "; the rear wheels roll over the front's tracks a wheelbase later";
  return s + "; evaluate scores " + (t.rear_own ? "every wheel" : "road_fl, road_fr") +
         (t.left_right ? "" : " against the mean of the true tracks") + ")";
}

std::optional<EstimatedTracks> ParseEstimatedComment(const std::string& c,
                                                     const std::string& where) {
  if (!StartsWith(c, kEstimatedKey)) return std::nullopt;
  const std::string rest = c.substr(sizeof kEstimatedKey - 1);
  for (const bool lr : {true, false})
    for (const bool rear : {true, false}) {
      const std::string key = EstimatedComment({lr, rear}).substr(sizeof kEstimatedKey - 1);
      const std::string head = key.substr(0, key.find(" ("));
      if (StartsWith(rest, head) && (rest.size() == head.size() || rest[head.size()] == ' '))
        return EstimatedTracks{lr, rear};
    }
  throw InputError(
      {where, 0, "estimated"},
      "expected \"estimated: tracks=left,right|mean; rear=own|tied\", got \"" + c + "\"");
}

ScoredTracks ScoredTracksOf(const Mat& truth_m, const EstimatedTracks& t) {
  ScoredTracks s;
  s.wheels = t.rear_own ? std::vector<int>{0, 1, 2, 3} : std::vector<int>{0, 1};
  s.truth_m = truth_m;
  if (!t.left_right)
    for (int axle = 0; axle < 2; ++axle) {
      const Vec mean = 0.5 * (truth_m.col(2 * axle) + truth_m.col(2 * axle + 1));
      s.truth_m.col(2 * axle) = mean;
      s.truth_m.col(2 * axle + 1) = mean;
    }
  return s;
}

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
  if (f.estimated) comments.push_back(EstimatedComment(*f.estimated));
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
    if (auto e = ParseEstimatedComment(c, path)) {
      f.estimated = e;
      continue;
    }
    if (StartsWith(c, "feedback: ") || (f.run && c == RunIdentityComment(*f.run)) ||
        (f.road && c == RoadIdentityComment(*f.road)))
      continue;
    f.comments.push_back(c);
  }
  return f;
}

}  // namespace roadprof::score
