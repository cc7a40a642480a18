#include "roadprof/study/reproduce.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>
#include <thread>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/progress.h"
#include "roadprof/common/rng.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/plot/figure.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/signal/stats.h"
#include "roadprof/study/estimate_file.h"
#include "roadprof/study/parallel.h"
#include "roadprof/study/report.h"
#include "roadprof/study/results_folder.h"
#include "roadprof/study/run_identity.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::study {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Trained {
  nn::NarxTrainResult result;
  double time_s = 0;
};

// Trains one network on a combination's training runs (each its own
// sequence). Thread-safe: touches nothing shared but the const inputs.
Trained TrainOn(const StudyDefinition& s, const std::map<std::string, vehicle::Run>& runs,
                const Combination& c, const NetworkSpec& net) {
  std::vector<nn::NarxSequence> seqs;
  for (const auto& name : c.train_roads) {
    const vehicle::Run& run = runs.at(name);
    seqs.push_back({name, run.acc, run.road});
  }
  const auto t0 = std::chrono::steady_clock::now();
  Trained t;
  t.result = nn::TrainNarx(seqs, s.rate_hz, nn::AccChannelNames(), nn::RoadChannelNames(),
                           ToNarxOptions(net, s.skip_m / s.speed_m_per_s));
  t.time_s = Seconds(t0);
  // Every restart collapsed (nn::NetworkHealth): the row is still scored --
  // a study reports what happened -- but never as a converged network.
  if (!t.result.healthy) {
    t.result.summary.message =
        "COLLAPSED (every restart saturated or constant): " + t.result.summary.message;
    std::fprintf(stderr, "roadprof reproduce: warning: the network of combination %d collapsed\n",
                 c.id);
  }
  return t;
}

// Wall-clock times are kept out of result files, so that two runs of one
// study give identical files (timings go to timings.json).
void DropTimes(nlohmann::json& j) {
  if (j.is_object()) {
    j.erase("time_s");
    for (auto& [k, v] : j.items()) DropTimes(v);
  } else if (j.is_array()) {
    for (auto& v : j) DropTimes(v);
  }
}

// One row of the comparison table from a scored combination.
ComparisonRow MakeRow(const std::string& label, const NetworkSpec& net, const CombinationResult& r,
                      const train::TrainSummary& training) {
  ComparisonRow row;
  row.label = label;
  row.algorithm = net.algorithm;
  row.input_delays = net.input_delays;
  row.feedback_delays = net.feedback_delays;
  row.combination = r.combination.id;
  row.mean_time_correlation = r.mean_time_correlation;
  row.left_front_time_correlation = r.wheels[0].time_correlation;
  row.mean_psd_log_correlation = r.mean_psd_log_correlation;
  row.training = training;
  return row;
}

// Scores an estimate of a test run after the start-up transient.
CombinationResult Score(const StudyDefinition& s, const vehicle::Run& test, const Mat& estimate,
                        const Combination& c) {
  const RoadSpec& road = s.Road(c.test_road);
  ScoreOptions so;
  so.band_min_cycle_per_m = road.band_min_cycle_per_m;
  so.band_max_cycle_per_m = road.band_max_cycle_per_m;
  const WheelScores ws = ScoreWheels(test.road, estimate, test.x_m, s.skip_m, so);
  CombinationResult r;
  r.combination = c;
  r.scores = ws;
  r.wheels = ws.wheels;
  r.mean_time_correlation = ws.mean_time_correlation;
  r.mean_psd_log_correlation = ws.mean_psd_log_correlation;
  r.mean_psd_linear_correlation = ws.mean_psd_linear_correlation;
  const Eigen::Index m = test.x_m.size() - ws.first;
  r.spacing_m = ws.spacing_m;
  r.x_m = test.x_m.segment(ws.first, m);
  r.truth_m = test.road.middleRows(ws.first, m);
  r.estimate_m = estimate.middleRows(ws.first, m);
  return r;
}

std::string ClassesOf(const StudyDefinition& s, const std::vector<std::string>& roads) {
  std::string out;
  for (const auto& name : roads) out += (out.empty() ? "" : " ") + s.Road(name).iso_class;
  return out;
}

road::RoadProfile SynthesizeSpec(const RoadSpec& spec) {
  return road::SynthesizeRoad(ToSynthesisOptions(spec));
}

vehicle::Run Drive(const StudyDefinition& study, const vehicle::VehicleParams& v,
                   const road::RoadProfile& road, size_t road_index) {
  vehicle::SimulationOptions sim;
  sim.speed_m_per_s = study.speed_m_per_s;
  sim.rate_hz = study.rate_hz;
  sim.noise_rms_m_per_s2 = study.noise_rms_m_per_s2;
  sim.seed = Rng::Derive(study.noise_seed, road_index);
  return vehicle::Simulate(v, road, sim);
}

RoadRunSummary Summarise(const std::string& name, const road::RoadProfile& road,
                         const vehicle::Run& run) {
  RoadRunSummary rs;
  rs.name = name;
  rs.rms_left_m = signal::Rms(road.left_m);
  rs.rms_right_m = signal::Rms(road.right_m);
  const Eigen::Index airborne = (run.tyre_force_N.array() <= 0.0).count();
  rs.airborne_fraction =
      static_cast<double>(airborne) / std::max<Eigen::Index>(1, run.tyre_force_N.size());
  rs.max_wheel_acc_m_per_s2 = run.acc.leftCols(4).cwiseAbs().maxCoeff();
  return rs;
}

// The seed of the null-baseline road of a test road: derived from its seed,
// and never one of the study's own road seeds.
std::uint64_t NullSeed(const StudyDefinition& s, const RoadSpec& test) {
  std::uint64_t seed = Rng::Derive(test.seed, 0x6e756c6cu);  // "null"
  auto used = [&](std::uint64_t v) {
    for (const auto& r : s.roads)
      if (r.seed == v) return true;
    return false;
  };
  while (used(seed)) ++seed;
  return seed;
}

std::string FileStem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string f = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = f.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? f : f.substr(0, dot);
}

// The estimate file of a combination, with the test run's identity.
void WriteEstimate(const std::string& path, const vehicle::Run& test, const Mat& estimate,
                   const std::string& what) {
  RunIdentity id;
  id.channels = nn::AccChannelNames();
  id.rows = test.acc.rows();
  id.hash = HashColumns(test.acc);
  WriteEstimateFile(path, {test.t_s, test.x_m, nn::RoadChannelNames(), estimate, {what}, id});
}

void SaveModel(const std::string& path, nn::NarxModel model) {
  DropTimes(model.training);
  nn::SaveNarx(path, model);
}

}  // namespace

nn::NarxOptions ToNarxOptions(const NetworkSpec& net, double skip_s) {
  nn::NarxOptions o;
  o.hidden = net.hidden;
  o.input_delays = nn::ParseDelays(net.input_delays, "network.input_delays");
  o.feedback_delays = nn::ParseDelays(net.feedback_delays, "network.feedback_delays");
  o.algorithm = net.algorithm;
  o.epochs = net.epochs;
  o.max_fail = net.max_fail;
  o.restarts = net.restarts;
  o.seed = net.seed;
  o.skip_s = skip_s;
  o.closed_loop_epochs = net.closed_loop_epochs;
  o.closed_loop_window_s = net.closed_loop_window_s;
  o.Validate();
  return o;
}

void ReproduceOptions::Validate() const {
  Require(!out_dir.empty(), "--out", "must name a folder");
  Require(threads >= 0 && threads <= kMaxThreads, "--threads",
          "must be in 0.." + std::to_string(kMaxThreads) + " (0: one per core)");
}

StudyResult Reproduce(const StudyDefinition& study, const ReproduceOptions& options) {
  study.Validate();
  options.Validate();
  const auto t_start = std::chrono::steady_clock::now();
  // Fail before the work, not after it, when the figures cannot be drawn.
  if (options.write_figures) plot::FindGnuplot();
  const vehicle::VehicleParams vehicle = study.vehicle_file.empty()
                                             ? vehicle::DefaultJeep()
                                             : vehicle::ReadVehicleToml(study.vehicle_file);
  const std::string vehicle_name =
      study.vehicle_file.empty() ? std::string("jeep") : FileStem(study.vehicle_file);
  StudyResult result;
  result.study = study;
  result.vehicle_description = study.vehicle_file.empty()
                                   ? "the built-in jeep (data/vehicles/jeep.toml)"
                                   : study.vehicle_file;
  // The sensitivity vehicle, read now so that a bad file is refused before
  // any work; a missing one skips the row with a note.
  std::optional<vehicle::VehicleParams> other_vehicle;
  const Combination* sens_combination = nullptr;
  if (!study.sensitivity_vehicle_file.empty()) {
    if (!std::filesystem::exists(study.sensitivity_vehicle_file)) {
      result.sensitivity_note = "skipped: the vehicle file " + study.sensitivity_vehicle_file +
                                " does not exist (paths are relative to the working folder; "
                                "run from the repository folder)";
      if (options.progress)
        std::fprintf(stderr, "sensitivity row %s\n", result.sensitivity_note.c_str());
    } else {
      other_vehicle = vehicle::ReadVehicleToml(study.sensitivity_vehicle_file);
      for (const auto& k : study.combinations)
        if (k.id == study.sensitivity_combination) sens_combination = &k;
    }
  }

  // Everything is written into a fresh folder beside --out, swapped in at the end.
  ResultsFolder folder(options.out_dir, "--out");
  const std::string& out = folder.path();
  for (const char* sub :
       {"/roads", "/roads/null_baseline", "/runs", "/models", "/estimates", "/figures"})
    io::MakeDirectories(out + sub);
  if (other_vehicle) io::MakeDirectories(out + "/runs/sensitivity");

  // Roads and runs.
  std::map<std::string, road::RoadProfile> roads;
  std::map<std::string, vehicle::Run> runs;
  {
    Progress bar("roads and runs", options.progress);
    double t_roads = 0, t_sim = 0;
    for (size_t i = 0; i < study.roads.size(); ++i) {
      const RoadSpec& spec = study.roads[i];
      auto t0 = std::chrono::steady_clock::now();
      road::RoadProfile road = SynthesizeSpec(spec);
      road::WriteRoadCsv(out + "/roads/" + spec.name + ".csv", road,
                         {"roadprof reproduce: study '" + study.name + "', road '" + spec.name +
                          "', ISO 8608 class " + (spec.iso_class.empty() ? "C" : spec.iso_class) +
                          ", seed " + std::to_string(spec.seed)});
      t_roads += Seconds(t0);
      t0 = std::chrono::steady_clock::now();
      vehicle::Run run = Drive(study, vehicle, road, i);
      vehicle::WriteRunCsv(out + "/runs/" + spec.name + ".csv", run,
                           {"roadprof reproduce: the vehicle over road '" + spec.name + "' at " +
                            std::to_string(study.speed_m_per_s) + " m/s"});
      t_sim += Seconds(t0);
      result.roads.push_back(Summarise(spec.name, road, run));
      runs.emplace(spec.name, std::move(run));
      roads.emplace(spec.name, std::move(road));
      bar.Update(static_cast<double>(i + 1) / study.roads.size(), spec.name);
    }
    result.roads_time_s = t_roads;
    result.simulate_time_s = t_sim;
  }

  // Null baselines, one per test road: an independent road of its class and
  // length driven by the same vehicle; its road_* columns are scored against
  // the test run's truth exactly as an estimate is.
  struct Null {
    std::uint64_t seed = 0;
    vehicle::Run run, other_run;  // with the study's vehicle, and the sensitivity one
  };
  std::map<std::string, Null> nulls;
  for (const auto& c : study.combinations) {
    if (nulls.count(c.test_road)) continue;
    RoadSpec spec = study.Road(c.test_road);
    Null n;
    n.seed = spec.seed = NullSeed(study, spec);
    const road::RoadProfile road = SynthesizeSpec(spec);
    road::WriteRoadCsv(out + "/roads/null_baseline/" + c.test_road + ".csv", road,
                       {"roadprof reproduce: null baseline of road '" + c.test_road +
                        "': an independent road of its class and length, seed " +
                        std::to_string(n.seed) + ", used nowhere else"});
    StudyDefinition quiet = study;
    quiet.noise_rms_m_per_s2 = 0;  // only the road_* columns are used
    n.run = Drive(quiet, vehicle, road, 0);
    if (other_vehicle && sens_combination != nullptr && sens_combination->test_road == c.test_road)
      n.other_run = Drive(quiet, *other_vehicle, road, 0);
    nulls.emplace(c.test_road, std::move(n));
  }
  auto null_scores = [&](const vehicle::Run& test, const Combination& c, bool other) {
    const Null& n = nulls.at(c.test_road);
    const Mat& null_road = other ? n.other_run.road : n.run.road;
    const RoadSpec& road = study.Road(c.test_road);
    ScoreOptions so;
    so.band_min_cycle_per_m = road.band_min_cycle_per_m;
    so.band_max_cycle_per_m = road.band_max_cycle_per_m;
    const Eigen::Index rows = std::min(test.road.rows(), null_road.rows());
    return ScoreWheels(test.road.topRows(rows), null_road.topRows(rows), test.x_m.head(rows),
                       study.skip_m, so);
  };

  // The sensitivity runs: the combination's roads driven by the other vehicle.
  std::map<std::string, vehicle::Run> other_runs;
  if (other_vehicle && sens_combination != nullptr) {
    std::vector<std::string> names = sens_combination->train_roads;
    names.push_back(sens_combination->test_road);
    for (const auto& name : names) {
      size_t index = 0;
      while (study.roads[index].name != name) ++index;
      vehicle::Run run = Drive(study, *other_vehicle, roads.at(name), index);
      vehicle::WriteRunCsv(out + "/runs/sensitivity/" + name + ".csv", run,
                           {"roadprof reproduce: vehicle " + study.sensitivity_vehicle_file +
                            " over road '" + name + "' (sensitivity row)"});
      result.sensitivity_roads.push_back(Summarise(name, roads.at(name), run));
      other_runs.emplace(name, std::move(run));
    }
  }

  // Networks. Comparison variants on one combination (other trainers; the
  // paper's own NARX trained open loop only).
  struct Variant {
    std::string label;
    NetworkSpec net;
    bool open_loop_diagnostic = false;
  };
  std::vector<Variant> variants;
  const Combination* compare = nullptr;
  for (const auto& k : study.combinations)
    if (k.id == study.compare_combination) compare = &k;
  if (compare != nullptr) {
    for (const std::string& alg : study.compare_algorithms) {
      if (alg == study.network.algorithm) continue;  // the combination's own run
      NetworkSpec net = study.network;
      net.algorithm = alg;
      variants.push_back({alg, net, false});
    }
    if (study.compare_paper_network) {
      NetworkSpec net = study.network;
      net.input_delays = "0:2";
      net.feedback_delays = "1:2";
      net.closed_loop_epochs = 0;
      variants.push_back(
          {"paper's NARX (" + net.algorithm + ", inputs 0:2, feedback 1:2, open loop only)", net,
           true});
    }
  }
  result.combinations.resize(study.combinations.size());
  if (study.paper_network_rows) result.paper_network.resize(study.combinations.size());
  std::vector<ComparisonRow> variant_rows(variants.size());
  // Combinations that train on the same roads share one network (Table 2's
  // 2 and 3 train on road 2; 4 and 5 on roads 1 and 2): one task per
  // distinct training set, which then estimates each of its test roads.
  std::vector<std::vector<size_t>> groups;
  for (size_t i = 0; i < study.combinations.size(); ++i) {
    bool placed = false;
    for (auto& g : groups)
      if (study.combinations[g.front()].train_roads == study.combinations[i].train_roads) {
        g.push_back(i);
        placed = true;
      }
    if (!placed) groups.push_back({i});
  }
  // Progress: one line per finished network (several train at once).
  std::mutex report_mutex;
  int done = 0;
  // One progress line per scored combination and variant.
  const int total =
      static_cast<int>(study.combinations.size() *
                           (1 + (study.paper_network_rows ? 1 : 0) + (study.kalman_rows ? 1 : 0)) +
                       variants.size() + (other_runs.empty() ? 0 : 1));
  const int networks = static_cast<int>(groups.size() * (study.paper_network_rows ? 2 : 1) +
                                        variants.size() + (other_runs.empty() ? 0 : 1));
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int threads = std::min(options.threads > 0 ? options.threads : hardware, networks);
  const auto t_train = std::chrono::steady_clock::now();
  if (options.progress)
    std::fprintf(stderr, "training %d networks on %d thread(s)...\n", networks, threads);
  auto report = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(report_mutex);
    ++done;
    if (options.progress)
      std::fprintf(stderr, "  [%d/%d %5.1fs] %s\n", done, total, Seconds(t_train), line.c_str());
  };
  // One combination's estimate from a trained network: scored, its model and
  // estimate written under `prefix`.
  auto finish = [&](const Trained& t, const Combination& c, const vehicle::Run& test,
                    const NetworkSpec& net, const std::string& network,
                    const std::string& vehicle_label, bool other, const std::string& prefix) {
    const auto t0 = std::chrono::steady_clock::now();
    // Closed loop, from the seven accelerations alone.
    const Mat estimate = nn::EstimateClosedLoop(t.result.model, test.acc);
    const double t_est = Seconds(t0);
    CombinationResult r = Score(study, test, estimate, c);
    r.network = network;
    r.vehicle = vehicle_label;
    r.null_baseline = null_scores(test, c, other);
    r.null_seed = nulls.at(c.test_road).seed;
    r.train_classes = ClassesOf(study, c.train_roads);
    r.test_class = study.Road(c.test_road).iso_class;
    r.algorithm = net.algorithm;
    r.training = t.result.summary;
    r.closed_loop_training = t.result.closed_loop_summary;
    r.train_time_s = t.time_s;
    r.estimate_time_s = t_est;
    const std::string id = std::to_string(c.id);
    SaveModel(out + "/models/" + prefix + id + ".json", t.result.model);
    WriteEstimate(out + "/estimates/" + prefix + id + ".csv", test, estimate,
                  "closed-loop estimate of road '" + c.test_road + "' by the " + network +
                      " network of combination " + id +
                      (other ? " (vehicle " + study.sensitivity_vehicle_file + ")" : ""));
    char line[300];
    std::snprintf(line, sizeof line,
                  "%s%s network, combination %d: closed-loop r = %.3f (mean of 4 wheels), fl "
                  "%.3f; %s",
                  other ? "sensitivity: " : "", network.c_str(), c.id, r.mean_time_correlation,
                  r.wheels[0].time_correlation, r.training.BriefReport().c_str());
    report(line);
    return r;
  };
  std::vector<std::function<void()>> tasks;
  // The paper's network (open then closed loop) takes longest: first.
  if (study.paper_network_rows)
    for (const auto& group : groups)
      tasks.push_back([&, group] {
        const Trained t =
            TrainOn(study, runs, study.combinations[group.front()], study.paper_network);
        for (size_t i : group)
          result.paper_network[i] = finish(
              t, study.combinations[i], runs.at(study.combinations[i].test_road),
              study.paper_network, "paper_narx", vehicle_name, false, "paper_narx_combination_");
      });
  for (const auto& group : groups)
    tasks.push_back([&, group] {
      const Trained t = TrainOn(study, runs, study.combinations[group.front()], study.network);
      for (size_t i : group)
        result.combinations[i] =
            finish(t, study.combinations[i], runs.at(study.combinations[i].test_road),
                   study.network, "default", vehicle_name, false, "combination_");
    });
  if (!other_runs.empty()) {
    result.sensitivity.resize(1);
    tasks.push_back([&] {
      const Trained t = TrainOn(study, other_runs, *sens_combination, study.network);
      result.sensitivity[0] = finish(
          t, *sens_combination, other_runs.at(sens_combination->test_road), study.network,
          "default", FileStem(study.sensitivity_vehicle_file), true, "sensitivity_combination_");
    });
  }
  for (size_t v = 0; v < variants.size(); ++v) {
    tasks.push_back([&, v] {
      const Variant& var = variants[v];
      const Trained t = TrainOn(study, runs, *compare, var.net);
      const vehicle::Run& test = runs.at(compare->test_road);
      const CombinationResult r =
          Score(study, test, nn::EstimateClosedLoop(t.result.model, test.acc), *compare);
      ComparisonRow& row = variant_rows[v];
      row = MakeRow(var.label, var.net, r, t.result.summary);
      if (var.open_loop_diagnostic) {
        // Labelled diagnostic: the true past profiles fed back.
        const CombinationResult o =
            Score(study, test, nn::RunOpenLoop(t.result.model, test.acc, test.road), *compare);
        row.open_loop_mean_time_correlation = o.mean_time_correlation;
      }
      char line[240];
      std::snprintf(line, sizeof line, "variant %s on combination %d: closed-loop r = %.3f",
                    var.label.c_str(), compare->id, r.mean_time_correlation);
      report(line);
    });
  }
  // The Kalman smoother: no training, one estimate per combination, its road
  // prior from the training roads (what a network would have learnt from).
  if (study.kalman_rows) {
    result.kalman.resize(study.combinations.size());
    for (size_t i = 0; i < study.combinations.size(); ++i)
      tasks.push_back([&, i] {
        const Combination& c = study.combinations[i];
        const vehicle::Run& test = runs.at(c.test_road);
        kalman::RoadSmootherOptions ko;
        ko.noise_rms_m_per_s2 = study.kalman_noise_rms_m_per_s2;
        double log_gd = 0;
        for (const auto& name : c.train_roads) {
          const RoadSpec& spec = study.Road(name);
          log_gd += std::log(spec.gd_n0_m3 > 0 ? spec.gd_n0_m3
                                               : road::IsoClassOf(spec.iso_class).geometric_mean);
        }
        ko.gd_n0_m3 = std::exp(log_gd / static_cast<double>(c.train_roads.size()));
        const auto t0 = std::chrono::steady_clock::now();
        const kalman::RoadEstimate e = kalman::EstimateRoad(
            vehicle, test.acc, Vec::Constant(test.t_s.size(), study.speed_m_per_s), test.x_m,
            study.rate_hz, ko);
        CombinationResult r = Score(study, test, e.road_m, c);
        r.network = "kalman";
        r.vehicle = vehicle_name;
        r.null_baseline = null_scores(test, c, false);
        r.null_seed = nulls.at(c.test_road).seed;
        r.train_classes = ClassesOf(study, c.train_roads);
        r.test_class = study.Road(c.test_road).iso_class;
        r.algorithm = "kalman";
        r.estimate_time_s = Seconds(t0);
        r.kalman_mean_nis = e.summary.mean_nis;
        WriteEstimate(out + "/estimates/kalman_combination_" + std::to_string(c.id) + ".csv", test,
                      e.road_m,
                      "estimate of road '" + c.test_road + "' by the Kalman smoother (prior " +
                          FormatNumber(ko.gd_n0_m3) + " m^3 from the training roads); " +
                          e.summary.BriefReport());
        char line[300];
        std::snprintf(line, sizeof line,
                      "kalman smoother, combination %d: r = %.3f (mean of 4 wheels), fl %.3f; %s",
                      c.id, r.mean_time_correlation, r.wheels[0].time_correlation,
                      e.summary.BriefReport().c_str());
        report(line);
        result.kalman[i] = std::move(r);
      });
  }
  RunParallel(tasks, threads);

  // The comparison table: the main trainer's own result first, then variants.
  if (compare != nullptr) {
    for (const CombinationResult& r : result.combinations)
      if (r.combination.id == compare->id)
        result.comparison.push_back(MakeRow(study.network.algorithm, study.network, r, r.training));
    for (auto& row : variant_rows) result.comparison.push_back(std::move(row));
  }

  io::WriteFileAtomic(out + "/study.toml", StudyToToml(study));
  WriteTable3(result, out);
  result.total_time_s = Seconds(t_start);
  if (options.write_figures) WriteFigures(result, out);
  WriteReport(result, out);
  WriteTimings(result, out);
  folder.Commit();
  return result;
}

}  // namespace roadprof::study
