// roadprof simulate: drive the vehicle over a road and record the seven
// accelerations and the true road under each wheel (a run file).
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include "apps/roadprof/command.h"
#include "apps/roadprof/variant_options.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/profile.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::cli {
namespace {

struct SimulateArgs {
  std::string road;
  std::string vehicle;
  std::string out;
  std::string speed = "30";  // m/s, or a speed profile CSV
  double start_m = 0;
  bool has_start = false;
  vehicle::SimulationOptions options;
  VariantArgs variant;
};

// True (and `speed` set) when `text` is a number as a whole; otherwise it
// names a speed profile file. A number too large for a double (1e400) is
// refused as a number, and text that is neither a number nor an existing
// file is refused as both, so that the message says what is wrong (not
// "cannot open for reading").
bool ParseSpeed(const std::string& text, double& speed) {
  std::string_view s = text;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  const bool whole = !s.empty() && p == s.data() + s.size();
  if (whole && ec == std::errc::result_out_of_range)
    throw InputError({"", 0, "--speed"}, "not a finite number: " + QuoteForMessage(text));
  if (ec != std::errc() || !whole) {
    std::error_code fs_ec;
    if (!std::filesystem::exists(text, fs_ec))
      throw InputError(
          {"", 0, "--speed"},
          "is neither a speed in m/s nor an existing speed profile file: " + QuoteForMessage(text));
    return false;
  }
  speed = v;  // nan and inf parse, and Validate refuses them
  return true;
}

// The simulation options from the command line: the speed a number or a
// speed profile file (speed_file), checked with the options' names.
vehicle::SimulationOptions OptionsOf(const SimulateArgs& args, bool* speed_file) {
  vehicle::SimulationOptions options = args.options;
  if (args.has_start) options.start_m = args.start_m;
  *speed_file = !ParseSpeed(args.speed, options.speed_m_per_s);
  if (*speed_file) options.speed_profile = vehicle::ReadSpeedProfileCsv(args.speed);
  try {
    options.Validate();
  } catch (const InputError& e) {
    // Name the option the user typed, not the struct field behind it.
    static const std::pair<const char*, const char*> kOptionOf[] = {
        {"speed_m_per_s", "--speed"},
        {"rate_hz", "--rate"},
        {"max_step_s", "--max-step"},
        {"noise_rms_m_per_s2", "--noise-rms"},
        {"noise_rms_rad_per_s2", "--noise-rms-angular"},
        {"duration_s", "--duration"},
        {"start_m", "--start"}};
    for (const auto& [field, option] : kOptionOf)
      if (e.where().field == field) throw InputError({"", 0, option}, e.bare_message());
    throw;
  }
  return options;
}

// The run; a road or speed profile too short is pointed at by its file
// and last line.
vehicle::Run SimulateRun(const SimulateArgs& args, const vehicle::VehicleParams& params,
                         const road::RoadProfile& road, const vehicle::SimulationOptions& options) {
  try {
    return vehicle::Simulate(params, road, options);
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    if (e.where().field == "duration_s") throw InputError({"", 0, "--duration"}, e.bare_message());
    const bool is_road = e.where().field == "x_m";
    if (!is_road && e.where().field != "speed_profile") throw;
    const std::string& file = is_road ? args.road : args.speed;
    const io::CsvTable t = io::ReadCsv(file);
    throw InputError({file, t.LineOf(t.rows() - 1), "x_m"}, e.bare_message());
  }
}

// The run file's comment lines: what was simulated, and how.
std::vector<std::string> RunComments(const SimulateArgs& args, const vehicle::VehicleParams& params,
                                     const vehicle::SimulationOptions& options, bool speed_file,
                                     const vehicle::Run& run) {
  auto g = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  const double angular =
      options.noise_rms_rad_per_s2 < 0 ? options.noise_rms_m_per_s2 : options.noise_rms_rad_per_s2;
  std::vector<std::string> comments = {
      "roadprof simulate: vehicle " + params.name +
          (args.vehicle.empty() ? " (built-in)" : " (" + args.vehicle + ")") + ", road " +
          args.road,
      (speed_file ? "speed profile " + args.speed + " (" + g(options.speed_profile->min_speed()) +
                        "-" + g(options.speed_profile->max_speed()) + " m/s)"
                  : "speed_m_per_s " + g(options.speed_m_per_s)) +
          ", rate_hz " + g(options.rate_hz) + ", internal RK4 step " +
          g(1.0 / (options.rate_hz * run.internal_steps_per_sample)) +
          " s with contact events located, accelerations as means over " +
          g(0.5 / options.rate_hz) + " s windows, anti-alias Butterworth order " +
          std::to_string(options.anti_alias_order) + " zero-phase at " +
          g(options.anti_alias_cutoff_fraction * 0.5 * options.rate_hz) + " Hz",
      "noise_rms_m_per_s2 " + g(options.noise_rms_m_per_s2) + ", noise_rms_rad_per_s2 " +
          g(angular) + ", seed " + std::to_string(options.seed),
      "x_m is the front axle position, speed_m_per_s its speed; the rear wheels are at x_m - " +
          g(params.wheelbase_m) + " m"};
  return comments;
}

void RunSimulate(const SimulateArgs& args) {
  io::OutputSet outputs({{"--out", args.out}});
  vehicle::Variant variant;
  const vehicle::VehicleParams params = ApplyVariantOptions(
      args.vehicle.empty() ? vehicle::DefaultJeep() : vehicle::ReadVehicleToml(args.vehicle),
      args.variant, &variant);
  const road::RoadProfile road = road::ReadRoadCsv(args.road);
  bool speed_file = false;
  const vehicle::SimulationOptions options = OptionsOf(args, &speed_file);
  const vehicle::Run run = SimulateRun(args, params, road, options);
  const std::vector<std::string> comments = RunComments(args, params, options, speed_file, run);
  vehicle::WriteRunCsv(args.out, run, comments);
  outputs.Commit();
  std::fprintf(stderr, "roadprof simulate: %lld samples (%.3f s) at %g Hz -> %s\n",
               static_cast<long long>(run.t_s.size()),
               run.t_s.size() ? run.t_s[run.t_s.size() - 1] : 0.0, options.rate_hz,
               args.out.c_str());
}

void Setup(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto& o = args->options;
  app.add_option("--road", args->road,
                 "Road CSV (x_m,left_m,right_m); left/right drive the "
                 "front wheels, delayed by the wheelbase the rear ones")
      ->required();
  app.add_option("--out", args->out, "Run CSV to write (t_s,x_m,speed_m_per_s,acc_*,road_*)")
      ->required();
  app.add_option("--vehicle", args->vehicle,
                 "Vehicle TOML file (default: the built-in jeep = data/vehicles/jeep.toml)");
  app.add_option("--speed", args->speed,
                 "Vehicle speed: a number, m/s, or else a speed profile CSV file with columns "
                 "x_m,speed_m_per_s (speed of the front axle at its distance x_m, linear "
                 "between rows, covering the whole drive; speeds in (0, 100] m/s). A run may "
                 "have at most 5e6 output samples and 2e8 internal steps")
      ->type_name("NUMBER|FILE")
      ->capture_default_str();
  app.add_option("--rate", o.rate_hz, "Output sample rate, Hz")->capture_default_str();
  app.add_option(
         "--max-step", o.max_step_s,
         "Largest internal RK4 step, s (used: 1/(rate k), k the smallest multiple of 4 meeting "
         "it); tyre lift-off, stop contacts and curve knees are located inside a step")
      ->capture_default_str();
  app.add_option("--noise-rms", o.noise_rms_m_per_s2,
                 "Sensor noise RMS on the wheel and bounce channels, m/s^2 (0: none)")
      ->capture_default_str();
  app.add_option(
         "--noise-rms-angular", o.noise_rms_rad_per_s2,
         "Sensor noise RMS on pitch and roll, rad/s^2 (negative: same number as --noise-rms)")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "Seed of the sensor noise")->capture_default_str();
  app.add_option("--start", args->start_m,
                 "Front axle position at t = 0, m (default: road start + wheelbase)")
      ->each([args](const std::string&) { args->has_start = true; });
  app.add_option("--duration", o.duration_s,
                 "Run length, s (0: until the front axle reaches the road's end)")
      ->capture_default_str();
  AddVariantOptions(app, args->variant);
  app.callback([args] { RunSimulate(*args); });
}

}  // namespace

ROADPROF_COMMAND(40, "simulate",
                 "Drive a vehicle over a road: seven accelerations and the true road", Setup);

}  // namespace roadprof::cli
