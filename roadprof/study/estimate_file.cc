#include "roadprof/study/estimate_file.h"

#include "roadprof/common/channels.h"
#include "roadprof/io/csv.h"

namespace roadprof::study {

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
  comments.push_back(RunIdentityComment(f.run));
  io::WriteCsv(path, names, cols, comments);
}

}  // namespace roadprof::study
