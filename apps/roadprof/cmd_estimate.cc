// roadprof estimate: road profiles from accelerations alone, with a trained
// NARX network in closed loop (its own past estimates fed back), or with the
// model-based Kalman filter + RTS smoother on the vehicle's ride model.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "apps/roadprof/sensor_flags.h"
#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/progress.h"
#include "roadprof/field/field_model.h"
#include "roadprof/field/survey.h"
#include "roadprof/field/survey_map.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/study/stream_estimate.h"
#include "roadprof/study/survey_batch.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/run_speed.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::cli::cmd_estimate {
namespace {

using namespace roadprof;

// The Kalman smoother's measurement noise: a number or "auto" (estimated).
struct NoiseRms {
  bool automatic = false;
  double m_per_s2 = kalman::RoadSmootherOptions{}.noise_rms_m_per_s2;
};

NoiseRms ParseNoiseRms(std::string_view text, std::string_view flag) {
  if (io::TrimSpaces(text) == "auto") return {true, NoiseRms{}.m_per_s2};
  const double v = io::ParseNumberText(text, flag);
  RequireIn(v, kNoiseRmsRange, flag);
  Require(v > 0, flag, "must be > 0 m/s^2 (a floor > 0 stands for model error) or 'auto'");
  return {false, v};
}

std::string NoiseRmsText(const NoiseRms& n) {
  return n.automatic ? "auto" : io::ShortestNumber(n.m_per_s2);
}

struct EstimateArgs {
  std::string method = "narx";
  std::string model, data, out;
  bool open_loop = false;
  // survey
  std::string iri_out;
  field::SurveyOptions survey;
  // map, figure and many runs
  std::vector<std::string> data_paths;  // --data as given (files or folders)
  std::string geojson, plot;
  field::ConditionBands bands;
  int threads = 1;
  bool force = false;
  std::string run_name;      // a batch's name of the run (GeoJSON "run")
  std::string out_name;      // a batch's name of --out in comments (not its temporary path)
  std::string batch_folder;  // a batch's --out folder, named in summary lines
  study::BatchResult* result = nullptr;  // a batch's: the survey and map of this run
  // kalman
  std::string vehicle;       // empty: the built-in jeep
  char road_class = 0;       // 0: not given
  double gd_n0_m3 = 0;       // 0: not given
  double speed_m_per_s = 0;  // 0: from the run's speed_m_per_s or x_m
  NoiseRms noise_rms;
  kalman::RoadSmootherOptions kalman;
  cli::SensorFlags sensor_flags;

  // The Kalman flags that are the command's own (the prior's roughness as a
  // class or a number, a constant speed, the noise or "auto"); the others
  // are kalman::RoadSmootherOptions's.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v.Text(FieldInfo{.key = "class",
                     .help = "ISO 8608 class of the road prior (A..H; default E's Gd(n0) = "
                             "4096e-6 m^3)",
                     .scope = kOnCommandLine},
           road_class, road::ParseIsoClass, [](char c) { return c ? std::string(1, c) : ""; });
    v(FieldInfo{.key = "gd_n0",
                .help = "Road prior Gd(n0), m^3 (overrides --class)",
                .scope = kOnCommandLine,
                .omit_empty = true,
                .range = kGdN0Range},
      gd_n0_m3);
    v(FieldInfo{.key = "speed",
                .help = "Constant speed, m/s (default: the run's speed_m_per_s, else from x_m)",
                .scope = kOnCommandLine,
                .omit_empty = true,
                .range = kSpeedRange},
      speed_m_per_s);
    v.Text(FieldInfo{.key = "noise_rms",
                     .help = "Sensor noise RMS, m/s^2 (and rad/s^2); also stands for model error. "
                             "'auto': estimated from the data (innovation covariance matching on "
                             "the bounce, pitch and roll channels, the wheel channels taking the "
                             "bounce value; printed)",
                     .scope = kOnCommandLine},
           noise_rms, ParseNoiseRms, NoiseRmsText);
  }
};

std::vector<std::string> AccNames() {
  std::vector<std::string> n;
  for (const auto& c : kAccChannels) n.emplace_back(c);
  return n;
}

// The run's track, for the survey's positions, the map and the figure.
struct RunTrack {
  Vec lat_deg, lon_deg;  // empty: none
  vehicle::TrackInfo info;
};
RunTrack TrackOf(const vehicle::Run& run) { return {run.lat_deg, run.lon_deg, run.track}; }

// The path a summary line names: in a batch, where the file will be (it is
// written into a temporary folder first, moved into --out at the end).
std::string Shown(const EstimateArgs& a, const std::string& path) {
  if (a.batch_folder.empty()) return path;
  return (std::filesystem::path(a.batch_folder) / std::filesystem::path(path).filename()).string();
}

// The survey outputs asked for (--iri-out, --geojson, --plot).
bool WantsSurvey(const EstimateArgs& a) {
  return !a.iri_out.empty() || !a.geojson.empty() || !a.plot.empty();
}

// A survey needs the run's x_m, a map its track: checked on the run's
// columns before anything is written.
void RequireSurveyInputs(const EstimateArgs& a, bool has_x, bool has_track) {
  if (WantsSurvey(a) && !has_x)
    throw InputError({a.data, 0, std::string(kDistanceColumn)},
                     std::string(!a.iri_out.empty()   ? "--iri-out"
                                 : !a.geojson.empty() ? "--geojson"
                                                      : "--plot") +
                         " needs the run's x_m (IRI lives in distance)");
  if (!a.geojson.empty() && !has_track)
    throw InputError({a.data, 0, std::string(vehicle::kLatitudeColumn)},
                     "--geojson needs the run's track: lat_deg and lon_deg columns");
}

// Between the points of a segment's line in the GeoJSON, m.
constexpr double kMapPointSpacing_m = 10;

// The survey's map options: a point every kMapPointSpacing_m, the
// estimator and a batch's name of the run.
field::GeoJsonOptions MapOptions(const EstimateArgs& a, const std::string& estimator) {
  return {.point_spacing_m = kMapPointSpacing_m, .estimator = estimator, .run = a.run_name};
}

// A batch's map of its run (merged with the others'), when the run has a
// track; --geojson is written a feature at a time instead.
nlohmann::json SurveyMap(const EstimateArgs& a, const std::vector<field::SurveySegment>& segs,
                         const field::TrackPositions& positions, const std::string& estimator) {
  if (!positions.Has() || !a.result) return nullptr;
  return field::SurveyGeoJson(segs, positions, MapOptions(a, estimator));
}

// Writes --iri-out, --geojson and --plot (the estimate written before),
// commits them with the estimate, all or none (`outputs`, made before any
// input was read), and hands a batch its run's survey and map.
void WriteSurveyOutputs(const EstimateArgs& a, const std::vector<field::SurveySegment>& segs,
                        const field::TrackPositions& positions, const nlohmann::json& map,
                        const std::string& estimator, io::OutputSet& outputs) {
  if (!a.iri_out.empty()) {
    field::WriteSurveyCsv(a.iri_out, segs,
                          {"roadprof estimate: IRI (ASTM E1926) and ISO 8608 class per " +
                           FormatNumber(a.survey.segment_m) + " m segment of the estimate " +
                           (a.out_name.empty() ? a.out : a.out_name) +
                           " (front wheels, resampled to 0.1 m in distance)"});
  }
  if (!a.geojson.empty())
    field::WriteSurveyGeoJson(a.geojson, segs, positions, MapOptions(a, estimator));
  if (!a.plot.empty())
    field::SaveSurveyFigure(segs, positions, a.bands, a.data + " (" + estimator + ")", a.plot);
  outputs.Commit();
  if (a.result) *a.result = {segs, map};
  if (!a.iri_out.empty())
    std::fprintf(cli::SummaryStream({a.out, a.iri_out}), "survey: %zu segments -> %s\n",
                 segs.size(), Shown(a, a.iri_out).c_str());
}

// Writes the estimate and, with --iri-out, the survey (IRI and class per
// segment and track, from the front wheels' estimates in distance, with the
// segments' start and end positions when the run has a track), --geojson
// (the survey on a map) and --plot (its figure).
void WriteOutputs(const EstimateArgs& a, score::EstimateFile f, io::OutputSet& outputs,
                  const RunTrack& track, const std::string& estimator) {
  const bool survey = WantsSurvey(a);
  const field::TrackPositions positions{f.x_m, track.lat_deg, track.lon_deg, {}, {}};
  RequireSurveyInputs(a, f.x_m.size() == f.t_s.size(), positions.Has());
  std::vector<field::SurveySegment> segs;
  if (survey) {
    segs = field::SurveyRunEstimate(f.x_m, f.road_m, 0.1, a.survey, a.data);
    field::AddSegmentPositions(&segs, f.x_m, track.lat_deg, track.lon_deg);
  }
  if (!track.info.Comment().empty()) f.comments.push_back(track.info.Comment());
  const nlohmann::json map = SurveyMap(a, segs, positions, estimator);
  score::WriteEstimateFile(a.out, f);
  WriteSurveyOutputs(a, segs, positions, map, estimator, outputs);
}

// The smoother's refusals of the run's own columns (a speed outside the
// range it models, too few samples) name the run file, or --speed.
[[noreturn]] void RethrowForRun(const EstimateArgs& a, const InputError& e) {
  const std::string& f = e.where().field;
  if (e.where().file.empty() && f == "high_cutoff")  // the prior's corner against the run
    throw InputError({"", 0, "--high-cutoff"}, e.bare_message());
  if (!e.where().file.empty() || (f != "speed_m_per_s" && f != "acc" && f != "x_m")) throw e;
  if (f == "speed_m_per_s" && a.speed_m_per_s > 0)
    throw InputError({"", 0, "--speed"}, e.bare_message());
  throw InputError({a.data, 0, f}, e.bare_message());
}

kalman::RoadEstimate SmoothRun(const EstimateArgs& a, const vehicle::VehicleParams& p,
                               const vehicle::SensorSet* sensors, const vehicle::Run& run,
                               const kalman::RoadSmootherOptions& o) {
  try {
    return kalman::EstimateRoadOfRun(p, sensors, run, a.speed_m_per_s, a.data, o);
  } catch (const InputError& e) {
    RethrowForRun(a, e);
  }
}

// The estimate's "what made it" lines of --method kalman.
std::vector<std::string> KalmanComments(const EstimateArgs& a, const kalman::RoadSmootherOptions& o,
                                        const kalman::RoadSmootherSummary& s) {
  return {"roadprof estimate --method kalman: vehicle " +
              (a.vehicle.empty() ? std::string("built-in jeep") : a.vehicle) + ", data " + a.data,
          "from the accelerations alone: Kalman filter + RTS smoother on the linearised "
          "ride model, road prior Gd(n0) = " +
              FormatNumber(o.gd_n0_m3) + " m^3",
          s.BriefReport()};
}

// A long run (more rows than a window) on the seven channels, with a speed:
// read in blocks and smoothed as it comes, the survey made as the rows
// leave (study/stream_estimate.h), so that neither the file nor the run is
// held whole. False: the run is read whole.
bool StreamKalmanRun(const EstimateArgs& a, const vehicle::VehicleParams& p,
                     const kalman::RoadSmootherOptions& o, io::OutputSet& outputs) {
  if (o.estimate_noise || o.airborne_inflation) return false;
  const std::unique_ptr<vehicle::RunStream> stream = study::OpenRunStream(a.data);
  if (!stream) return false;
  vehicle::RunStream& run = *stream;
  if (run.rows() <= o.window_samples || !study::CanStreamKalman(run, a.speed_m_per_s)) return false;
  RequireSurveyInputs(a, run.has_x(), run.has_track());
  Progress progress("roadprof estimate: kalman");
  score::EstimateFileStream out(a.out, run.has_x(), nn::RoadChannelNames());
  study::StreamEstimateResult r;
  try {
    r = study::StreamKalman(run, p, o,
                            {.speed_m_per_s = a.speed_m_per_s,
                             .progress = [&progress](double done) { progress.Update(done); },
                             .survey = WantsSurvey(a) ? &a.survey : nullptr},
                            out);
  } catch (const InputError& e) {
    RethrowForRun(a, e);
  }
  progress.Done();
  score::EstimateFile f;
  f.comments = KalmanComments(a, o, r.summary);
  if (!r.track.Comment().empty()) f.comments.push_back(r.track.Comment());
  f.run = r.run;
  f.road = score::FindRoadIdentity(run.comments());
  const nlohmann::json map = SurveyMap(a, r.survey.segments, r.survey.positions, "kalman");
  out.Commit(f);
  WriteSurveyOutputs(a, r.survey.segments, r.survey.positions, map, "kalman", outputs);
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}),
               "%s\nestimated %ld samples (%s, read in blocks) -> %s\n",
               r.summary.BriefReport().c_str(), r.rows, a.data.c_str(), Shown(a, a.out).c_str());
  return true;
}

void RunKalman(const EstimateArgs& a, io::OutputSet& outputs) {
  // Options first, before any file is read (a bad option is not the file's fault).
  kalman::RoadSmootherOptions o = a.kalman;
  o.estimate_noise = a.noise_rms.automatic;  // from the default start
  o.noise_rms_m_per_s2 = a.noise_rms.m_per_s2;
  if (a.gd_n0_m3 > 0)
    o.gd_n0_m3 = a.gd_n0_m3;
  else if (a.road_class != 0)
    o.gd_n0_m3 = road::IsoClassOf(std::string(1, a.road_class), "--class").geometric_mean;
  cli::ValidateFlags(o);
  const vehicle::VehicleParams p =
      a.vehicle.empty() ? vehicle::DefaultJeep() : vehicle::ReadVehicleToml(a.vehicle);
  std::optional<vehicle::SensorSet> sensors;
  if (!a.sensor_flags.sensors.empty()) {
    if (o.airborne_inflation)
      throw InputError({"", 0, "--airborne-inflate"}, "needs the seven channels, not --sensors");
    sensors = vehicle::ReadSensorToml(a.sensor_flags.sensors);
    sensors->Validate(p);
  }
  if (!sensors && StreamKalmanRun(a, p, o, outputs)) return;
  vehicle::RunSpeedInfo speed_info;
  const io::CsvTable table = io::ReadCsv(a.data);
  const vehicle::Run run = sensors ? vehicle::SensorRunFromCsvTable(table, *sensors, &speed_info)
                                   : vehicle::RunFromCsvTable(table);
  // A long run (smoothed in windows) reports its progress on stderr.
  std::optional<Progress> progress;
  if (static_cast<long>(run.t_s.size()) > o.window_samples) {
    progress.emplace("roadprof estimate: kalman");
    o.progress = [&progress](double done) { progress->Update(done); };
  }
  const kalman::RoadEstimate e = SmoothRun(a, p, sensors ? &*sensors : nullptr, run, o);
  if (progress) progress->Done();
  score::EstimateFile f{
      run.t_s,  run.x_m, nn::RoadChannelNames(),
      e.road_m, {},      score::RunIdentityOf(sensors ? sensors->Columns() : AccNames(), run.acc)};
  f.road = score::FindRoadIdentity(table.comments);
  f.comments = KalmanComments(a, o, e.summary);
  if (sensors) {
    f.comments.push_back("sensors " + sensors->name + " (" + sensors->source +
                         "): noise per sensor from the file, the model-error floor (--noise-rms) "
                         "added in quadrature; estimated: " +
                         kalman::WhatIsEstimated(*sensors));
    if (!speed_info.Comment().empty()) f.comments.push_back(speed_info.Comment());
    f.estimated = score::EstimatedBy(*sensors);
  }
  WriteOutputs(a, f, outputs, TrackOf(run), "kalman");
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}), "%s\nestimated %ld samples (%s) -> %s\n",
               e.summary.BriefReport().c_str(), static_cast<long>(run.t_s.size()), a.data.c_str(),
               Shown(a, a.out).c_str());
}

// The estimate's "what made it" lines of a field model.
std::vector<std::string> FieldComments(const EstimateArgs& a, const field::FieldModel& m) {
  return {"roadprof estimate: field model " + a.model + ", data " + a.data,
          "closed loop: estimated from the accelerations and speed alone, in distance; "
          "target band " +
              FormatNumber(m.band.band_min_cycle_per_m) + ".." +
              FormatNumber(m.band.band_max_cycle_per_m) +
              " cycle/m (longer waves are not estimated)"};
}

// A long run (its grid more than a block) on the seven channels, with x_m
// and a speed: read in blocks, the survey made as the rows leave
// (study/stream_estimate.h). False: the run is read whole.
bool StreamFieldRun(const EstimateArgs& a, const field::FieldModel& m, io::OutputSet& outputs) {
  if (m.sensors) return false;
  const std::unique_ptr<vehicle::RunStream> stream = study::OpenRunStream(a.data);
  if (!stream) return false;
  vehicle::RunStream& run = *stream;
  if (!study::CanStreamField(run, m)) return false;
  RequireSurveyInputs(a, run.has_x(), run.has_track());
  Progress progress("roadprof estimate: field");
  score::EstimateFileStream out(a.out, true, nn::RoadChannelNames());
  const study::StreamFieldResult r =
      study::StreamField(run, m,
                         {.progress = [&progress](double done) { progress.Update(done); },
                          .survey = WantsSurvey(a) ? &a.survey : nullptr},
                         out);
  progress.Done();
  score::EstimateFile f;
  f.comments = FieldComments(a, m);
  if (!r.estimate.warning.empty()) {
    f.comments.push_back(r.estimate.warning);
    std::fprintf(stderr, "roadprof estimate: %s\n", r.estimate.warning.c_str());
  }
  if (!r.track.Comment().empty()) f.comments.push_back(r.track.Comment());
  f.run = r.run;
  f.road = score::FindRoadIdentity(run.comments());
  const nlohmann::json map = SurveyMap(a, r.survey.segments, r.survey.positions, "field");
  out.Commit(f);
  WriteSurveyOutputs(a, r.survey.segments, r.survey.positions, map, "field", outputs);
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}),
               "estimated %ld samples (%s, speed %.3g..%.3g m/s, read in blocks) -> %s\n", r.rows,
               a.data.c_str(), r.estimate.speed_min_m_per_s, r.estimate.speed_max_m_per_s,
               Shown(a, a.out).c_str());
  return true;
}

// A field model (field/field_model.h): one network for every speed, in distance.
void RunField(const EstimateArgs& a, io::OutputSet& outputs) {
  const field::FieldModel m = field::LoadField(a.model);
  if (!a.sensor_flags.sensors.empty()) {
    // The model knows its sensors; a --sensors file must be the same set.
    const vehicle::SensorSet given = vehicle::ReadSensorToml(a.sensor_flags.sensors);
    const std::vector<std::string> model_columns = m.sensors ? m.sensors->Columns() : AccNames();
    if (given.Columns() != model_columns)
      throw InputError({a.sensor_flags.sensors, 0, "sensor"},
                       "the field model " + a.model + " was trained on other sensors (" +
                           (m.sensors ? m.sensors->name : std::string("the seven channels")) + ")");
  }
  if (StreamFieldRun(a, m, outputs)) return;
  vehicle::RunSpeedInfo speed_info;
  const io::CsvTable table = io::ReadCsv(a.data);
  const vehicle::Run run = m.sensors
                               ? vehicle::SensorRunFromCsvTable(table, *m.sensors, &speed_info)
                               : vehicle::RunFromCsvTable(table);
  const field::FieldEstimate e = field::EstimateField(m, run, a.data);
  score::EstimateFile f{
      run.t_s,
      run.x_m,
      nn::RoadChannelNames(),
      e.road_m,
      {},
      score::RunIdentityOf(m.sensors ? m.sensors->Columns() : AccNames(), run.acc)};
  f.road = score::FindRoadIdentity(table.comments);
  f.comments = FieldComments(a, m);
  if (m.sensors) {
    f.comments.push_back("sensors " + m.sensors->name +
                         " (recorded in the model): " + kalman::WhatIsEstimated(*m.sensors));
    f.estimated = score::EstimatedBy(*m.sensors);
  }
  if (!speed_info.Comment().empty()) f.comments.push_back(speed_info.Comment());
  if (!e.warning.empty()) {
    f.comments.push_back(e.warning);
    std::fprintf(stderr, "roadprof estimate: %s\n", e.warning.c_str());
  }
  WriteOutputs(a, f, outputs, TrackOf(run), "field");
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}),
               "estimated %ld samples (%s, speed %.3g..%.3g m/s) -> %s\n",
               static_cast<long>(run.t_s.size()), a.data.c_str(), e.speed_min_m_per_s,
               e.speed_max_m_per_s, Shown(a, a.out).c_str());
}

// The map and figure flags, before any file is read.
void CheckMapFlags(const EstimateArgs& a) {
  a.bands.Validate();
  if (!a.plot.empty()) {
    const std::string ext = std::filesystem::path(a.plot).extension().string();
    if (ext != ".png" && ext != ".svg")
      throw InputError({"", 0, "--plot"}, "must end in .png or .svg (the figure's format)");
  }
}

void Run(const EstimateArgs& a);

// Many runs (--data naming several files or a folder): one estimate, survey
// and, with a track, map per run in the --out folder, with --plot png|svg
// a figure per run, and the merged ones (study/survey_batch.h).
void RunMany(const EstimateArgs& a) {
  for (const auto& [flag, value] :
       {std::pair<const char*, const std::string*>{"--iri-out", &a.iri_out},
        {"--geojson", &a.geojson}})
    if (!value->empty())
      throw InputError({"", 0, flag},
                       "with several runs (or a folder) --out is a folder that gets every run's "
                       "estimate, survey and map: leave out " +
                           std::string(flag));
  if (a.out == "-" || a.out == "/dev/stdout")
    throw InputError({"", 0, "--out"}, "with several runs --out is a folder, not standard output");
  a.bands.Validate();
  // --plot: the figures' format; a name would say where one figure goes.
  if (!a.plot.empty() && a.plot != "png" && a.plot != "svg")
    throw InputError({"", 0, "--plot"},
                     "with several runs (or a folder) --plot is the figures' format, png or svg: "
                     "one NAME.survey.png (or .svg) per run in --out");
  const std::string figure_extension = a.plot.empty() ? "" : "." + a.plot;
  const std::vector<std::string> files = study::ListRunFiles(a.data_paths);
  const study::BatchSummary s = study::RunBatch(
      files, a.out, a.force, a.threads,
      [&a](const study::BatchRun& r) {
        EstimateArgs one = a;
        one.data = r.data;
        one.out = r.estimate;
        one.iri_out = r.survey;
        one.plot = r.figure;
        one.run_name = r.name;
        one.out_name = r.estimate_name;
        one.batch_folder = a.out;
        study::BatchResult result;
        one.result = &result;
        Run(one);
        return result;
      },
      {"roadprof estimate: IRI (ASTM E1926) and ISO 8608 class per " +
       FormatNumber(a.survey.segment_m) + " m segment and track of every run (method " + a.method +
       (a.model.empty() ? "" : ", model " + a.model) + ")"},
      figure_extension);
  for (const std::string& f : s.failures)
    std::fprintf(stderr, "roadprof estimate: failed: %s\n", f.c_str());
  std::printf("%s\n", s.BriefReport().c_str());
  if (!s.failures.empty())
    throw cli::PartialFailure(std::to_string(s.failures.size()) + " of " + std::to_string(s.runs) +
                              " runs failed (listed in " + a.out +
                              "/failed.txt); the others are written");
}

void Run(const EstimateArgs& a) {
  io::OutputSet outputs(
      {{"--out", a.out}, {"--iri-out", a.iri_out}, {"--geojson", a.geojson}, {"--plot", a.plot}});
  CheckMapFlags(a);
  if (!a.sensor_flags.sensors.empty() && a.method != "kalman" &&
      (a.model.empty() || !field::IsFieldModelFile(a.model)))
    throw InputError({"", 0, "--sensors"},
                     "a sensor set is read by --method kalman and field models; a NARX network "
                     "knows its own channels");
  if (a.method == "kalman") {
    if (!a.model.empty() || a.open_loop)
      throw InputError({"", 0, "--model"}, "--model and --open-loop are for --method narx");
    return RunKalman(a, outputs);
  }
  if (a.model.empty()) throw InputError({"", 0, "--model"}, "--method narx needs --model");
  if (field::IsFieldModelFile(a.model)) {
    if (a.open_loop) throw InputError({"", 0, "--open-loop"}, "a field model has no feedback");
    return RunField(a, outputs);
  }
  const nn::NarxModel model = nn::LoadNarx(a.model);
  const nn::RunData d = nn::ReadRunFile(a.data, model.input_channels, model.output_channels,
                                        /*require_outputs=*/a.open_loop);
  nn::RequireRunFitsModel(d, model, a.model);
  const Mat y = a.open_loop ? nn::RunOpenLoop(model, d.inputs, d.outputs)
                            : nn::EstimateClosedLoop(model, d.inputs);
  score::EstimateFile f{d.t_s, d.x_m, model.output_channels,
                        y,     {},    score::RunIdentityOf(model.input_channels, d.inputs)};
  f.road = score::FindRoadIdentity(d.comments);
  f.open_loop = a.open_loop;
  f.comments = {
      "roadprof estimate: model " + a.model + ", data " + a.data,
      a.open_loop
          ? "OPEN LOOP DIAGNOSTIC: the TRUE road_* columns of the data were fed back; this is "
            "not an estimate from accelerations alone"
          : "closed loop: estimated from the accelerations alone (own estimates fed back)",
      "start-up: the first " + std::to_string(model.history()) +
          " rows use held first inputs and zero-scaled past outputs (transient)"};
  if (model.lookahead() > 0)
    f.comments.push_back("look-ahead " + std::to_string(model.lookahead()) +
                         " samples: the last rows hold the final input");
  WriteOutputs(a, f, outputs, {d.lat_deg, d.lon_deg, d.track}, "narx");
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}), "%s %ld samples (%s) -> %s\n",
               a.open_loop ? "open-loop diagnostic over" : "estimated", d.rows(), a.data.c_str(),
               Shown(a, a.out).c_str());
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<EstimateArgs>();
  app.add_option("--method", a->method,
                 "narx: a trained network (--model); kalman: Kalman filter + RTS smoother on "
                 "the vehicle model (--vehicle), no training")
      ->check(CLI::IsMember({"narx", "kalman"}))
      ->capture_default_str();
  app.add_option("--model", a->model,
                 "Model file (JSON; narx only): a NARX network from roadprof train, or a field "
                 "model (one network for every speed, from a field study's models/)")
      ->check(CLI::ExistingFile);
  app.add_option("--data", a->data_paths,
                 "Run CSV with t_s (s), optional x_m (m), speed_m_per_s, lat_deg, lon_deg (WGS "
                 "84) and acc_fl..acc_roll; road_* columns not needed. Several runs, or a folder "
                 "(every *.csv in it): --out is then a folder (one estimate, survey and map per "
                 "run, and the merged survey.csv). --method kalman reads a run longer than a "
                 "smoothing window (65536 rows) in blocks, of any size, in bounded memory, when "
                 "it has speed_m_per_s (or --speed) and nothing needs it whole (--noise-rms "
                 "auto, --sensors, --airborne-inflate: those read it whole, up to 256 MiB); a "
                 "field model does so for a run with x_m and speed_m_per_s longer than a block "
                 "(13.1 km). The survey outputs are made on the way, from the rows as they leave")
      ->required()
      ->check(CLI::ExistingPath);
  app.add_option("--out", a->out,
                 "Estimate CSV to write: t_s,x_m,road_fl,..,road_rr (with several runs, or "
                 "ending in '/': the output folder)")
      ->required();
  app.add_flag("--open-loop", a->open_loop,
               "Diagnostic: feed back the TRUE road_* columns of --data instead of the estimates");
  app.add_option("--iri-out", a->iri_out,
                 "Also write IRI (m/km) and ISO 8608 class per segment and wheel track (left, "
                 "right) of the estimate to this CSV; needs x_m in --data (a run read in blocks "
                 "gets it too, from the rows as they leave: memory bounded by a segment)");
  app.add_option("--geojson", a->geojson,
                 "Also write the survey as a GeoJSON FeatureCollection (RFC 7946; one LineString "
                 "per segment and track); needs lat_deg, lon_deg in --data");
  app.add_option("--plot", a->plot,
                 "Also draw the survey (.png or .svg): IRI along the chainage over the condition "
                 "bands, and the route coloured by IRI when --data has lat_deg, lon_deg. With "
                 "several runs: the format, png or svg (one NAME.survey.png per run in --out)");
  app.add_option("--threads", a->threads, "Runs estimated at once, with several runs")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_flag("--force", a->force,
               "With several runs: replace an output folder that roadprof wrote before (never "
               "one it did not write)");
  std::vector<std::function<void()>> converters = {cli::AddFlags(app, &a->survey)};
  converters.push_back(cli::AddFlags(app, &a->bands));
  auto* k = app.add_option_group("kalman", "Options of --method kalman");
  k->add_option("--vehicle", a->vehicle, "Vehicle TOML (default: the built-in jeep)")
      ->check(CLI::ExistingFile);
  converters.push_back(cli::AddFlags(*k, a.get()));
  converters.push_back(cli::AddFlags(*k, &a->kalman));
  converters.push_back(cli::AddFlags(app, &a->sensor_flags));
  app.callback([a, converters] {
    for (const auto& convert : converters) convert();
    if (study::IsBatch(a->data_paths, a->out)) return RunMany(*a);
    a->data = a->data_paths.at(0);
    Run(*a);
  });
}
}  // namespace

ROADPROF_COMMAND(50, "estimate",
                 "Estimate road profiles from accelerations (NARX network or Kalman smoother)",
                 Setup);

}  // namespace roadprof::cli::cmd_estimate
