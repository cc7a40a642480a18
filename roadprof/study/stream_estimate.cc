#include "roadprof/study/stream_estimate.h"

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"

namespace roadprof::study {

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
  while (run.Next(stream.block_rows, &block)) {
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
  while (run.Next(stream.block_rows, &block)) {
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
