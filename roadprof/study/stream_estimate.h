#pragma once
// `roadprof estimate` over a long run in bounded memory:
// the run file read in blocks (vehicle/run_stream.h), smoothed as it comes
// (kalman::StreamSmoother: the windowed path of a long run, whose rows
// leave in order) and the estimate written row by row
// (score::EstimateFileStream, appearing whole at the end). Memory follows
// the block and the smoother's window, not the run: no whole-file limit.
// The file is read on a second thread, a block or two ahead of the
// estimator (reading and estimating cost about the same).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roadprof/field/field_model.h"
#include "roadprof/field/survey.h"
#include "roadprof/field/survey_map.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/vehicle/gps.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/run_stream.h"

namespace roadprof::study {

struct StreamEstimateOptions {
  long block_rows = 65536;
  double speed_m_per_s = 0;  // > 0: a constant speed; else the run's speed_m_per_s column
  std::function<void(double)> progress = {};  // fraction of the run's rows read; may be empty
  // Also the survey of the estimate as its rows leave (field::SurveyStream,
  // on a grid of survey_spacing_m; the run needs x_m), with the positions
  // of the run's track at the points its table, map (a point every
  // map_point_spacing_m) and figure ask for. Null: no survey.
  const field::SurveyOptions* survey = nullptr;
  double survey_spacing_m = 0.1;
  double map_point_spacing_m = 10;
  field::FieldEstimateOptions field = {};  // the field network's blocks
};

// The survey of a streamed estimate: what field::SurveyRunEstimate and
// field::AddSegmentPositions give the whole run, and the track's positions
// for field::SurveyGeoJson and field::SaveSurveyFigure (none without a track).
struct StreamSurveyResult {
  std::vector<field::SurveySegment> segments;
  field::TrackPositions positions;
};

struct StreamEstimateResult {
  kalman::RoadSmootherSummary summary;
  score::RunIdentity run;    // of the seven accelerations, as RunIdentityOf
  vehicle::TrackInfo track;  // the run's track (held fixes)
  long rows = 0;
  StreamSurveyResult survey;  // with StreamEstimateOptions::survey
};

// Opens `path` as a stream, or returns null when the stream refuses a file
// the whole reader can read (at most io::kMaxInputFileBytes): that reader
// then gives its own message, as for any run (the stream checks the header
// and the last row first, the whole reader the text and every row first).
std::unique_ptr<vehicle::RunStream> OpenRunStream(const std::string& path);

// True when the streamed path gives this run what the whole one does: a
// speed (the run's column, or a constant) and no x from the track; the
// caller checks its options (StreamSmoother's refusals) and outputs.
bool CanStreamKalman(const vehicle::RunStream& run, double speed_m_per_s);

// Smooths `run` (seven channels) into `out` (rows t_s, x_m when the run has
// it, road_fl..road_rr); the front/rear tie when the run has x_m. `out` is
// left for the caller to Commit with the header. InputErrors of the
// smoother name no file (the caller names the run).
StreamEstimateResult StreamKalman(vehicle::RunStream& run, const vehicle::VehicleParams& vehicle,
                                  kalman::RoadSmootherOptions options,
                                  const StreamEstimateOptions& stream,
                                  score::EstimateFileStream& out);

// The field network the same way (field::FieldStream): for a run with x_m
// and speed_m_per_s whose grid holds more than a block, a model of the seven
// channels.
bool CanStreamField(const vehicle::RunStream& run, const field::FieldModel& model,
                    const field::FieldEstimateOptions& options = {});
struct StreamFieldResult {
  field::FieldEstimate estimate;  // speed range, warning, blocks (no columns)
  score::RunIdentity run;
  vehicle::TrackInfo track;
  long rows = 0;
  StreamSurveyResult survey;
};
StreamFieldResult StreamField(vehicle::RunStream& run, const field::FieldModel& model,
                              const StreamEstimateOptions& stream, score::EstimateFileStream& out);

}  // namespace roadprof::study
