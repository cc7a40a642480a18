// roadprof estimate: road profiles from accelerations alone, with a trained
// NARX network in closed loop (its own past estimates fed back), or with the
// model-based Kalman filter + RTS smoother on the vehicle's ride model.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/field/field_model.h"
#include "roadprof/field/survey.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/study/estimate_file.h"
#include "roadprof/study/run_identity.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"

namespace {

using namespace roadprof;

struct EstimateArgs {
  std::string method = "narx";
  std::string model, data, out;
  bool open_loop = false;
  // survey
  std::string iri_out;
  field::SurveyOptions survey;
  // kalman
  std::string vehicle;  // empty: the built-in jeep
  std::string road_class;
  double gd_n0_m3 = 0;
  double speed_m_per_s = 0;     // 0: from the run's speed_m_per_s or x_m
  std::string noise_rms = "1";  // m/s^2, or "auto"
  kalman::RoadSmootherOptions kalman;
};

study::RunIdentity IdentityOf(const std::vector<std::string>& channels, const Mat& acc) {
  study::RunIdentity id;
  id.channels = channels;
  id.rows = acc.rows();
  id.hash = study::HashColumns(acc);
  return id;
}

std::vector<std::string> AccNames() {
  std::vector<std::string> n;
  for (const auto& c : kAccChannels) n.emplace_back(c);
  return n;
}

// Writes the estimate and, with --iri-out, the survey (IRI and class per
// segment and track, from the front wheels' estimates in distance), both or
// neither (`outputs`, made before any input was read).
void WriteOutputs(const EstimateArgs& a, const study::EstimateFile& f, io::OutputSet& outputs) {
  if (!a.iri_out.empty() && f.x_m.size() != f.t_s.size())
    throw InputError({a.data, 0, std::string(kDistanceColumn)},
                     "--iri-out needs the run's x_m (IRI lives in distance)");
  std::vector<field::SurveySegment> segs;
  if (!a.iri_out.empty()) segs = field::SurveyRunEstimate(f.x_m, f.road_m, 0.1, a.survey);
  study::WriteEstimateFile(a.out, f);
  if (!a.iri_out.empty())
    field::WriteSurveyCsv(a.iri_out, segs,
                          {"roadprof estimate: IRI (ASTM E1926) and ISO 8608 class per " +
                           FormatNumber(a.survey.segment_m) + " m segment of the estimate " +
                           a.out + " (front wheels, resampled to 0.1 m in distance)"});
  outputs.Commit();
  if (!a.iri_out.empty())
    std::fprintf(cli::SummaryStream({a.out, a.iri_out}), "survey: %zu segments -> %s\n",
                 segs.size(), a.iri_out.c_str());
}

// An InputError of the Kalman smoother with its option field (a struct
// field name) turned into the option the user typed, or the run's column.
[[noreturn]] void RethrowKalman(const InputError& e, const EstimateArgs& a) {
  static const std::pair<const char*, const char*> kOptionOf[] = {
      {"gd_n0_m3", "--gd-n0"},
      {"low_cutoff_cycle_per_m", "--low-cutoff"},
      {"high_cutoff_cycle_per_m", "--high-cutoff"},
      {"noise_rms_m_per_s2", "--noise-rms"},
      {"noise_rms_rad_per_s2", "--noise-rms"}};
  const std::string& f = e.where().field;
  if (e.where().file.empty()) {
    for (const auto& [field, option] : kOptionOf)
      if (f == field) throw InputError({"", 0, option}, e.bare_message());
    if (f == "speed_m_per_s")
      throw InputError(
          a.speed_m_per_s > 0 ? InputLocation{"", 0, "--speed"} : InputLocation{a.data, 0, f},
          e.bare_message());
  }
  throw e;
}

void RunKalman(const EstimateArgs& a, io::OutputSet& outputs) {
  // Options first, before any file is read (a bad option is not the file's fault).
  kalman::RoadSmootherOptions o = a.kalman;
  if (a.noise_rms == "auto") {
    o.estimate_noise = true;  // from the default start
  } else {
    size_t used = 0;
    double v = NAN;
    try {
      v = std::stod(a.noise_rms, &used);
    } catch (const std::exception&) {
    }
    if (used != a.noise_rms.size() || !std::isfinite(v) || v <= 0 || v >= 1e3)
      throw InputError({"", 0, "--noise-rms"},
                       "must be a number in (0, 1000) m/s^2 or 'auto', not '" + a.noise_rms + "'");
    o.noise_rms_m_per_s2 = v;
  }
  try {
    o.Validate();
  } catch (const InputError& err) {
    RethrowKalman(err, a);
  }
  const vehicle::VehicleParams p =
      a.vehicle.empty() ? vehicle::DefaultJeep() : vehicle::ReadVehicleToml(a.vehicle);
  const vehicle::Run run = vehicle::ReadRunCsv(a.data);
  if (a.gd_n0_m3 > 0)
    o.gd_n0_m3 = a.gd_n0_m3;
  else if (!a.road_class.empty())
    o.gd_n0_m3 = road::IsoClassOf(a.road_class, "--class").geometric_mean;
  const Vec v = a.speed_m_per_s > 0 ? Vec::Constant(run.t_s.size(), a.speed_m_per_s)
                                    : field::RunSpeed(run, a.data);
  o.tie_front_rear = o.tie_front_rear && run.x_m.size() == run.t_s.size();
  kalman::RoadEstimate e;
  try {
    e = kalman::EstimateRoad(p, run.acc, v, run.x_m, run.rate_hz(), o);
  } catch (const InputError& err) {
    RethrowKalman(err, a);
  }
  study::EstimateFile f{run.t_s,  run.x_m, nn::RoadChannelNames(),
                        e.road_m, {},      IdentityOf(AccNames(), run.acc)};
  f.comments = {"roadprof estimate --method kalman: vehicle " +
                    (a.vehicle.empty() ? std::string("built-in jeep") : a.vehicle) + ", data " +
                    a.data,
                "from the accelerations alone: Kalman filter + RTS smoother on the linearised "
                "ride model, road prior Gd(n0) = " +
                    FormatNumber(o.gd_n0_m3) + " m^3",
                e.summary.BriefReport()};
  WriteOutputs(a, f, outputs);
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}), "%s\nestimated %ld samples (%s) -> %s\n",
               e.summary.BriefReport().c_str(), static_cast<long>(run.t_s.size()), a.data.c_str(),
               a.out.c_str());
}

// A field model (field/field_model.h): one network for every speed, in distance.
void RunField(const EstimateArgs& a, io::OutputSet& outputs) {
  const field::FieldModel m = field::LoadField(a.model);
  const vehicle::Run run = vehicle::ReadRunCsv(a.data);
  const field::FieldEstimate e = field::EstimateField(m, run, a.data);
  study::EstimateFile f{run.t_s,  run.x_m, nn::RoadChannelNames(),
                        e.road_m, {},      IdentityOf(AccNames(), run.acc)};
  f.comments = {"roadprof estimate: field model " + a.model + ", data " + a.data,
                "closed loop: estimated from the accelerations and speed alone, in distance; "
                "target band " +
                    FormatNumber(m.band.band_min_cycle_per_m) + ".." +
                    FormatNumber(m.band.band_max_cycle_per_m) +
                    " cycle/m (longer waves are not estimated)"};
  if (!e.warning.empty()) {
    f.comments.push_back(e.warning);
    std::fprintf(stderr, "roadprof estimate: %s\n", e.warning.c_str());
  }
  WriteOutputs(a, f, outputs);
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}),
               "estimated %ld samples (%s, speed %.3g..%.3g m/s) -> %s\n",
               static_cast<long>(run.t_s.size()), a.data.c_str(), e.speed_min_m_per_s,
               e.speed_max_m_per_s, a.out.c_str());
}

void Run(const EstimateArgs& a) {
  io::OutputSet outputs({{"--out", a.out}, {"--iri-out", a.iri_out}});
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
  if (std::abs(d.sample_rate_hz - model.sample_rate_hz) > 1e-6 * model.sample_rate_hz)
    throw InputError({a.data, d.header_line + 1, std::string(kTimeColumn)},
                     "sample rate " + FormatNumber(d.sample_rate_hz) + " Hz differs from the " +
                         FormatNumber(model.sample_rate_hz) + " Hz the model " + a.model +
                         " was trained at; resample the data");
  const long need = model.history() + model.lookahead() + 1;
  if (d.rows() < need)
    throw InputError({a.data, d.header_line, ""},
                     std::to_string(d.rows()) + " rows are too few for the model's delays (input " +
                         nn::FormatDelays(model.input_delays) + ", feedback " +
                         nn::FormatDelays(model.feedback_delays) + "): need at least " +
                         std::to_string(need));
  const Mat y = a.open_loop ? nn::RunOpenLoop(model, d.inputs, d.outputs)
                            : nn::EstimateClosedLoop(model, d.inputs);
  study::EstimateFile f{d.t_s, d.x_m, model.output_channels,
                        y,     {},    IdentityOf(model.input_channels, d.inputs)};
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
  WriteOutputs(a, f, outputs);
  std::fprintf(cli::SummaryStream({a.out, a.iri_out}), "%s %ld samples (%s) -> %s\n",
               a.open_loop ? "open-loop diagnostic over" : "estimated", d.rows(), a.data.c_str(),
               a.out.c_str());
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
  app.add_option(
         "--data", a->data,
         "CSV with t_s (s), optional x_m (m) and acc_fl..acc_roll; road_* columns not needed")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", a->out, "Estimate CSV to write: t_s,x_m,road_fl,..,road_rr")->required();
  app.add_flag("--open-loop", a->open_loop,
               "Diagnostic: feed back the TRUE road_* columns of --data instead of the estimates");
  app.add_option("--iri-out", a->iri_out,
                 "Also write IRI (m/km) and ISO 8608 class per segment and wheel track (left, "
                 "right) of the estimate to this CSV; needs x_m in --data");
  app.add_option("--segment", a->survey.segment_m, "Survey segment length for --iri-out, m")
      ->capture_default_str();
  auto* k = app.add_option_group("kalman", "Options of --method kalman");
  k->add_option("--vehicle", a->vehicle, "Vehicle TOML (default: the built-in jeep)")
      ->check(CLI::ExistingFile);
  k->add_option("--class", a->road_class,
                "ISO 8608 class of the road prior (A..H; default E's Gd(n0) = 4096e-6 m^3)");
  k->add_option("--gd-n0", a->gd_n0_m3, "Road prior Gd(n0), m^3 (overrides --class)");
  k->add_option("--speed", a->speed_m_per_s,
                "Constant speed, m/s (default: the run's speed_m_per_s, else from x_m)");
  k->add_option("--noise-rms", a->noise_rms,
                "Sensor noise RMS, m/s^2 (and rad/s^2); also stands for model error. 'auto': "
                "estimated from the data (innovation covariance matching on the bounce, pitch "
                "and roll channels, the wheel channels taking the bounce value; printed)")
      ->capture_default_str();
  k->add_flag("--airborne-inflate", a->kalman.airborne_inflation,
              "Where a wheel's acceleration is below -0.8 g (airborne?), inflate its channel's "
              "noise x 100. Measured NOT to help on F roads at 30 m/s (in-band r 0.71-0.73 -> "
              "0.65-0.67; docs/kalman.md), so off by default");
  k->add_option("--low-cutoff", a->kalman.low_cutoff_cycle_per_m,
                "Road prior's low corner, cycle/m (long waves the accelerations cannot see)")
      ->capture_default_str();
  k->add_option("--high-cutoff", a->kalman.high_cutoff_cycle_per_m,
                "Road prior's high corner, cycle/m")
      ->capture_default_str();
  app.callback([a] { Run(*a); });
}

}  // namespace

ROADPROF_COMMAND(50, "estimate",
                 "Estimate road profiles from accelerations (NARX network or Kalman smoother)",
                 Setup);
