#include "roadprof/study/reproduce.h"

#include <fcntl.h>  // renameat2
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>
#include <thread>

#include "roadprof/common/channels.h"
#include "roadprof/common/clock.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/progress.h"
#include "roadprof/common/rng.h"
#include "roadprof/common/version.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/json_file.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/plot/figure.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/signal/stats.h"
#include "roadprof/study/figures.h"
#include "roadprof/study/parallel.h"
#include "roadprof/study/report.h"
#include "roadprof/study/results_folder.h"
#include "roadprof/train/summary_json.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::study {
namespace {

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
  t.time_s = SecondsSince(t0);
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
  row.algorithm = train::TrainerName(net.algorithm);
  row.input_delays = nn::DelaysText(net.input_delays);
  row.feedback_delays = nn::DelaysText(net.feedback_delays);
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
  score::ScoreOptions so;
  so.band_min_cycle_per_m = road.synthesis.n_min_cpm;
  so.band_max_cycle_per_m = road.synthesis.n_max_cpm;
  const score::WheelScores ws = score::ScoreWheels(test.road, estimate, test.x_m, s.skip_m, so);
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
  for (const auto& name : roads)
    out += (out.empty() ? "" : " ") + road::IsoClassText(s.Road(name).synthesis.road_class);
  return out;
}

road::RoadProfile SynthesizeSpec(const RoadSpec& spec) {
  return road::SynthesizeRoad(spec.synthesis);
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
  std::uint64_t seed = Rng::Derive(test.synthesis.seed, 0x6e756c6cu);  // "null"
  auto used = [&](std::uint64_t v) {
    for (const auto& r : s.roads)
      if (r.synthesis.seed == v) return true;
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
  score::WriteEstimateFile(path, {test.t_s,
                                  test.x_m,
                                  nn::RoadChannelNames(),
                                  estimate,
                                  {what},
                                  score::RunIdentityOf(nn::AccChannelNames(), test.acc)});
}

void SaveModel(const std::string& path, nn::NarxModel model) {
  DropTimes(model.training);
  nn::SaveNarx(path, model);
}

// ---------------------------------------------------------------------------
// Step 1: the vehicles, read before any work so that a bad file is refused
// first.

struct Vehicles {
  vehicle::VehicleParams main;
  std::string name;         // "jeep" or the vehicle file's stem
  std::string description;  // for the report
  // The sensitivity vehicle, if its file exists, and its combination.
  std::optional<vehicle::VehicleParams> other;
  const Combination* sensitivity = nullptr;
  std::string sensitivity_note;  // why there is no sensitivity row (a missing file)
};

Vehicles ReadVehicles(const StudyDefinition& study) {
  Vehicles v;
  const bool jeep = study.vehicle_file.empty();
  v.main = jeep ? vehicle::DefaultJeep() : vehicle::ReadVehicleToml(study.vehicle_file);
  v.name = jeep ? std::string("jeep") : FileStem(study.vehicle_file);
  v.description = jeep ? "the built-in jeep (data/vehicles/jeep.toml)" : study.vehicle_file;
  if (study.sensitivity_vehicle_file.empty()) return v;
  if (!std::filesystem::exists(study.sensitivity_vehicle_file)) {
    v.sensitivity_note = "skipped: the vehicle file " + study.sensitivity_vehicle_file +
                         " does not exist (paths are relative to the working folder; "
                         "run from the repository folder)";
    return v;
  }
  v.other = vehicle::ReadVehicleToml(study.sensitivity_vehicle_file);
  for (const auto& k : study.combinations)
    if (k.id == study.sensitivity_combination) v.sensitivity = &k;
  return v;
}

// ---------------------------------------------------------------------------
// Step 2: roads and runs. With `out`, each is written into out/roads and
// out/runs and summarised into *result; a training job writes nothing.

struct Simulation {
  std::map<std::string, road::RoadProfile> roads;
  std::map<std::string, vehicle::Run> runs;        // the study's vehicle
  std::map<std::string, vehicle::Run> other_runs;  // the sensitivity combination's roads
};

void SimulateRoads(const StudyDefinition& study, const Vehicles& v, const std::string& out,
                   bool progress, Simulation* sim, StudyResult* result) {
  Progress bar("roads and runs", progress);
  double t_roads = 0, t_sim = 0;
  for (size_t i = 0; i < study.roads.size(); ++i) {
    const RoadSpec& spec = study.roads[i];
    auto t0 = std::chrono::steady_clock::now();
    road::RoadProfile road = SynthesizeSpec(spec);
    if (!out.empty())
      road::WriteRoadCsv(
          out + "/roads/" + spec.name + ".csv", road,
          {"roadprof reproduce: study '" + study.name + "', road '" + spec.name +
           "', ISO 8608 class " +
           std::string(1, spec.synthesis.road_class ? spec.synthesis.road_class : 'C') + ", seed " +
           std::to_string(spec.synthesis.seed)});
    t_roads += SecondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    vehicle::Run run = Drive(study, v.main, road, i);
    if (!out.empty())
      vehicle::WriteRunCsv(out + "/runs/" + spec.name + ".csv", run,
                           {"roadprof reproduce: the vehicle over road '" + spec.name + "' at " +
                            std::to_string(study.speed_m_per_s) + " m/s"});
    t_sim += SecondsSince(t0);
    if (result != nullptr) result->roads.push_back(Summarise(spec.name, road, run));
    sim->runs.emplace(spec.name, std::move(run));
    sim->roads.emplace(spec.name, std::move(road));
    bar.Update(static_cast<double>(i + 1) / study.roads.size(), spec.name);
  }
  if (result != nullptr) {
    result->roads_time_s = t_roads;
    result->simulate_time_s = t_sim;
  }
}

// The sensitivity runs: the combination's roads driven by the other vehicle.
void SimulateSensitivity(const StudyDefinition& study, const Vehicles& v, const std::string& out,
                         Simulation* sim, StudyResult* result) {
  if (!v.other || v.sensitivity == nullptr) return;
  std::vector<std::string> names = v.sensitivity->train_roads;
  names.push_back(v.sensitivity->test_road);
  for (const auto& name : names) {
    size_t index = 0;
    while (study.roads[index].name != name) ++index;
    vehicle::Run run = Drive(study, *v.other, sim->roads.at(name), index);
    if (!out.empty())
      vehicle::WriteRunCsv(out + "/runs/sensitivity/" + name + ".csv", run,
                           {"roadprof reproduce: vehicle " + study.sensitivity_vehicle_file +
                            " over road '" + name + "' (sensitivity row)"});
    if (result != nullptr)
      result->sensitivity_roads.push_back(Summarise(name, sim->roads.at(name), run));
    sim->other_runs.emplace(name, std::move(run));
  }
}

// ---------------------------------------------------------------------------
// Step 3: null baselines, one per test road: an independent road of its
// class and length driven by the same vehicle; its road_* columns are scored
// against the test run's truth exactly as an estimate is.

struct Null {
  std::uint64_t seed = 0;
  vehicle::Run run, other_run;  // with the study's vehicle, and the sensitivity one
};
using Nulls = std::map<std::string, Null>;

Nulls MakeNulls(const StudyDefinition& study, const Vehicles& v, const std::string& out) {
  Nulls nulls;
  for (const auto& c : study.combinations) {
    if (nulls.count(c.test_road)) continue;
    RoadSpec spec = study.Road(c.test_road);
    Null n;
    n.seed = spec.synthesis.seed = NullSeed(study, spec);
    const road::RoadProfile road = SynthesizeSpec(spec);
    road::WriteRoadCsv(out + "/roads/null_baseline/" + c.test_road + ".csv", road,
                       {"roadprof reproduce: null baseline of road '" + c.test_road +
                        "': an independent road of its class and length, seed " +
                        std::to_string(n.seed) + ", used nowhere else"});
    StudyDefinition quiet = study;
    quiet.noise_rms_m_per_s2 = 0;  // only the road_* columns are used
    n.run = Drive(quiet, v.main, road, 0);
    if (v.other && v.sensitivity != nullptr && v.sensitivity->test_road == c.test_road)
      n.other_run = Drive(quiet, *v.other, road, 0);
    nulls.emplace(c.test_road, std::move(n));
  }
  return nulls;
}

score::WheelScores NullScores(const StudyDefinition& study, const Nulls& nulls,
                              const vehicle::Run& test, const Combination& c, bool other) {
  const Null& n = nulls.at(c.test_road);
  const Mat& null_road = other ? n.other_run.road : n.run.road;
  const RoadSpec& road = study.Road(c.test_road);
  score::ScoreOptions so;
  so.band_min_cycle_per_m = road.synthesis.n_min_cpm;
  so.band_max_cycle_per_m = road.synthesis.n_max_cpm;
  const Eigen::Index rows = std::min(test.road.rows(), null_road.rows());
  return score::ScoreWheels(test.road.topRows(rows), null_road.topRows(rows), test.x_m.head(rows),
                            study.skip_m, so);
}

// ---------------------------------------------------------------------------
// Step 4: the training jobs, every network the study trains.

enum class JobKind { kPaperNetwork, kDefault, kSensitivity, kVariant };

struct Job {
  std::string name, description;
  JobKind kind = JobKind::kDefault;
  NetworkSpec net;
  Combination train_on;               // whose training roads it trains on
  std::vector<size_t> scored;         // kPaperNetwork, kDefault: the combinations it estimates
  size_t variant = 0;                 // kVariant: its row among the comparison variants
  std::string label;                  // kVariant: the row's label
  bool open_loop_diagnostic = false;  // kVariant: also scored open loop (true profiles fed back)
};

const Combination* FindCombination(const StudyDefinition& study, int id) {
  for (const auto& k : study.combinations)
    if (k.id == id) return &k;
  return nullptr;
}

// Combinations that train on the same roads share one network (Table 2's 2
// and 3 train on road 2; 4 and 5 on roads 1 and 2): one job per distinct
// training set, which then estimates each of its test roads.
std::vector<std::vector<size_t>> TrainingGroups(const StudyDefinition& study) {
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
  return groups;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

void AddGroupJobs(const StudyDefinition& study, JobKind kind, const std::string& prefix,
                  const NetworkSpec& net, const std::string& what, std::vector<Job>* jobs) {
  for (const auto& g : TrainingGroups(study)) {
    Job j;
    j.kind = kind;
    j.net = net;
    j.train_on = study.combinations[g.front()];
    j.scored = g;
    j.name = prefix;
    std::vector<std::string> ids;
    for (size_t i : g) {
      j.name += "_" + std::to_string(study.combinations[i].id);
      ids.push_back(std::to_string(study.combinations[i].id));
    }
    j.description = what + " on " + Join(j.train_on.train_roads) + " (combination" +
                    (g.size() > 1 ? "s " : " ") + Join(ids) + ")";
    jobs->push_back(std::move(j));
  }
}

// The trainer-comparison variants on one combination (other trainers; the
// paper's own NARX trained open loop only).
void AddVariantJobs(const StudyDefinition& study, std::vector<Job>* jobs) {
  const Combination* compare = FindCombination(study, study.compare_combination);
  if (compare == nullptr) return;
  size_t row = 0;
  auto add = [&](const std::string& name, const std::string& label, const NetworkSpec& net,
                 bool diagnostic) {
    Job j;
    j.kind = JobKind::kVariant;
    j.name = name;  // unique even when an algorithm is listed twice
    for (int k = 2;
         std::any_of(jobs->begin(), jobs->end(), [&](const Job& o) { return o.name == j.name; });
         ++k)
      j.name = name + "_" + std::to_string(k);
    j.label = label;
    j.net = net;
    j.train_on = *compare;
    j.variant = row++;
    j.open_loop_diagnostic = diagnostic;
    j.description =
        "trainer comparison: " + label + " on combination " + std::to_string(compare->id);
    jobs->push_back(std::move(j));
  };
  for (const train::Trainer alg : study.compare_algorithms) {
    if (alg == study.network.algorithm) continue;  // the combination's own run
    NetworkSpec net = study.network;
    net.algorithm = alg;
    const std::string name = train::TrainerName(alg);
    add("compare_" + name, name, net, false);
  }
  if (study.compare_paper_network) {
    NetworkSpec net = study.network;
    net.input_delays = {0, 1, 2};
    net.feedback_delays = {1, 2};
    net.closed_loop_epochs = 0;
    add("compare_paper_narx",
        "paper's NARX (" + std::string(train::TrainerName(net.algorithm)) +
            ", inputs 0:2, feedback 1:2, open loop only)",
        net, true);
  }
}

std::vector<Job> MakeJobs(const StudyDefinition& study, const Vehicles& v) {
  std::vector<Job> jobs;
  // The paper's network (open then closed loop) takes longest: first.
  if (study.paper_network_rows)
    AddGroupJobs(study, JobKind::kPaperNetwork, "paper_narx", study.paper_network,
                 "the paper's network", &jobs);
  AddGroupJobs(study, JobKind::kDefault, "default", study.network, "the default network", &jobs);
  if (v.other && v.sensitivity != nullptr) {
    Job j;
    j.kind = JobKind::kSensitivity;
    j.net = study.network;
    j.train_on = *v.sensitivity;
    j.name = "sensitivity_" + std::to_string(v.sensitivity->id);
    j.description = "the default network on the runs of vehicle " + study.sensitivity_vehicle_file +
                    " (combination " + std::to_string(v.sensitivity->id) + ")";
    jobs.push_back(std::move(j));
  }
  AddVariantJobs(study, &jobs);
  return jobs;
}

Trained TrainJob(const StudyDefinition& study, const Simulation& sim, const Job& job) {
  return TrainOn(study, job.kind == JobKind::kSensitivity ? sim.other_runs : sim.runs, job.train_on,
                 job.net);
}

// ---------------------------------------------------------------------------
// Step 5: a job's output, OUT.jobs/NAME/: model.json (nn/model_file.h, read
// back bit-exactly), job.json (this record), study.toml (for the record).

constexpr const char* kJobFormat = "roadprof.reproduce_job";
// 2: the record holds model_hash (a record without it is refused by version).
constexpr int kJobFormatVersion = 2;

// "fnv1a64 " and 16 hex digits: FNV-1a 64 over `bytes`, as StudyIdentity and
// the run identity (run_identity.h) hash. It ties a job's model.json to its
// job.json against mix-ups and edits (another job's model, one trained by
// `roadprof train`, halved weights), not against a forger: whoever can edit
// model.json can edit job.json too, so a cryptographic hash (SHA-256) would
// buy nothing here, and FNV needs no new code.
std::string ContentHash(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;  // FNV-1a 64 prime
  }
  char hex[32];
  std::snprintf(hex, sizeof hex, "fnv1a64 %016llx", static_cast<unsigned long long>(h));
  return hex;
}

// A time read back from a job record: a training's time is never "nan" or
// "inf" (it would reach timings.json as null, silently), so a record that
// says so was edited, and is refused.
void RequireTime(double t_s, const char* key) {
  if (!(std::isfinite(t_s) && t_s >= 0))
    throw InputError({"", 0, key}, "must be a time in seconds >= 0, got " + FormatNumber(t_s));
}

nlohmann::json JobRecord(const StudyDefinition& study, const Job& job, const Trained& t,
                         const std::string& model_hash) {
  return {{"format", kJobFormat},
          {"format_version", kJobFormatVersion},
          {"job", job.name},
          {"description", job.description},
          {"study", study.name},
          {"study_identity", StudyIdentity(study)},
          {"roadprof_version", kVersion},
          {"model_hash", model_hash},  // ContentHash of model.json's bytes
          {"healthy", t.result.healthy},
          {"train_time_s", train::JsonNumber(t.time_s)},
          {"training", train::SummaryToJson(t.result.summary)},
          {"closed_loop_training", train::SummaryToJson(t.result.closed_loop_summary)}};
}

// A file-name-safe host name, so that jobs on several machines sharing the
// jobs folder never pick the same temporary folder.
std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "host";
  std::string h;
  for (const char* c = host; *c != '\0' && h.size() < 64; ++c)
    h += std::isalnum(static_cast<unsigned char>(*c)) || *c == '-' ? *c : '_';
  return h.empty() ? "host" : h;
}

// A job folder roadprof may delete: one it marked (results_folder.h), an
// empty one, or an output of a roadprof older than the marker, which held
// model.json, job.json and study.toml and nothing else.
bool IsOwnJobFolder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(dir, ec)) || !fs::is_directory(dir, ec)) return false;
  if (HasFolderMarker(dir.string(), "job", "--out")) return true;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (!e.is_regular_file(ec) || (f != "model.json" && f != "job.json" && f != "study.toml"))
      return false;
  }
  return true;
}

// Refuses to go on when `dir` exists and is not roadprof's to replace.
void RequireOwnJobFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(dir, ec)) && !IsOwnJobFolder(dir))
    throw InputError({"", 0, "--out"},
                     "'" + dir.string() + "' exists and is not the output of a roadprof job (no " +
                         kFolderMarker + " marker, and it holds other files than model.json, " +
                         "job.json and study.toml): refusing to replace it; move it away");
}

// Writes jobs_dir/NAME/ whole or not at all: into a hidden temporary folder
// beside it, renamed (swapped, if an older output exists) at the end. An
// existing jobs_dir/NAME that is not roadprof's (IsOwnJobFolder) is refused.
void WriteJobFolder(const std::string& jobs_dir, const StudyDefinition& study, const Job& job,
                    const Trained& t) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(jobs_dir) / job.name;
  const std::string stale = "." + job.name + ".tmp.";
  std::error_code ec;
  RequireOwnJobFolder(dir);
  // Left by a killed run of this job (one job is not run twice at once).
  for (const auto& e : fs::directory_iterator(jobs_dir))
    if (e.path().filename().string().rfind(stale, 0) == 0 && IsOwnJobFolder(e.path()))
      fs::remove_all(e.path(), ec);
  const fs::path tmp = fs::path(jobs_dir) / (stale + HostName() + "." + std::to_string(::getpid()));
  fs::create_directory(tmp);
  try {
    WriteFolderMarker(tmp.string(), "job");
    nn::SaveNarx((tmp / "model.json").string(), t.result.model);
    const std::string model_hash = ContentHash(io::ReadFile((tmp / "model.json").string()));
    io::WriteFileAtomic((tmp / "study.toml").string(), StudyToToml(study));
    io::WriteJsonFile((tmp / "job.json").string(), JobRecord(study, job, t, model_hash));
    RequireOwnJobFolder(dir);  // again: a folder made there during the training
    if (!fs::exists(fs::symlink_status(dir))) {
      fs::rename(tmp, dir);
    } else if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
      fs::remove_all(tmp, ec);  // now the older output
    } else {
      const fs::path old = tmp.string() + ".old";
      fs::rename(dir, old);
      fs::rename(tmp, dir);
      fs::remove_all(old, ec);
    }
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

std::string IntsText(const std::vector<int>& v) {
  std::string out;
  for (const int x : v) out += (out.empty() ? "" : ",") + std::to_string(x);
  return "[" + out + "]";
}

// The layers a job's network has: its hidden layers, then 4 linear outputs.
std::string LayersText(const std::vector<nn::LayerSpec>& layers) {
  std::string out;
  for (const auto& l : layers)
    out +=
        (out.empty() ? "" : ", ") + std::to_string(l.size) + " " + nn::ActivationName(l.activation);
  return "[" + out + "]";
}

// Refuses a model whose network is not the job's (its channels, rate,
// delays and layers), naming the job, the file and the setting.
void CheckModelIsTheJobs(const nn::NarxModel& m, const Job& job, const StudyDefinition& study,
                         const std::string& path) {
  std::vector<nn::LayerSpec> layers;
  for (const int size : job.net.hidden) layers.push_back({size, job.net.hidden_activation});
  layers.push_back({static_cast<int>(nn::RoadChannelNames().size()), nn::Activation::kLinear});
  std::vector<nn::LayerSpec> have = m.shape.layers();
  const auto same_layers =
      layers.size() == have.size() &&
      std::equal(layers.begin(), layers.end(), have.begin(), [](const auto& a, const auto& b) {
        return a.size == b.size && a.activation == b.activation;
      });
  std::string what;
  if (m.input_channels != nn::AccChannelNames() || m.output_channels != nn::RoadChannelNames())
    what = "its channels are not the study's";
  else if (m.sample_rate_hz != study.rate_hz)
    what = "its sample rate is " + FormatNumber(m.sample_rate_hz) + " Hz, the study's " +
           FormatNumber(study.rate_hz) + " Hz";
  else if (m.input_delays != job.net.input_delays)
    what = "its input delays are " + IntsText(m.input_delays) + ", the job's " +
           IntsText(job.net.input_delays);
  else if (m.feedback_delays != job.net.feedback_delays)
    what = "its feedback delays are " + IntsText(m.feedback_delays) + ", the job's " +
           IntsText(job.net.feedback_delays);
  else if (!same_layers)
    what = "its layers are " + LayersText(have) + ", the job's " + LayersText(layers);
  if (!what.empty())
    throw InputError({path, 0, "--merge"}, "job " + job.name +
                                               ": the model is not the job's network (" + what +
                                               "): run the job again; nothing written");
}

// The job's model.json, checked against the hash its job.json recorded and
// against the job's network.
nn::NarxModel ReadJobModel(const std::string& folder, const Job& job, const StudyDefinition& study,
                           const std::string& recorded_hash) {
  const std::string path = folder + "/model.json";
  const std::string text = io::ReadTextFile(path);
  const std::string hash = ContentHash(text);
  if (hash != recorded_hash)
    throw InputError({path, 0, "--merge"},
                     "job " + job.name +
                         ": model.json is not the model the job wrote (its content hash is " +
                         hash + ", job.json records " + QuoteForMessage(recorded_hash) +
                         "): another model put in its place or an edited one; run the job "
                         "again (--only " +
                         job.name + "); nothing written");
  nn::NarxModel m;
  try {
    m = nn::NarxFromJson(io::ParseJsonText(text, path), path);
  } catch (const InputError& e) {
    throw InputError(e.where(), "job " + job.name + ": " + e.bare_message());
  }
  CheckModelIsTheJobs(m, job, study, path);
  return m;
}

// The trained network of a job's output; InputError naming the file if it
// is not a whole job output, or if its model is not the one it trained.
Trained ReadJobFolder(const std::string& folder, const Job& job, const StudyDefinition& study) {
  const std::string path = folder + "/job.json";
  const nlohmann::json j = io::ReadJsonFile(path);
  Trained t;
  std::string model_hash;
  try {
    model_hash = j.at("model_hash").get<std::string>();
    t.result.healthy = j.at("healthy").get<bool>();
    t.time_s = train::NumberFromJson(j.at("train_time_s"), "train_time_s");
    RequireTime(t.time_s, "train_time_s");
    t.result.summary = train::SummaryFromJson(j.at("training"));
    t.result.closed_loop_summary = train::SummaryFromJson(j.at("closed_loop_training"));
    RequireTime(t.result.summary.time_s, "training.time_s");
    RequireTime(t.result.closed_loop_summary.time_s, "closed_loop_training.time_s");
  } catch (const nlohmann::json::exception& e) {
    throw InputError({path, 0, ""}, std::string("not a whole job record: ") + e.what());
  } catch (const InputError& e) {
    throw InputError({path, 0, e.where().field}, e.bare_message());
  }
  t.result.model = ReadJobModel(folder, job, study, model_hash);
  if (!t.result.healthy)
    std::fprintf(stderr,
                 "roadprof reproduce: warning: the network of combination %d collapsed (%s)\n",
                 job.train_on.id, folder.c_str());
  return t;
}

// Every job's trained network, or InputError naming --merge and every job
// whose output is missing or was made from another study definition.
std::map<std::string, Trained> LoadJobs(const StudyDefinition& study, const std::vector<Job>& jobs,
                                        const std::string& jobs_dir) {
  const std::string identity = StudyIdentity(study);
  std::vector<std::string> missing, foreign;
  std::map<std::string, Trained> trained;
  for (const Job& job : jobs) {
    const std::string folder = jobs_dir + "/" + job.name;
    std::error_code ec;
    if (!std::filesystem::exists(folder + "/job.json", ec)) {
      missing.push_back(job.name);
      continue;
    }
    const nlohmann::json j = io::ReadJsonFile(folder + "/job.json");
    io::RequireJsonFormat(j, folder + "/job.json", kJobFormat, kJobFormatVersion);
    if (j.value("study_identity", "") != identity || j.value("job", "") != job.name) {
      foreign.push_back(job.name);
      continue;
    }
    trained.emplace(job.name, ReadJobFolder(folder, job, study));
  }
  if (missing.empty() && foreign.empty()) return trained;
  std::string why;
  if (!missing.empty())
    why = "no output of job" + std::string(missing.size() > 1 ? "s " : " ") + Join(missing) +
          " (run " + (missing.size() > 1 ? "their lines" : "its line") +
          " of the plan, e.g. roadprof reproduce ... --only " + missing.front() + ")";
  if (!foreign.empty())
    why += (why.empty() ? "" : "; ") + std::string("job") + (foreign.size() > 1 ? "s " : " ") +
           Join(foreign) + " made from a different study definition (" + identity +
           " here; see their study.toml): run " + (foreign.size() > 1 ? "them" : "it") +
           " again with this study";
  throw InputError({"", 0, "--merge"},
                   "cannot merge the jobs in " + jobs_dir + ": " + why + "; nothing written");
}

// ---------------------------------------------------------------------------
// Step 6: estimating and scoring with the trained networks.

// What the scoring steps share, and the progress lines (one per scored
// combination and variant; several networks are scored at once).
struct Context {
  Context(const StudyDefinition& s, const ReproduceOptions& o, const Vehicles& v,
          const Simulation& r, const Nulls& n, const std::string& folder)
      : study(s), options(o), vehicles(v), sim(r), nulls(n), out(folder) {}
  const StudyDefinition& study;
  const ReproduceOptions& options;
  const Vehicles& vehicles;
  const Simulation& sim;
  const Nulls& nulls;
  const std::string& out;  // the results folder being written
  std::mutex mutex;
  int done = 0, total = 0;
  std::chrono::steady_clock::time_point t_start = std::chrono::steady_clock::now();

  void Report(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (options.progress)
      std::fprintf(stderr, "  [%d/%d %5.1fs] %s\n", done, total, SecondsSince(t_start),
                   line.c_str());
  }
};

// One combination's closed-loop estimate by a trained network (of a
// kPaperNetwork, kDefault or kSensitivity job): scored, its model and
// estimate written.
CombinationResult ScoreNetwork(Context& x, const Job& job, const Trained& t, const Combination& c) {
  const StudyDefinition& study = x.study;
  const bool other = job.kind == JobKind::kSensitivity;
  const bool paper = job.kind == JobKind::kPaperNetwork;
  const std::string network = paper ? "paper_narx" : "default";
  const std::string prefix = paper   ? "paper_narx_combination_"
                             : other ? "sensitivity_combination_"
                                     : "combination_";
  const vehicle::Run& test = (other ? x.sim.other_runs : x.sim.runs).at(c.test_road);
  const auto t0 = std::chrono::steady_clock::now();
  // Closed loop, from the seven accelerations alone.
  const Mat estimate = nn::EstimateClosedLoop(t.result.model, test.acc);
  const double t_est = SecondsSince(t0);
  CombinationResult r = Score(study, test, estimate, c);
  r.network = network;
  r.vehicle = other ? FileStem(study.sensitivity_vehicle_file) : x.vehicles.name;
  r.null_baseline = NullScores(study, x.nulls, test, c, other);
  r.null_seed = x.nulls.at(c.test_road).seed;
  r.train_classes = ClassesOf(study, c.train_roads);
  r.test_class = road::IsoClassText(study.Road(c.test_road).synthesis.road_class);
  r.algorithm = train::TrainerName(job.net.algorithm);
  r.training = t.result.summary;
  r.closed_loop_training = t.result.closed_loop_summary;
  r.train_time_s = t.time_s;
  r.estimate_time_s = t_est;
  const std::string id = std::to_string(c.id);
  SaveModel(x.out + "/models/" + prefix + id + ".json", t.result.model);
  WriteEstimate(x.out + "/estimates/" + prefix + id + ".csv", test, estimate,
                "closed-loop estimate of road '" + c.test_road + "' by the " + network +
                    " network of combination " + id +
                    (other ? " (vehicle " + study.sensitivity_vehicle_file + ")" : ""));
  char line[300];
  std::snprintf(line, sizeof line,
                "%s%s network, combination %d: closed-loop r = %.3f (mean of 4 wheels), fl "
                "%.3f; %s",
                other ? "sensitivity: " : "", network.c_str(), c.id, r.mean_time_correlation,
                r.wheels[0].time_correlation, r.training.BriefReport().c_str());
  x.Report(line);
  return r;
}

// A trainer-comparison variant's row.
ComparisonRow ScoreVariant(Context& x, const Job& job, const Trained& t) {
  const Combination& c = job.train_on;
  const vehicle::Run& test = x.sim.runs.at(c.test_road);
  const CombinationResult r =
      Score(x.study, test, nn::EstimateClosedLoop(t.result.model, test.acc), c);
  ComparisonRow row = MakeRow(job.label, job.net, r, t.result.summary);
  if (job.open_loop_diagnostic) {
    // Labelled diagnostic: the true past profiles fed back.
    const CombinationResult o =
        Score(x.study, test, nn::RunOpenLoop(t.result.model, test.acc, test.road), c);
    row.open_loop_mean_time_correlation = o.mean_time_correlation;
  }
  char line[240];
  std::snprintf(line, sizeof line, "variant %s on combination %d: closed-loop r = %.3f",
                job.label.c_str(), c.id, r.mean_time_correlation);
  x.Report(line);
  return row;
}

// Scores a job's trained network into its slots of the results (distinct
// for every job, so jobs can run at once).
void ApplyJob(Context& x, const Job& job, const Trained& t, StudyResult* result,
              std::vector<ComparisonRow>* variant_rows) {
  switch (job.kind) {
    case JobKind::kPaperNetwork:
      for (size_t i : job.scored)
        result->paper_network[i] = ScoreNetwork(x, job, t, x.study.combinations[i]);
      break;
    case JobKind::kDefault:
      for (size_t i : job.scored)
        result->combinations[i] = ScoreNetwork(x, job, t, x.study.combinations[i]);
      break;
    case JobKind::kSensitivity:
      result->sensitivity[0] = ScoreNetwork(x, job, t, job.train_on);
      break;
    case JobKind::kVariant:
      (*variant_rows)[job.variant] = ScoreVariant(x, job, t);
      break;
  }
}

// The Kalman smoother: no training, one estimate per combination, its road
// prior from the training roads (what a network would have learnt from).
CombinationResult RunKalman(Context& x, const Combination& c) {
  const StudyDefinition& study = x.study;
  const vehicle::Run& test = x.sim.runs.at(c.test_road);
  kalman::RoadSmootherOptions ko;
  ko.noise_rms_m_per_s2 = study.kalman_noise_rms_m_per_s2;
  double log_gd = 0;
  for (const auto& name : c.train_roads) {
    const RoadSpec& spec = study.Road(name);
    log_gd += std::log(spec.synthesis.EffectiveGd());
  }
  ko.gd_n0_m3 = std::exp(log_gd / static_cast<double>(c.train_roads.size()));
  const auto t0 = std::chrono::steady_clock::now();
  const kalman::RoadEstimate e = kalman::EstimateRoad(
      x.vehicles.main, test.acc, Vec::Constant(test.t_s.size(), study.speed_m_per_s), test.x_m,
      study.rate_hz, ko);
  CombinationResult r = Score(study, test, e.road_m, c);
  r.network = "kalman";
  r.vehicle = x.vehicles.name;
  r.null_baseline = NullScores(study, x.nulls, test, c, false);
  r.null_seed = x.nulls.at(c.test_road).seed;
  r.train_classes = ClassesOf(study, c.train_roads);
  r.test_class = road::IsoClassText(study.Road(c.test_road).synthesis.road_class);
  r.algorithm = "kalman";
  r.estimate_time_s = SecondsSince(t0);
  r.kalman_mean_nis = e.summary.mean_nis;
  WriteEstimate(
      x.out + "/estimates/kalman_combination_" + std::to_string(c.id) + ".csv", test, e.road_m,
      "estimate of road '" + c.test_road + "' by the Kalman smoother (prior " +
          FormatNumber(ko.gd_n0_m3) + " m^3 from the training roads); " + e.summary.BriefReport());
  char line[300];
  std::snprintf(line, sizeof line,
                "kalman smoother, combination %d: r = %.3f (mean of 4 wheels), fl %.3f; %s", c.id,
                r.mean_time_correlation, r.wheels[0].time_correlation,
                e.summary.BriefReport().c_str());
  x.Report(line);
  return r;
}

// Trains (or, merging, takes from the jobs) every network and scores it,
// runs the Kalman smoother, and fills the comparison table.
void RunNetworks(Context& x, const std::vector<Job>& jobs,
                 const std::map<std::string, Trained>* merged, StudyResult* result) {
  const StudyDefinition& study = x.study;
  const size_t n = study.combinations.size();
  result->combinations.resize(n);
  if (study.paper_network_rows) result->paper_network.resize(n);
  if (study.kalman_rows) result->kalman.resize(n);
  size_t variants = 0;
  for (const Job& job : jobs) {
    variants += job.kind == JobKind::kVariant;
    if (job.kind == JobKind::kSensitivity) result->sensitivity.resize(1);
  }
  std::vector<ComparisonRow> variant_rows(variants);
  x.total =
      static_cast<int>(n * (1 + (study.paper_network_rows ? 1 : 0) + (study.kalman_rows ? 1 : 0)) +
                       variants + result->sensitivity.size());
  const int networks = static_cast<int>(jobs.size());
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int threads = std::min(x.options.threads > 0 ? x.options.threads : hardware, networks);
  if (x.options.progress)
    std::fprintf(stderr, "%s %d networks on %d thread(s)...\n",
                 merged != nullptr ? "scoring (trained by the jobs)" : "training", networks,
                 threads);
  x.t_start = std::chrono::steady_clock::now();
  std::vector<std::function<void()>> tasks;
  for (const Job& job : jobs)
    tasks.push_back([&x, &job, merged, result, &variant_rows] {
      if (merged != nullptr)
        ApplyJob(x, job, merged->at(job.name), result, &variant_rows);
      else
        ApplyJob(x, job, TrainJob(x.study, x.sim, job), result, &variant_rows);
    });
  if (study.kalman_rows)
    for (size_t i = 0; i < n; ++i)
      tasks.push_back(
          [&x, i, result] { result->kalman[i] = RunKalman(x, x.study.combinations[i]); });
  RunParallel(tasks, threads);

  // The comparison table: the main trainer's own result first, then variants.
  if (const Combination* compare = FindCombination(study, study.compare_combination)) {
    for (const CombinationResult& r : result->combinations)
      if (r.combination.id == compare->id)
        result->comparison.push_back(
            MakeRow(train::TrainerName(study.network.algorithm), study.network, r, r.training));
    for (auto& row : variant_rows) result->comparison.push_back(std::move(row));
  }
}

}  // namespace

void ReproduceOptions::Validate() const {
  Require(!out_dir.empty(), "--out", "must name a folder");
  Require(threads >= 0 && threads <= kMaxThreads, "--threads",
          "must be in 0.." + std::to_string(kMaxThreads) + " (0: one per core)");
}

std::string BesideOut(const std::string& out_dir, const std::string& suffix) {
  std::filesystem::path t = std::filesystem::path(out_dir).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();  // "out/" -> "out"
  const std::string name = t.filename().string();
  Require(!name.empty() && name != "." && name != "..", "--out",
          "'" + out_dir + "' must name a folder by its own name (not . or ..)");
  return t.string() + suffix;
}

std::string ReproduceOptions::JobsDir() const {
  return jobs_dir.empty() ? BesideOut(out_dir, ".jobs") : jobs_dir;
}

std::string StudyIdentity(const StudyDefinition& study) {
  std::string text = StudyToToml(study);
  for (const std::string* file : {&study.vehicle_file, &study.sensitivity_vehicle_file}) {
    if (file->empty()) continue;
    std::error_code ec;
    text += "\n# vehicle file " + *file + "\n";
    text += std::filesystem::exists(*file, ec) ? io::ReadFile(*file) : std::string("absent\n");
  }
  return ContentHash(text);
}

std::vector<TrainingJob> PlanTrainingJobs(const StudyDefinition& study) {
  study.Validate();
  std::vector<TrainingJob> out;
  for (const Job& j : MakeJobs(study, ReadVehicles(study))) out.push_back({j.name, j.description});
  return out;
}

TrainingJobSummary RunTrainingJob(const StudyDefinition& study, const std::string& name,
                                  const ReproduceOptions& options) {
  study.Validate();
  options.Validate();
  const Vehicles vehicles = ReadVehicles(study);
  const std::vector<Job> jobs = MakeJobs(study, vehicles);
  const auto job =
      std::find_if(jobs.begin(), jobs.end(), [&](const Job& j) { return j.name == name; });
  if (job == jobs.end()) {
    std::vector<std::string> names;
    for (const Job& j : jobs) names.push_back(j.name);
    throw InputError({"", 0, "--only"}, QuoteForMessage(name) +
                                            " is not a training job of study '" + study.name +
                                            "'; its jobs: " + Join(names));
  }
  // Fail before the training, not after it, when the folder cannot be made.
  const std::string dir = options.JobsDir();
  io::MakeDirectories(dir);
  RequireOwnJobFolder(std::filesystem::path(dir) / job->name);
  Simulation sim;
  SimulateRoads(study, vehicles, "", false, &sim, nullptr);
  if (job->kind == JobKind::kSensitivity) SimulateSensitivity(study, vehicles, "", &sim, nullptr);
  if (options.progress)
    std::fprintf(stderr, "training job %s: %s...\n", job->name.c_str(), job->description.c_str());
  const Trained t = TrainJob(study, sim, *job);
  WriteJobFolder(dir, study, *job, t);
  TrainingJobSummary s;
  s.name = job->name;
  s.folder = dir + "/" + job->name;
  s.training = t.result.summary;
  s.healthy = t.result.healthy;
  s.train_time_s = t.time_s;
  return s;
}

StudyResult Reproduce(const StudyDefinition& study, const ReproduceOptions& options) {
  study.Validate();
  options.Validate();
  const auto t_start = std::chrono::steady_clock::now();
  // Fail before the work, not after it, when the figures cannot be drawn.
  if (options.write_figures) plot::FindGnuplot();
  const Vehicles vehicles = ReadVehicles(study);
  StudyResult result;
  result.study = study;
  result.vehicle_description = vehicles.description;
  result.sensitivity_note = vehicles.sensitivity_note;
  if (!result.sensitivity_note.empty() && options.progress)
    std::fprintf(stderr, "sensitivity row %s\n", result.sensitivity_note.c_str());
  const std::vector<Job> jobs = MakeJobs(study, vehicles);
  // A merge checks every job's output before it writes anything.
  std::map<std::string, Trained> merged;
  if (options.merge) merged = LoadJobs(study, jobs, options.JobsDir());

  // Everything is written into a fresh folder beside --out, swapped in at the end.
  ResultsFolder folder(options.out_dir, "--out");
  const std::string& out = folder.path();
  for (const char* sub :
       {"/roads", "/roads/null_baseline", "/runs", "/models", "/estimates", "/figures"})
    io::MakeDirectories(out + sub);
  if (vehicles.other) io::MakeDirectories(out + "/runs/sensitivity");
  Simulation sim;
  SimulateRoads(study, vehicles, out, options.progress, &sim, &result);
  const Nulls nulls = MakeNulls(study, vehicles, out);
  SimulateSensitivity(study, vehicles, out, &sim, &result);
  Context context(study, options, vehicles, sim, nulls, out);
  RunNetworks(context, jobs, options.merge ? &merged : nullptr, &result);

  io::WriteFileAtomic(out + "/study.toml", StudyToToml(study));
  WriteTable3(result, out);
  result.total_time_s = SecondsSince(t_start);
  if (options.write_figures) WriteFigures(result, out);
  WriteReport(result, out);
  WriteTimings(result, out);
  folder.Commit();
  return result;
}

}  // namespace roadprof::study
