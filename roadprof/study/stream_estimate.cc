#include "roadprof/study/stream_estimate.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"

namespace roadprof::study {

namespace {

// The run's blocks read (parsed and checked) on a second thread, at most two
// ahead of the estimator: reading and estimating take about the same time,
// so on two cores the run takes the longer of the two, not their sum. The
// blocks arrive in order and a reader's error after the blocks before it,
// as from one thread.
class Prefetch {
 public:
  Prefetch(vehicle::RunStream& run, long block_rows) : run_(run), rows_(block_rows) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~Prefetch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  Prefetch(const Prefetch&) = delete;
  Prefetch& operator=(const Prefetch&) = delete;

  // The next block; false at the end (rethrows the reader's error there).
  bool Next(vehicle::Run* block) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !ready_.empty() || done_; });
    if (!ready_.empty()) {
      *block = std::move(ready_.front());
      ready_.pop_front();
      changed_.notify_all();
      return true;
    }
    if (error_) std::rethrow_exception(error_);
    return false;
  }

 private:
  void Loop() {
    while (true) {
      vehicle::Run b;
      bool more = false;
      std::exception_ptr error;
      try {
        more = run_.Next(rows_, &b);
      } catch (...) {
        error = std::current_exception();
      }
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return ready_.size() < 2 || stop_; });
      if (stop_) return;
      if (!more) {
        error_ = error;
        done_ = true;
        changed_.notify_all();
        return;
      }
      ready_.push_back(std::move(b));
      changed_.notify_all();
    }
  }

  vehicle::RunStream& run_;
  long rows_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<vehicle::Run> ready_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<vehicle::RunStream> OpenRunStream(const std::string& path) {
  try {
    return std::make_unique<vehicle::RunStream>(path);
  } catch (const InputError&) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size <= io::kMaxInputFileBytes) return nullptr;
    throw;
  }
}

bool CanStreamKalman(const vehicle::RunStream& run, double speed_m_per_s) {
  return (run.has_speed() || speed_m_per_s > 0) && !run.x_from_track();
}

StreamEstimateResult StreamKalman(vehicle::RunStream& run, const vehicle::VehicleParams& vehicle,
                                  kalman::RoadSmootherOptions options,
                                  const StreamEstimateOptions& stream,
                                  score::EstimateFileStream& out) {
  ROADPROF_CHECK(CanStreamKalman(run, stream.speed_m_per_s), "a run the stream cannot smooth");
  options.tie_front_rear = options.tie_front_rear && run.has_x();
  const bool with_x = run.has_x();
  kalman::StreamSmoother smoother(vehicle, run.rate_hz(), options,
                                  [&out, with_x](long, double t, double x, const double* road) {
                                    out.Row(t, with_x ? x : 0.0, road);
                                  });
  StreamEstimateResult r;
  std::uint64_t hash = score::kHashBasis;
  vehicle::Run block;
  Vec speed;
  Prefetch blocks(run, stream.block_rows);
  while (blocks.Next(&block)) {
    hash = score::HashColumns(block.acc, hash);
    if (stream.speed_m_per_s > 0)
      speed.setConstant(block.t_s.size(), stream.speed_m_per_s);
    else
      speed = block.speed_m_per_s;
    smoother.Push(block.t_s, block.acc, speed, block.x_m);
    r.rows += block.t_s.size();
    if (stream.progress)
      stream.progress(static_cast<double>(r.rows) / static_cast<double>(run.rows()));
  }
  r.summary = smoother.Finish();
  std::vector<std::string> acc;
  for (auto c : kAccChannels) acc.emplace_back(c);
  r.run = {acc, r.rows, hash};
  r.track = run.track();
  return r;
}

bool CanStreamField(const vehicle::RunStream& run, const field::FieldModel& model) {
  return run.has_x() && run.has_speed() && !model.sensors &&
         field::FieldStream::Blocks(model, run.first_x_m(), run.last_x_m());
}

StreamFieldResult StreamField(vehicle::RunStream& run, const field::FieldModel& model,
                              const StreamEstimateOptions& stream, score::EstimateFileStream& out) {
  ROADPROF_CHECK(CanStreamField(run, model), "a run the stream cannot estimate");
  field::FieldStream estimator(
      model, run.first_x_m(), run.last_x_m(), run.source(),
      [&out](long, double t, double x, const double* road) { out.Row(t, x, road); });
  StreamFieldResult r;
  std::uint64_t hash = score::kHashBasis;
  vehicle::Run block;
  Prefetch blocks(run, stream.block_rows);
  while (blocks.Next(&block)) {
    hash = score::HashColumns(block.acc, hash);
    estimator.Push(block.t_s, block.acc, block.speed_m_per_s, block.x_m);
    r.rows += block.t_s.size();
    if (stream.progress)
      stream.progress(static_cast<double>(r.rows) / static_cast<double>(run.rows()));
  }
  r.estimate = estimator.Finish();
  std::vector<std::string> acc;
  for (auto c : kAccChannels) acc.emplace_back(c);
  r.run = {acc, r.rows, hash};
  r.track = run.track();
  return r;
}

}  // namespace roadprof::study
