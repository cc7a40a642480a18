#include "roadprof/score/estimate_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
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

namespace {
std::vector<std::string> EstimateNames(bool has_x, const std::vector<std::string>& channels) {
  std::vector<std::string> names = {std::string(kTimeColumn)};
  if (has_x) names.emplace_back(kDistanceColumn);
  names.insert(names.end(), channels.begin(), channels.end());
  return names;
}
// The comment lines: what made it, then the fields.
std::vector<std::string> EstimateComments(const EstimateFile& f) {
  std::vector<std::string> comments = f.comments;
  if (f.open_loop) comments.emplace_back(kOpenLoopField);
  if (f.run) comments.push_back(RunIdentityComment(*f.run));
  if (f.road) comments.push_back(RoadIdentityComment(*f.road));
  if (f.estimated) comments.push_back(EstimatedComment(*f.estimated));
  return comments;
}
}  // namespace

void WriteEstimateFile(const std::string& path, const EstimateFile& f) {
  const bool has_x = f.x_m.size() > 0;
  const std::vector<std::string> names = EstimateNames(has_x, f.channels);
  Mat cols(f.t_s.size(), static_cast<long>(names.size()));
  cols.col(0) = f.t_s;
  if (has_x) cols.col(1) = f.x_m;
  cols.rightCols(f.road_m.cols()) = f.road_m;
  io::WriteCsv(path, names, cols, EstimateComments(f));
}

// The spool's signal cleanup (io::TempFileGuard) while it exists.
struct EstimateFileStream::Guard {
  explicit Guard(const std::string& p) : guard(p) {}
  io::TempFileGuard guard;
};

EstimateFileStream::EstimateFileStream(const std::string& path, bool with_x,
                                       std::vector<std::string> channels)
    : path_(path), names_(EstimateNames(with_x, channels)), with_x_(with_x) {
  const io::OutputTarget target = io::ResolveOutput(path);
  // Beside the target (the same file system as its temporary); standard
  // output has none, so the system's temporary folder.
  const std::string beside =
      target.to_stdout ? (std::filesystem::temp_directory_path() / "roadprof-estimate").string()
                       : target.path;
  spool_path_ = io::MakeTempFileBeside(beside, path);
  guard_ = std::make_unique<Guard>(spool_path_);
  fd_ = ::open(spool_path_.c_str(), O_WRONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd_ < 0) {
    const std::string why = std::strerror(errno);
    std::remove(spool_path_.c_str());
    throw InputError({path, 0, ""}, "cannot write a temporary beside it: " + why);
  }
  row_.resize(names_.size());
  chunk_.reserve((std::size_t{1} << 20) + 4096);
}

EstimateFileStream::~EstimateFileStream() {
  if (fd_ >= 0) ::close(fd_);
  if (!spool_path_.empty()) std::remove(spool_path_.c_str());
}

void EstimateFileStream::Flush() {
  size_t done = 0;
  while (done < chunk_.size()) {
    const ssize_t n = ::write(fd_, chunk_.data() + done, chunk_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw InputError({path_, 0, ""}, std::string("cannot write: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
  chunk_.clear();
}

void EstimateFileStream::Row(double t_s, double x_m, const double* road) {
  size_t c = 0;
  row_[c++] = t_s;
  if (with_x_) row_[c++] = x_m;
  for (; c < names_.size(); ++c) row_[c] = *road++;
  io::AppendCsvRow(row_.data(), names_, rows_, path_, &chunk_);
  ++rows_;
  if (chunk_.size() >= (std::size_t{1} << 20)) Flush();
}

void EstimateFileStream::Commit(const EstimateFile& meta) {
  Flush();
  ::close(fd_);
  fd_ = -1;
  io::AtomicFile out(path_);
  std::string head;
  io::AppendCsvHeader(names_, EstimateComments(meta), &head);
  out.stream().write(head.data(), static_cast<std::streamsize>(head.size()));
  const int in = ::open(spool_path_.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (in < 0) throw InputError({path_, 0, ""}, "cannot read back its temporary");
  std::string buf(std::size_t{1} << 20, '\0');
  while (true) {
    const ssize_t n = ::read(in, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(in);
      throw InputError({path_, 0, ""}, "cannot read back its temporary");
    }
    if (n == 0) break;
    out.stream().write(buf.data(), n);
  }
  ::close(in);
  std::remove(spool_path_.c_str());
  spool_path_.clear();
  guard_.reset();
  out.Commit();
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
