#include "roadprof/study/reproduce.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/progress.h"
#include "roadprof/common/rng.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/plot/figure.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/signal/stats.h"
#include "roadprof/study/report.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::study {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

nn::NarxOptions ToNarxOptions(const StudyDefinition& s, const NetworkSpec& net) {
  nn::NarxOptions o;
  o.hidden = net.hidden;
  o.input_delays = nn::ParseDelays(net.input_delays, "network.input_delays");
  o.feedback_delays = nn::ParseDelays(net.feedback_delays, "network.feedback_delays");
  o.algorithm = net.algorithm;
  o.epochs = net.epochs;
  o.max_fail = net.max_fail;
  o.restarts = net.restarts;
  o.seed = net.seed;
  o.skip_s = s.skip_m / s.speed_m_per_s;
  o.Validate();
  return o;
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
                           ToNarxOptions(s, net));
  t.time_s = Seconds(t0);
  return t;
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

// Runs `tasks` on up to `threads` threads; each task is independent and
// writes only its own result, so the outcome does not depend on scheduling.
void RunParallel(std::vector<std::function<void()>>& tasks, int threads) {
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < tasks.size();) {
      try {
        tasks[i]();
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

// Scores a closed-loop estimate of a test run after the start-up transient.
CombinationResult Score(const StudyDefinition& s, const vehicle::Run& test, const Mat& estimate,
                        const Combination& c) {
  const RoadSpec& road = s.Road(c.test_road);
  ScoreOptions so;
  so.band_min_cycle_per_m = road.band_min_cycle_per_m;
  so.band_max_cycle_per_m = road.band_max_cycle_per_m;
  const WheelScores ws = ScoreWheels(test.road, estimate, test.x_m, s.skip_m, so);
  CombinationResult r;
  r.combination = c;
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

}  // namespace

void ReproduceOptions::Validate() const {
  Require(!out_dir.empty(), "--out", "must name a folder");
  Require(threads >= 0, "--threads", "must be >= 0 (0: one per core)");
}

StudyResult Reproduce(const StudyDefinition& study, const ReproduceOptions& options) {
  study.Validate();
  options.Validate();
  const auto t_start = std::chrono::steady_clock::now();
  const std::string& out = options.out_dir;
  // Fail before the work, not after it, when the figures cannot be drawn.
  if (options.write_figures) plot::FindGnuplot();
  const vehicle::VehicleParams vehicle = study.vehicle_file.empty()
                                             ? vehicle::DefaultJeep()
                                             : vehicle::ReadVehicleToml(study.vehicle_file);
  for (const char* sub : {"", "/roads", "/runs", "/models", "/estimates", "/figures"})
    io::MakeDirectories(out + sub);

  StudyResult result;
  result.study = study;
  result.vehicle_description = study.vehicle_file.empty()
                                   ? "the built-in jeep (data/vehicles/jeep.toml)"
                                   : study.vehicle_file;

  // Roads and runs.
  std::map<std::string, vehicle::Run> runs;
  {
    Progress bar("roads and runs", options.progress);
    double t_roads = 0, t_sim = 0;
    for (size_t i = 0; i < study.roads.size(); ++i) {
      const RoadSpec& spec = study.roads[i];
      auto t0 = std::chrono::steady_clock::now();
      road::SynthesisOptions so;
      so.gd_n0_m3 = spec.gd_n0_m3;
      so.road_class = spec.iso_class.empty() ? "C" : spec.iso_class;
      so.length_m = spec.length_m;
      so.spacing_m = spec.spacing_m;
      so.n_min_cpm = spec.band_min_cycle_per_m;
      so.n_max_cpm = spec.band_max_cycle_per_m;
      so.tracks = 2;
      so.seed = spec.seed;
      so.amplitudes = spec.amplitudes;
      const road::RoadProfile road = road::SynthesizeRoad(so);
      road::WriteRoadCsv(
          out + "/roads/" + spec.name + ".csv", road,
          {"roadprof reproduce: study '" + study.name + "', road '" + spec.name +
           "', ISO 8608 class " + so.road_class + ", seed " + std::to_string(spec.seed)});
      t_roads += Seconds(t0);
      t0 = std::chrono::steady_clock::now();
      vehicle::SimulationOptions sim;
      sim.speed_m_per_s = study.speed_m_per_s;
      sim.rate_hz = study.rate_hz;
      sim.noise_rms_m_per_s2 = study.noise_rms_m_per_s2;
      sim.seed = Rng::Derive(study.noise_seed, i);
      vehicle::Run run = vehicle::Simulate(vehicle, road, sim);
      vehicle::WriteRunCsv(out + "/runs/" + spec.name + ".csv", run,
                           {"roadprof reproduce: the vehicle over road '" + spec.name + "' at " +
                            std::to_string(study.speed_m_per_s) + " m/s"});
      t_sim += Seconds(t0);
      RoadRunSummary rs;
      rs.name = spec.name;
      rs.rms_left_m = signal::Rms(road.left_m);
      rs.rms_right_m = signal::Rms(road.right_m);
      const Eigen::Index airborne = (run.tyre_force_N.array() <= 0.0).count();
      rs.airborne_fraction =
          static_cast<double>(airborne) / std::max<Eigen::Index>(1, run.tyre_force_N.size());
      rs.max_wheel_acc_m_per_s2 = run.acc.leftCols(4).cwiseAbs().maxCoeff();
      result.roads.push_back(rs);
      runs.emplace(spec.name, std::move(run));
      bar.Update(static_cast<double>(i + 1) / study.roads.size(), spec.name);
    }
    result.roads_time_s = t_roads;
    result.simulate_time_s = t_sim;
  }

  // Networks: one task per combination, then the comparison variants on one
  // combination (other trainers; the paper's own NARX).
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
      variants.push_back(
          {"paper's NARX (" + net.algorithm + ", inputs 0:2, feedback 1:2)", net, true});
    }
  }
  result.combinations.resize(study.combinations.size());
  std::vector<ComparisonRow> variant_rows(variants.size());
  // Progress: one line per finished network (several train at once).
  std::mutex report_mutex;
  int done = 0;
  const int total = static_cast<int>(study.combinations.size() + variants.size());
  const auto t_train = std::chrono::steady_clock::now();
  if (options.progress)
    std::fprintf(stderr, "training %d networks on %d thread(s)...\n", total,
                 options.threads > 0 ? options.threads
                                     : static_cast<int>(std::thread::hardware_concurrency()));
  auto report = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(report_mutex);
    ++done;
    if (options.progress)
      std::fprintf(stderr, "  [%d/%d %5.1fs] %s\n", done, total, Seconds(t_train), line.c_str());
  };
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
  std::vector<std::function<void()>> tasks;
  for (const auto& group : groups) {
    tasks.push_back([&, group] {
      const Trained t = TrainOn(study, runs, study.combinations[group.front()], study.network);
      for (size_t i : group) {
        const Combination& c = study.combinations[i];
        const vehicle::Run& test = runs.at(c.test_road);
        const auto t0 = std::chrono::steady_clock::now();
        // Closed loop, from the seven accelerations alone.
        const Mat estimate = nn::EstimateClosedLoop(t.result.model, test.acc);
        const double t_est = Seconds(t0);
        CombinationResult r = Score(study, test, estimate, c);
        r.train_classes = ClassesOf(study, c.train_roads);
        r.test_class = study.Road(c.test_road).iso_class;
        r.algorithm = study.network.algorithm;
        r.training = t.result.summary;
        r.train_time_s = t.time_s;
        r.estimate_time_s = t_est;
        char line[240];
        std::snprintf(line, sizeof line,
                      "combination %d: closed-loop r = %.3f (mean of 4 wheels), fl %.3f; %s", c.id,
                      r.mean_time_correlation, r.wheels[0].time_correlation,
                      r.training.BriefReport().c_str());
        result.combinations[i] = std::move(r);
        const std::string id = std::to_string(c.id);
        nn::SaveNarx(out + "/models/combination_" + id + ".json", t.result.model);
        Mat est_file(estimate.rows(), 6);
        est_file.col(0) = test.t_s;
        est_file.col(1) = test.x_m;
        est_file.rightCols(4) = estimate;
        io::WriteCsv(out + "/estimates/combination_" + id + ".csv",
                     {"t_s", "x_m", "road_fl", "road_fr", "road_rl", "road_rr"}, est_file,
                     {"closed-loop estimate of road '" + c.test_road +
                      "' by the network of combination " + id});
        report(line);
      }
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
      char line[200];
      std::snprintf(line, sizeof line, "variant %s on combination %d: closed-loop r = %.3f",
                    var.label.c_str(), compare->id, r.mean_time_correlation);
      report(line);
    });
  }
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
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
  return result;
}

}  // namespace roadprof::study
