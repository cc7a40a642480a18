// roadprof train: fit a network mapping accelerations to the four road
// profiles on one or more run files (each its own sequence): the
// time-domain NARX (--kind narx, the default) or a field model (--kind
// field: one network for every speed, in distance; field/field_model.h).
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "apps/roadprof/sensor_flags.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/field/field_model.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/road/profile.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::cli::cmd_train {
namespace {

using namespace roadprof;

// The command line trains one network, so its threads default to every core.
nn::NarxOptions CommandLineNetwork(nn::NarxOptions o) {
  o.threads = 0;
  return o;
}

// What to train and from what: the command's own keys.
struct KindFlags {
  std::string kind = "narx";
  std::string init;  // --kind field: a field model to fine-tune
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "kind",
                .help = "narx: the time-domain NARX at the runs' sample rate; field: a field "
                        "model (one network for every speed, in distance, IRI calibrated; "
                        "docs/field.md)",
                .scope = kOnCommandLine},
      kind);
    v(FieldInfo{.key = "init",
                .help = "--kind field: fine-tune this field model (its grid, band, wheelbase, "
                        "sensor set, network shape and scaling are kept) instead of training "
                        "from scratch",
                .scope = kOnCommandLine},
      init);
  }
};

struct TrainArgs {
  std::vector<std::string> data;
  std::vector<std::string> roads;  // --kind field: one reference road per --data
  // The training settings, their defaults and flags NarxOptions's own; with
  // --kind field the defaults are the field network's (field::FieldNetwork).
  nn::NarxOptions options = CommandLineNetwork({});
  field::FieldTrainOptions field;  // --kind field: grid, band, skip, wheelbase (network: options)
  KindFlags kind;
  cli::SensorFlags sensor_flags;
  std::string out;
  bool quiet = false;
};

std::vector<nn::NarxSequence> ReadSequences(const std::vector<std::string>& paths,
                                            double* sample_rate_hz) {
  const auto inputs = nn::AccChannelNames();
  const auto outputs = nn::RoadChannelNames();
  std::vector<nn::NarxSequence> seqs;
  double& fs = *sample_rate_hz;
  for (const auto& path : paths) {
    nn::RunData d = nn::ReadRunFile(path, inputs, outputs, /*require_outputs=*/true);
    if (seqs.empty()) {
      fs = d.sample_rate_hz;
    } else if (std::abs(d.sample_rate_hz - fs) > 1e-6 * fs) {
      throw InputError({path, d.header_line + 1, "t_s"},
                       "sample rate " + FormatNumber(d.sample_rate_hz) + " Hz differs from " +
                           FormatNumber(fs) + " Hz of " + paths.front());
    }
    seqs.push_back({path, std::move(d.inputs), std::move(d.outputs)});
  }
  return seqs;
}

// Per-epoch progress lines on stderr (none with --quiet).
nn::NarxEpochCallback ProgressLines(const TrainArgs& a) {
  return [&a](int r, const train::EpochReport& e) {
    if (a.quiet) return true;
    if (r >= 0)
      std::fprintf(stderr,
                   "train: restart %d/%d%s epoch %d train %.6g val %.6g grad %.3g mu %.3g\n", r + 1,
                   a.options.restarts, r >= a.options.restarts ? " (replaces a collapsed one)" : "",
                   e.epoch, e.train_error, e.validation_error, e.gradient_norm, e.mu);
    else
      std::fprintf(stderr, "train: closed loop epoch %d train %.6g val %.6g grad %.3g mu %.3g\n",
                   e.epoch, e.train_error, e.validation_error, e.gradient_norm, e.mu);
    return true;
  };
}

void RequireHealthy(const nn::NarxTrainResult& res) {
  if (res.healthy) return;
  throw ComputationError(
      "training collapsed: every one of " + std::to_string(res.restarts.size()) +
      " restarts ended with a dead network (" + FormatNumber(100 * res.health.saturated_share, 3) +
      " % of hidden neurons saturated, output variance " +
      FormatNumber(res.health.output_variance_ratio, 3) +
      " of the target's); no model written. Try other --seed, --restarts or --hidden");
}

// On stderr when the model goes to stdout (--out -), so the JSON stays clean.
void PrintSummary(const TrainArgs& a, const nn::NarxTrainResult& res) {
  std::FILE* log = cli::SummaryStream({a.out});
  std::fprintf(
      log,

      "%s\nbest restart %d of %d; samples train %d, validation %d, test %d; test mse %.6g\n"
      "wrote %s\n",
      res.summary.BriefReport().c_str(), res.best_restart + 1,
      static_cast<int>(res.restarts.size()), res.train_samples, res.validation_samples,
      res.test_samples, res.test_error, a.out.c_str());
  if (res.dead_restarts > 0)
    std::fprintf(log,
                 "%d restart(s) collapsed to a dead network (saturated neurons, constant output) "
                 "and were replaced by restarts from other seeds\n",
                 res.dead_restarts);
  if (a.options.closed_loop_epochs > 0)
    std::fprintf(log, "closed-loop fine-tuning: %s\n",
                 res.closed_loop_summary.BriefReport().c_str());
}

// The time-domain NARX reads the seven channels by name (estimate too):
// a sensor file must be those seven.
void RequireSevenChannels(const TrainArgs& a) {
  if (a.sensor_flags.sensors.empty()) return;
  const vehicle::SensorSet set = vehicle::ReadSensorToml(a.sensor_flags.sensors);
  if (set.Columns() != nn::AccChannelNames())
    throw InputError({a.sensor_flags.sensors, 0, "sensor"},
                     "the time-domain NARX (--kind narx) reads the seven channels acc_fl..acc_roll "
                     "at one sample rate, and `estimate` reads its runs by them; the set '" +
                         set.name +
                         "' has other columns: train a field model for it (--kind field)");
}

void RunNarx(const TrainArgs& a) {
  cli::ValidateFlags(a.options);
  io::OutputSet outputs({{"--out", a.out}});
  if (!a.roads.empty())
    throw InputError({"", 0, "--road"}, "is for --kind field (the NARX reads road_* columns)");
  RequireSevenChannels(a);
  double fs = 0.0;
  const std::vector<nn::NarxSequence> seqs = ReadSequences(a.data, &fs);
  nn::NarxTrainResult res = nn::TrainNarx(seqs, fs, nn::AccChannelNames(), nn::RoadChannelNames(),
                                          a.options, ProgressLines(a));
  RequireHealthy(res);
  res.model.training["command"] = "roadprof train";
  nn::SaveNarx(a.out, res.model);
  outputs.Commit();
  PrintSummary(a, res);
}

// The true road under each wheel of a run from a reference road file
// (x_m,left_m,right_m): the front wheels at x, the rear ones at x - wheelbase.
Mat RoadUnderWheels(const std::string& road_path, const vehicle::Run& run,
                    const std::string& run_path, double wheelbase_m) {
  const road::RoadProfile road = road::ReadRoadCsv(road_path);
  const Vec& x = run.x_m;
  const double tol_m = 1e-9 * road.spacing_m;
  if (!(x.minCoeff() - wheelbase_m >= road.x0_m - tol_m && x.maxCoeff() <= road.end_m() + tol_m))
    throw InputError({run_path, 0, "x_m"}, "the run's x_m " + FormatNumber(x.minCoeff()) + ".." +
                                               FormatNumber(x.maxCoeff()) +
                                               " m puts a wheel outside the reference " +
                                               road_path + " (" + FormatNumber(road.x0_m) + ".." +
                                               FormatNumber(road.end_m()) + " m, rear wheels " +
                                               FormatNumber(wheelbase_m) + " m behind)");
  Mat out(x.size(), 4);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double xf = std::min(std::max(x[i], road.x0_m), road.end_m());
    const double xr = std::min(std::max(x[i] - wheelbase_m, road.x0_m), road.end_m());
    out(i, 0) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, xf);
    out(i, 1) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, xf);
    out(i, 2) = road::HeightAt(road.left_m, road.x0_m, road.spacing_m, xr);
    out(i, 3) = road::HeightAt(road.right_m, road.x0_m, road.spacing_m, xr);
  }
  return out;
}

// The network of a fine-tuning is the initial model's: its shape and delays
// replace the flags' (the trainer refuses any other).
void TakeNetworkShape(const nn::NarxModel& init, nn::NarxOptions* o) {
  const int layers = init.shape.num_layers();
  o->hidden.clear();
  for (int l = 0; l + 1 < layers; ++l) o->hidden.push_back(init.shape.size(l));
  if (layers > 1) o->hidden_activation = init.shape.layer(0).activation;
  o->input_delays = init.input_delays;
  o->feedback_delays = init.feedback_delays;
}

void RunField(const TrainArgs& a) {
  field::FieldTrainOptions o = a.field;
  o.narx = a.options;
  if (o.narx.skip_s != 0)
    throw InputError({"", 0, "--skip-s"}, "is for --kind narx; a field model skips --skip-m");
  std::optional<field::FieldModel> init;
  if (!a.kind.init.empty()) {
    init = field::LoadField(a.kind.init);
    o.band = init->band;
    o.wheelbase_m = init->wheelbase_m;
    o.sensors = init->sensors;
    TakeNetworkShape(init->network, &o.narx);
    if (o.narx.restarts != 1)
      throw InputError({"", 0, "--restarts"},
                       "must be 1 with --init (every restart would start from the same weights)");
  }
  if (!a.sensor_flags.sensors.empty()) {
    vehicle::SensorSet set = vehicle::ReadSensorToml(a.sensor_flags.sensors);
    if (init && (!init->sensors || init->sensors->Columns() != set.Columns()))
      throw InputError({a.sensor_flags.sensors, 0, "sensor"},
                       "the initial model " + a.kind.init + " was trained on other sensors (" +
                           (init->sensors ? init->sensors->name : "the seven channels") + ")");
    if (!init) o.sensors = std::move(set);
  }
  cli::ValidateFlags(o.narx);
  try {
    cli::ValidateFlags(o);
  } catch (const InputError& e) {  // the band's two edges are checked together
    if (e.where().field != "--band") throw;
    throw InputError({"", 0, "--band-min"}, e.bare_message() + " (--band-min, --band-max)");
  }
  if (!a.roads.empty() && a.roads.size() != a.data.size())
    throw InputError({"", 0, "--road"}, "needs one reference road per --data (" +
                                            std::to_string(a.data.size()) + " runs, " +
                                            std::to_string(a.roads.size()) + " roads)");
  io::OutputSet outputs({{"--out", a.out}});
  std::vector<vehicle::Run> runs;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const io::CsvTable table = io::ReadCsv(a.data[i]);
    vehicle::Run run = o.sensors ? vehicle::SensorRunFromCsvTable(table, *o.sensors)
                                 : vehicle::RunFromCsvTable(table);
    if (!a.roads.empty()) {
      if (run.x_m.size() != run.t_s.size())
        throw InputError({a.data[i], table.header_line, "x_m"},
                         "a run trained against a reference road needs x_m (or speed_m_per_s)");
      run.road = RoadUnderWheels(a.roads[i], run, a.data[i], o.wheelbase_m);
    } else if (run.road.cols() != 4) {
      throw InputError({a.data[i], table.header_line, "road_fl"},
                       "a training run needs its true road: road_fl..road_rr, or a --road "
                       "reference per run");
    }
    runs.push_back(std::move(run));
  }
  std::vector<const vehicle::Run*> ptrs;
  for (const auto& r : runs) ptrs.push_back(&r);
  field::FieldTrainResult res =
      field::TrainField(ptrs, a.data, o, ProgressLines(a), init ? &*init : nullptr);
  RequireHealthy(res.network);
  res.model.network.training["command"] = "roadprof train --kind field";
  if (init) res.model.network.training["init"] = a.kind.init;
  field::SaveField(a.out, res.model);
  outputs.Commit();
  PrintSummary(a, res.network);
  std::string gains;
  for (size_t k = 0; k < res.model.calibration_gains.size(); ++k)
    gains += (k ? ", " : "") + FormatNumber(res.model.calibration_gains[k], 4) + " at " +
             FormatNumber(res.model.calibration_speeds_m_per_s[k], 4);
  std::fprintf(cli::SummaryStream({a.out}),
               "field model%s: speeds %.4g..%.4g m/s, IRI gains %s m/s\n",
               init ? " (fine-tuned)" : "", res.model.speed_min_m_per_s,
               res.model.speed_max_m_per_s, gains.c_str());
}

void Run(TrainArgs& a, const std::function<void()>& convert) {
  if (a.kind.kind != "narx" && a.kind.kind != "field")
    throw InputError({"", 0, "--kind"}, "must be narx or field, got \"" + a.kind.kind + "\"");
  if (a.kind.kind == "field") {
    // The flags given are applied over the field network's defaults.
    a.options = CommandLineNetwork(field::FieldNetwork());
    convert();
    return RunField(a);
  }
  convert();
  if (!a.kind.init.empty())
    throw InputError({"", 0, "--init"}, "is for --kind field (a field model to fine-tune)");
  RunNarx(a);
}

constexpr const char* kDefaultsHelp =
    "Defaults: hidden 6,6 tanh, LM, input delays -20:2:20 (the accelerations 0.1 s before and "
    "after each instant at 200 Hz), no feedback. Without feedback the network's closed loop is "
    "its open loop, so estimation from accelerations alone cannot drift: trained on a 1400 m "
    "class E road and estimated on another, mean r = 0.96. The paper's NARX (--input-delays 0:2 "
    "--feedback-delays 1:2) trained open loop drifts in closed loop (r = 0.25 on that case); "
    "add --closed-loop-epochs 50 --restarts 3 to fine-tune it in closed loop, as MATLAB's "
    "closeloop and retrain does (r = 0.85). Look-ahead needs the whole record (offline). "
    "--kind field: the field network's defaults instead (hidden 8, input delays -10:5:10 grid "
    "samples of --spacing, no feedback, LM, 300 epochs), the same validation blocks and "
    "collapse guard; --init fine-tunes a field model on the runs given.";

void Setup(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  app.footer(kDefaultsHelp);
  app.add_option("--data", a->data,
                 "Run CSV file(s) with t_s, acc_fl..acc_roll (or the --sensors columns), "
                 "road_fl..road_rr (--kind field: also x_m or speed_m_per_s); each file is its "
                 "own sequence (repeat --data)")
      ->required()
      ->check(CLI::ExistingFile);
  const std::function<void()> convert_kind = cli::AddFlags(app, &a->kind);
  const std::function<void()> convert = cli::AddFlags(app, &a->options);
  auto* f = app.add_option_group("field", "Options of --kind field");
  const std::function<void()> convert_field = cli::AddFlags(*f, &a->field);
  f->add_option("--road", a->roads,
                "Reference road CSV (x_m,left_m,right_m; other formats through `road --from`) "
                "per --data, in order: the true road under the run's x_m instead of its road_* "
                "columns")
      ->check(CLI::ExistingFile);
  const std::function<void()> convert_sensors = cli::AddFlags(app, &a->sensor_flags);
  app.add_option("--out", a->out, "Model file to write (JSON)")->required();
  app.add_flag("--quiet", a->quiet, "No per-epoch progress lines on stderr");
  app.callback([a, convert, convert_kind, convert_field, convert_sensors] {
    convert_kind();
    convert_field();
    convert_sensors();
    Run(*a, convert);
  });
}

}  // namespace

ROADPROF_COMMAND(40, "train",
                 "Train a NARX network or a field model: accelerations -> road profiles", Setup);

}  // namespace roadprof::cli::cmd_train
