// The field study: corpus, training, test rows, scores (reproduce.h, RunFieldStudy).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>

#include "roadprof/common/clock.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/rng.h"
#include "roadprof/field/survey.h"
#include "roadprof/io/csv.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/road/measured.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/metrics.h"
#include "roadprof/study/field_definition.h"
#include "roadprof/study/field_report.h"
#include "roadprof/study/field_results.h"
#include "roadprof/study/parallel.h"
#include "roadprof/study/reproduce.h"
#include "roadprof/study/results_folder.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"
#include "roadprof/vehicle/variant.h"

namespace roadprof::study {
namespace {

// What one run drives: a road, a speed (profile), noise, a vehicle.
struct DriveSpec {
  std::string name;
  road::RoadProfile road;
  std::vector<double> knots;  // speeds spread evenly over the run; one: constant
  double noise_rms = 0;
  std::uint64_t noise_seed = 1;
  double payload_fraction = 0;
  bool truth = false;  // a test run: simulated with the truth vehicle
};

// The vehicles and sensors of a study's runs.
struct Fleet {
  vehicle::VehicleParams nominal;  // the vehicle file: the corpus and the estimators
  vehicle::VehicleParams truth;    // the test runs' vehicle
  std::optional<vehicle::SensorSet> sensors;
};

// A sensor set with every noise scaled by `factor` (field_study.h).
vehicle::SensorSet ScaledNoise(const vehicle::SensorSet& set, double factor) {
  vehicle::SensorSet s = set;
  for (auto& x : s.sensors) x.noise_rms *= factor;
  return s;
}
constexpr double kSensorNoiseReference = 0.1;  // m/s^2: the level that is the file's noise

road::RoadProfile Broadband(const std::string& cls, double gd_n0_m3, double length_m,
                            std::uint64_t seed) {
  road::SynthesisOptions o;
  o.road_class = cls.empty() ? 'C' : road::ParseIsoClass(cls, "class");
  o.gd_n0_m3 = gd_n0_m3;
  o.length_m = length_m;
  o.n_min_cpm = 0.01;
  o.n_max_cpm = 10;
  o.seed = seed;
  return road::SynthesizeRoad(o);
}

// A measured profile (road/measured.h): linear trend removed (grade leaves
// no acceleration worth scoring; IRI ignores a constant slope); a
// one-track source's right track is the left one `right_shift_m` further on.
road::RoadProfile MeasuredRoad(const std::string& path, double right_shift_m) {
  road::MeasuredRoadOptions o;
  o.detrend = signal::Detrend::kLinear;
  o.right_shift_m = right_shift_m;
  return road::ReadMeasuredRoad(path, o);
}

vehicle::Run Drive(const Fleet& fleet, const DriveSpec& d, double rate_hz) {
  const vehicle::VehicleParams& base = d.truth ? fleet.truth : fleet.nominal;
  vehicle::VehicleParams p = base;
  if (d.payload_fraction != 0) {
    vehicle::Variant v;
    v.payload_kg = d.payload_fraction * base.sprung_mass_kg();
    p = vehicle::ApplyVariant(base, v);
  }
  vehicle::SimulationOptions o;
  o.rate_hz = rate_hz;
  o.noise_rms_m_per_s2 = fleet.sensors ? 0 : d.noise_rms;
  o.seed = d.noise_seed;
  o.speed_m_per_s = d.knots.front();
  if (d.knots.size() > 1) {
    // The front axle drives from road start + wheelbase to the road's end.
    const double x0 = d.road.x0_m + p.wheelbase_m, x1 = d.road.end_m();
    vehicle::SpeedProfile sp;
    const long k = static_cast<long>(d.knots.size());
    sp.x_m = Vec::LinSpaced(k, x0, x1);
    sp.speed_m_per_s = Eigen::Map<const Vec>(d.knots.data(), k);
    o.speed_profile = sp;
  }
  vehicle::Run run = vehicle::Simulate(p, d.road, o);
  if (fleet.sensors)
    run.acc = vehicle::SensorReadings(
        ScaledNoise(*fleet.sensors, d.noise_rms / kSensorNoiseReference), p, run, d.noise_seed);
  return run;
}

// A GPS row's run as its file would be: the speed a GPS receiver gives
// (held, noisy) and no x_m. Other rows: the run itself.
vehicle::Run RecordedRun(const FieldRow& row, const vehicle::Run& run) {
  if (row.gps_update_hz <= 0) return run;
  vehicle::Run rec = run;
  vehicle::SpeedSensorSpec gps;
  gps.update_hz = row.gps_update_hz;
  gps.noise_rms_m_per_s = row.gps_noise_rms_m_per_s;
  rec.speed_m_per_s =
      vehicle::SensedSpeed(gps, run.t_s, run.speed_m_per_s, Rng::Derive(row.seed, 11));
  rec.x_m.resize(0);
  return rec;
}

// The run as the estimators get it: a recorded run read as a reader does
// (a held speed interpolated, x from the speed).
vehicle::Run SeenRun(const vehicle::Run& recorded) {
  vehicle::Run seen = recorded;
  vehicle::PrepareSensedSpeed(&seen);
  return seen;
}

std::vector<DriveSpec> CorpusDrives(const FieldStudyDefinition& s, double wheelbase_m) {
  const CorpusSpec& c = s.corpus;
  std::vector<DriveSpec> out;
  const int varying = c.varying_every > 0 ? c.runs / c.varying_every : 0;
  const int constant = c.runs - varying;
  const double span = c.speed_max_m_per_s - c.speed_min_m_per_s;
  int k = 0;  // constant-speed runs so far: speeds evenly over the range, ends included
  for (int i = 0; i < c.runs; ++i) {
    DriveSpec d;
    d.name = "train" + std::to_string(i + 1);
    const std::string& cls = c.classes[i % c.classes.size()];
    d.road = Broadband(cls, 0, c.length_m + wheelbase_m, c.seed + i);
    if (c.varying_every > 0 && (i + 1) % c.varying_every == 0) {
      Rng rng(Rng::Derive(c.seed + i, 3));
      for (int j = 0; j < 3; ++j) d.knots.push_back(c.speed_min_m_per_s + span * rng.Uniform());
    } else {
      d.knots = {c.speed_min_m_per_s + span * (constant > 1 ? k / (constant - 1.0) : 0.5)};
      ++k;
    }
    d.noise_rms = c.noise_rms_m_per_s2[(i / c.classes.size()) % c.noise_rms_m_per_s2.size()];
    d.noise_seed = Rng::Derive(c.seed + i, 7);
    out.push_back(d);
  }
  return out;
}

DriveSpec TestDrive(const FieldStudyDefinition& s, const FieldRow& r, double wheelbase_m) {
  DriveSpec d;
  d.name = "test" + std::to_string(r.seed - s.test.seed + 1);
  if (!r.measured_file.empty()) {
    namespace fs = std::filesystem;
    fs::path f(r.measured_file);
    if (f.is_relative() && !s.source_dir.empty()) f = fs::path(s.source_dir) / f;
    d.road = MeasuredRoad(f.string(), r.right_shift_m);
  } else {
    d.road = Broadband(r.iso_class, 0, s.test.length_m + wheelbase_m, r.seed);
  }
  d.knots = r.speed_knots_m_per_s;
  d.noise_rms = r.noise_rms_m_per_s2;
  d.noise_seed = Rng::Derive(r.seed, 7);
  d.payload_fraction = r.payload_fraction;
  d.truth = true;
  return d;
}

}  // namespace

namespace {

// The profiles of a run and an estimate on the study's grid.
struct GridPair {
  field::DistanceGrid grid;
  std::vector<int> wheels;        // scored: what the sensors estimate (score::ScoredTracks)
  Mat truth, estimate;            // as they are
  Mat truth_band, estimate_band;  // in the target band
  long first = 0, count = 0;      // scored rows
};

// `tracks`: what the sensors estimate; the truth and wheels scored follow it.
GridPair OnGrid(const FieldStudyDefinition& s, const vehicle::Run& run, const Mat& estimate,
                const score::EstimatedTracks& tracks) {
  GridPair g;
  const field::TargetBand& b = s.band;
  g.grid = field::GridInside(run.x_m, b.spacing_m);
  score::ScoredTracks scored =
      score::ScoredTracksOf(field::ToDistance(run.x_m, run.road, g.grid), tracks);
  g.truth = std::move(scored.truth_m);
  g.wheels = std::move(scored.wheels);
  g.estimate = field::ToDistance(run.x_m, estimate, g.grid);
  g.truth_band =
      field::BandIntegrate(g.truth, b.spacing_m, b.band_min_cycle_per_m, b.band_max_cycle_per_m, 0);
  g.estimate_band = field::BandIntegrate(g.estimate, b.spacing_m, b.band_min_cycle_per_m,
                                         b.band_max_cycle_per_m, 0);
  g.first = static_cast<long>(std::ceil(s.skip_m / b.spacing_m));
  g.count = g.grid.size - 2 * g.first;
  if (g.count < 200) throw InputError({"", 0, "skip_m"}, "test run too short to score");
  return g;
}

// IRI segments inside the scored part, left then right track.
std::vector<field::SurveySegment> ScoredSegments(const FieldStudyDefinition& s, const GridPair& g,
                                                 const Mat& tracks) {
  field::SurveyOptions o;
  o.segment_m = s.iri_segment_m;
  std::vector<field::SurveySegment> out;
  const double lo = g.grid.At(g.first), hi = g.grid.At(g.first + g.count - 1);
  for (const auto& seg : field::Survey(g.grid, tracks, o))
    if (seg.start_m >= lo - 1e-9 && seg.end_m <= hi + 1e-9) out.push_back(seg);
  return out;
}

void ScoreIri(const std::vector<field::SurveySegment>& truth,
              const std::vector<field::SurveySegment>& est, FieldScore* f, Vec* iri_true,
              Vec* iri_est) {
  const long n = static_cast<long>(std::min(truth.size(), est.size()));
  f->segments = static_cast<int>(n);
  if (n == 0) return;
  double err = 0, t = 0, e = 0, right = 0;
  if (iri_true) iri_true->resize(n);
  if (iri_est) iri_est->resize(n);
  for (long i = 0; i < n; ++i) {
    err += std::abs(est[i].iri_m_per_km - truth[i].iri_m_per_km) / truth[i].iri_m_per_km;
    t += truth[i].iri_m_per_km;
    e += est[i].iri_m_per_km;
    right += est[i].iso_class == truth[i].iso_class;
    if (iri_true) (*iri_true)(i) = truth[i].iri_m_per_km;
    if (iri_est) (*iri_est)(i) = est[i].iri_m_per_km;
  }
  f->iri_error_pct = 100 * err / n;
  f->iri_true_m_per_km = t / n;
  f->iri_estimate_m_per_km = e / n;
  f->class_right_share = right / n;
}

// truth_segments: ScoredSegments of g.truth (the same for every estimator of a row).
FieldScore Score(const FieldStudyDefinition& s, const GridPair& g,
                 const std::vector<field::SurveySegment>& truth_segments, Vec* iri_true,
                 Vec* iri_est) {
  FieldScore f;
  score::ScoreOptions so;
  so.band_min_cycle_per_m = s.band.band_min_cycle_per_m;
  so.band_max_cycle_per_m = s.band.band_max_cycle_per_m;
  so.iri_segment_m = s.iri_segment_m;
  double r = 0, db = 0;
  const double wheels = static_cast<double>(g.wheels.size());
  for (const int w : g.wheels) {
    const score::WheelScore ws =
        score::ScoreProfile(g.truth_band.col(w).segment(g.first, g.count),
                            g.estimate_band.col(w).segment(g.first, g.count), g.grid.spacing_m, so);
    r += ws.time_correlation / wheels;
    db += ws.psd_level_error_mean_db / wheels;
    if (w == 0) {
      f.true_class = std::string(1, ws.truth_fit.road_class);
      f.estimate_class = std::string(1, ws.estimate_fit.road_class);
    }
  }
  f.in_band_r = r;
  f.psd_level_error_db = db;
  ScoreIri(truth_segments, ScoredSegments(s, g, g.estimate.leftCols(2)), &f, iri_true, iri_est);
  return f;
}

// The null baseline: an independent road of the truth's fitted class.
FieldScore NullScore(const FieldStudyDefinition& s, const GridPair& g,
                     const std::vector<field::SurveySegment>& truth_segments, std::uint64_t seed) {
  const Vec z = g.truth.col(0).segment(g.first, g.count);
  signal::WelchOptions w;
  w.segment_length = signal::DefaultSegmentLength(z.size(), 1024);
  road::ClassFitOptions fit;
  const double gd = road::FitIsoClass(signal::WelchPsd(z, 1 / g.grid.spacing_m, w), fit).gd_n0_m3;
  const road::RoadProfile guess =
      Broadband("", gd, g.grid.spacing_m * static_cast<double>(g.grid.size), seed);
  GridPair n = g;
  for (long j = 0; j < g.grid.size; ++j) {  // the guess road laid from the grid's start
    n.estimate(j, 0) = road::HeightAt(guess.left_m, g.grid.x0_m, guess.spacing_m, g.grid.At(j));
    n.estimate(j, 1) = road::HeightAt(guess.right_m, g.grid.x0_m, guess.spacing_m, g.grid.At(j));
  }
  FieldScore f;
  ScoreIri(truth_segments, ScoredSegments(s, n, n.estimate.leftCols(2)), &f, nullptr, nullptr);
  return f;
}

Mat KalmanEstimate(const FieldStudyDefinition& s, const Fleet& fleet, const vehicle::Run& run,
                   double noise_rms, double gd_n0_m3) {
  kalman::RoadSmootherOptions o;
  o.gd_n0_m3 = gd_n0_m3;
  if (fleet.sensors) {
    // The floor here, each sensor's own noise (as the row scales it) from the set.
    o.noise_rms_m_per_s2 = s.kalman_noise_floor_m_per_s2;
    return kalman::EstimateRoad(fleet.nominal,
                                ScaledNoise(*fleet.sensors, noise_rms / kSensorNoiseReference),
                                run.acc, run.speed_m_per_s, run.x_m, s.rate_hz, o)
        .road_m;
  }
  o.noise_rms_m_per_s2 = std::hypot(s.kalman_noise_floor_m_per_s2, noise_rms);
  return kalman::EstimateRoad(fleet.nominal, run.acc, run.speed_m_per_s, run.x_m, s.rate_hz, o)
      .road_m;
}

// The Kalman prior: the training corpus's roughness (geometric mean of its
// classes' Gd(n0)), as a network learns from it; never the test road's.
double CorpusGd(const CorpusSpec& c) {
  double log_sum = 0;
  for (const auto& cls : c.classes) log_sum += std::log(road::IsoClassOf(cls).geometric_mean);
  return std::exp(log_sum / static_cast<double>(c.classes.size()));
}

}  // namespace

namespace {

void Progress(const ReproduceOptions& o, const std::string& line) {
  if (o.progress) std::fprintf(stderr, "roadprof reproduce: %s\n", line.c_str());
}

int Threads(const ReproduceOptions& o) {
  return o.threads > 0 ? o.threads
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

std::vector<vehicle::Run> DriveAll(const Fleet& fleet, const std::vector<DriveSpec>& drives,
                                   double rate_hz, int threads) {
  std::vector<vehicle::Run> runs(drives.size());
  std::vector<std::function<void()>> tasks;
  for (size_t i = 0; i < drives.size(); ++i)
    tasks.push_back([&, i] { runs[i] = Drive(fleet, drives[i], rate_hz); });
  RunParallel(tasks, threads);
  return runs;
}

field::FieldTrainResult TrainOnCorpus(const FieldStudyDefinition& s,
                                      const std::vector<vehicle::Run>& runs,
                                      const std::vector<DriveSpec>& drives, double wheelbase_m,
                                      const std::optional<vehicle::SensorSet>& sensors,
                                      const ReproduceOptions& o) {
  std::vector<const vehicle::Run*> ptrs;
  std::vector<std::string> names;
  for (size_t i = 0; i < runs.size(); ++i) {
    ptrs.push_back(&runs[i]);
    names.push_back(drives[i].name);
  }
  field::FieldTrainOptions t;
  t.band = s.band;
  t.wheelbase_m = wheelbase_m;
  t.skip_m = s.skip_m;
  t.sensors = sensors;
  t.narx = ToNarxOptions(s.network, 0);
  t.narx.threads = Threads(o);  // one network: its JᵀJ over every core (same result for any count)
  auto last = std::chrono::steady_clock::now();
  return field::TrainField(ptrs, names, t, [&](int restart, const train::EpochReport& e) {
    if (o.progress && SecondsSince(last) > 5) {
      last = std::chrono::steady_clock::now();
      std::fprintf(stderr, "roadprof reproduce: field network restart %d epoch %d mse %.4g\n",
                   restart + 1, e.epoch, e.train_error);
    }
    return true;
  });
}

// `run` holds the truth (positions, road); `seen` what the estimators get.
FieldRowResult TestRow(const FieldStudyDefinition& s, const Fleet& fleet,
                       const field::FieldModel& model, const FieldRow& row, const vehicle::Run& run,
                       const vehicle::Run& seen, double prior_gd) {
  FieldRowResult r;
  r.row = row;
  r.speed_min_m_per_s = run.speed_m_per_s.minCoeff();
  r.speed_max_m_per_s = run.speed_m_per_s.maxCoeff();
  if (run.tyre_force_N.rows() > 0)
    r.airborne_fraction =
        static_cast<double>((run.tyre_force_N.rowwise().minCoeff().array() <= 0).count()) /
        static_cast<double>(run.tyre_force_N.rows());
  const field::FieldEstimate fe = field::EstimateField(model, seen, row.label);
  r.warning = fe.warning;
  const score::EstimatedTracks tracks =
      fleet.sensors ? score::EstimatedBy(*fleet.sensors) : score::EstimatedTracks{};
  const GridPair gn = OnGrid(s, run, fe.road_m, tracks);
  const auto truth_segments = ScoredSegments(s, gn, gn.truth.leftCols(2));
  r.network = Score(s, gn, truth_segments, &r.iri_true, &r.iri_network);
  r.null_baseline = NullScore(s, gn, truth_segments, Rng::Derive(row.seed, 99));
  r.x_m = Vec::LinSpaced(gn.count, gn.grid.At(gn.first), gn.grid.At(gn.first + gn.count - 1));
  r.truth_m = gn.truth_band.col(0).segment(gn.first, gn.count);
  r.network_m = gn.estimate_band.col(0).segment(gn.first, gn.count);
  if (s.kalman_rows) {
    const GridPair gk =
        OnGrid(s, run, KalmanEstimate(s, fleet, seen, row.noise_rms_m_per_s2, prior_gd), tracks);
    r.kalman = Score(s, gk, truth_segments, nullptr, &r.iri_kalman);
    r.kalman_m = gk.estimate_band.col(0).segment(gk.first, gk.count);
  }
  return r;
}

// [calibration]: the truth driven over a reference road of its own, the
// vehicle file calibrated to it (field_definition.h).
calibrate::CalibrationSummary CalibrateFleet(const FieldStudyDefinition& study, Fleet* fleet,
                                             int threads, const ReproduceOptions& options) {
  const CalibrationRunSpec& c = study.calibration;
  DriveSpec d;
  d.name = "calibration";
  d.road = Broadband(c.iso_class, 0, c.length_m, c.seed);
  d.knots = {c.speed_m_per_s};
  d.noise_rms = c.noise_rms_m_per_s2;
  d.noise_seed = c.seed;
  d.truth = true;
  const vehicle::Run run = Drive(*fleet, d, study.rate_hz);
  const vehicle::SensorSet set =
      fleet->sensors ? *fleet->sensors : vehicle::PaperSevenSensors(fleet->nominal);
  calibrate::CalibrationOptions co;
  co.free = c.free;
  co.threads = threads;
  Progress(options, "field study: calibrating the vehicle on a " + FormatNumber(c.length_m) +
                        " m class " + c.iso_class + " reference at " +
                        FormatNumber(c.speed_m_per_s) + " m/s");
  calibrate::CalibrationSummary s =
      calibrate::Calibrate(fleet->nominal, set, run, d.road, co, {"calibration run", "reference"});
  Progress(options, "field study: " + s.BriefReport());
  fleet->nominal = s.vehicle;
  return s;
}

}  // namespace

FieldStudyResult RunFieldStudy(const FieldStudyDefinition& study, const ReproduceOptions& options) {
  study.Validate();
  options.Validate();
  const auto t0 = std::chrono::steady_clock::now();
  ResultsFolder folder(options.out_dir, "--out");
  const std::string dir = folder.path();
  FieldStudyResult res;
  res.study = study;
  const vehicle::VehicleParams p = study.vehicle_file.empty()
                                       ? vehicle::DefaultJeep()
                                       : vehicle::ReadVehicleToml(study.vehicle_file);
  Fleet fleet{p, vehicle::ApplyVariant(p, study.truth_variant), std::nullopt};
  if (study.truth_contact_length_m > 0)
    fleet.truth.tyre.contact_length_m = study.truth_contact_length_m;
  if (!study.sensors_file.empty()) {
    namespace fs = std::filesystem;
    fs::path f(study.sensors_file);
    if (f.is_relative() && !study.source_dir.empty()) f = fs::path(study.source_dir) / f;
    fleet.sensors = vehicle::ReadSensorToml(f.string());
    fleet.sensors->Validate(p);
    res.estimated = score::EstimatedBy(*fleet.sensors);
  }
  const int threads = Threads(options);
  if (study.calibration.enabled) res.calibration = CalibrateFleet(study, &fleet, threads, options);
  const std::vector<DriveSpec> drives = CorpusDrives(study, p.wheelbase_m);
  Progress(options, "field study: driving " + std::to_string(drives.size()) + " training roads");
  const std::vector<vehicle::Run> runs = DriveAll(fleet, drives, study.rate_hz, threads);
  res.corpus_time_s = SecondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  Progress(options, "field study: training the field network");
  const field::FieldTrainResult trained =
      TrainOnCorpus(study, runs, drives, p.wheelbase_m, fleet.sensors, options);
  res.train_time_s = SecondsSince(t1);
  res.training = trained.network.summary;
  res.health = trained.network.health;
  res.healthy = trained.network.healthy;
  res.train_samples = trained.network.train_samples;
  res.trained_speed_min = trained.model.speed_min_m_per_s;
  res.trained_speed_max = trained.model.speed_max_m_per_s;
  if (!res.healthy)
    std::fprintf(stderr, "roadprof reproduce: warning: the field network collapsed\n");
  const auto t2 = std::chrono::steady_clock::now();
  const std::vector<FieldRow> rows = ExpandTests(study);
  std::vector<DriveSpec> tests;
  for (const auto& row : rows) tests.push_back(TestDrive(study, row, p.wheelbase_m));
  Progress(options, "field study: " + std::to_string(rows.size()) + " test rows");
  const std::vector<vehicle::Run> test_runs = DriveAll(fleet, tests, study.rate_hz, threads);
  std::vector<vehicle::Run> recorded_runs, seen_runs;
  for (size_t i = 0; i < rows.size(); ++i) {
    recorded_runs.push_back(RecordedRun(rows[i], test_runs[i]));
    seen_runs.push_back(rows[i].gps_update_hz > 0 ? SeenRun(recorded_runs[i]) : test_runs[i]);
  }
  res.rows.resize(rows.size());
  const double prior = CorpusGd(study.corpus);
  std::vector<std::function<void()>> tasks;
  for (size_t i = 0; i < rows.size(); ++i)
    tasks.push_back([&, i] {
      res.rows[i] =
          TestRow(study, fleet, trained.model, rows[i], test_runs[i], seen_runs[i], prior);
    });
  RunParallel(tasks, threads);
  res.test_time_s = SecondsSince(t2);
  res.total_time_s = SecondsSince(t0);
  std::vector<std::string> names;
  for (const auto& t : tests) names.push_back(t.name);
  WriteFieldResults(res, trained.model, names, recorded_runs, dir, options.write_figures);
  folder.Commit();
  return res;
}

}  // namespace roadprof::study
