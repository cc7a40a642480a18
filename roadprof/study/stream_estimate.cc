#include "roadprof/study/stream_estimate.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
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

// The survey beside a streamed estimator: the estimate's rows to
// field::SurveyStream, the blocks' track through the held fixes'
// interpolation to the points the survey's outputs ask for.
class StreamedSurvey {
 public:
  StreamedSurvey(const vehicle::RunStream& run, const StreamEstimateOptions& o) {
    if (!o.survey) return;
    ROADPROF_CHECK(run.has_x(), "a survey of a run without x_m");
    survey_.emplace(run.first_x_m(), run.last_x_m(), o.survey_spacing_m, *o.survey, run.source());
    if (!run.has_track()) return;
    sampler_.emplace(field::SurveyPositionPoints(survey_->Planned(), o.map_point_spacing_m));
    track_.emplace([this](double x, const vehicle::LatLon& p) { sampler_->Row(x, p); });
  }
  StreamedSurvey(const StreamedSurvey&) = delete;
  StreamedSurvey& operator=(const StreamedSurvey&) = delete;

  void Row(double x_m, const double* road) {
    if (survey_) survey_->Row(x_m, road[0], road[1]);
  }
  void Block(const vehicle::Run& b) {
    if (!track_) return;
    for (long i = 0; i < b.t_s.size(); ++i)
      track_->Push(b.t_s[i], b.x_m[i], b.lat_deg[i], b.lon_deg[i]);
  }
  StreamSurveyResult Finish() {
    StreamSurveyResult r;
    if (!survey_) return r;
    r.segments = survey_->Finish();
    if (track_) {
      track_->Finish();
      r.positions = sampler_->Finish();
      field::AddSegmentPositions(&r.segments, r.positions);
    }
    return r;
  }

 private:
  std::optional<field::SurveyStream> survey_;
  std::optional<field::TrackSampler> sampler_;
  std::optional<vehicle::HeldTrackStream> track_;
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
  StreamedSurvey survey(run, stream);
  kalman::StreamSmoother smoother(
      vehicle, run.rate_hz(), options,
      [&out, &survey, with_x](long, double t, double x, const double* road) {
        out.Row(t, with_x ? x : 0.0, road);
        survey.Row(x, road);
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
    survey.Block(block);
    smoother.Push(block.t_s, block.acc, speed, block.x_m);
    r.rows += block.t_s.size();
    if (stream.progress)
      stream.progress(static_cast<double>(r.rows) / static_cast<double>(run.rows()));
  }
  r.summary = smoother.Finish();
  r.survey = survey.Finish();
  std::vector<std::string> acc;
  for (auto c : kAccChannels) acc.emplace_back(c);
  r.run = {acc, r.rows, hash};
  r.track = run.track();
  return r;
}

bool CanStreamField(const vehicle::RunStream& run, const field::FieldModel& model,
                    const field::FieldEstimateOptions& options) {
  return run.has_x() && run.has_speed() && !model.sensors &&
         field::FieldStream::Blocks(model, run.first_x_m(), run.last_x_m(), options);
}

StreamFieldResult StreamField(vehicle::RunStream& run, const field::FieldModel& model,
                              const StreamEstimateOptions& stream, score::EstimateFileStream& out) {
  ROADPROF_CHECK(CanStreamField(run, model, stream.field), "a run the stream cannot estimate");
  StreamedSurvey survey(run, stream);
  field::FieldStream estimator(
      model, run.first_x_m(), run.last_x_m(), run.source(),
      [&out, &survey](long, double t, double x, const double* road) {
        out.Row(t, x, road);
        survey.Row(x, road);
      },
      stream.field);
  StreamFieldResult r;
  std::uint64_t hash = score::kHashBasis;
  vehicle::Run block;
  Prefetch blocks(run, stream.block_rows);
  while (blocks.Next(&block)) {
    hash = score::HashColumns(block.acc, hash);
    survey.Block(block);
    estimator.Push(block.t_s, block.acc, block.speed_m_per_s, block.x_m);
    r.rows += block.t_s.size();
    if (stream.progress)
      stream.progress(static_cast<double>(r.rows) / static_cast<double>(run.rows()));
  }
  r.estimate = estimator.Finish();
  r.survey = survey.Finish();
  std::vector<std::string> acc;
  for (auto c : kAccChannels) acc.emplace_back(c);
  r.run = {acc, r.rows, hash};
  r.track = run.track();
  return r;
}

}  // namespace roadprof::study
