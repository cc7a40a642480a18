// roadprof simulate: drive the vehicle over a road and record the seven
// accelerations and the true road under each wheel (a run file).
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "apps/roadprof/sensor_flags.h"
#include "apps/roadprof/variant_options.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/profile.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::cli::cmd_simulate {
namespace {

struct SimulateArgs {
  std::string road;
  std::string vehicle;
  std::string out;
  std::string speed = "30";  // m/s, or a speed profile CSV
  double start_m = 0;
  bool has_start = false;
  vehicle::SimulationOptions options;
  std::string route;       // a polyline of (lat_deg, lon_deg) vertices: the run gets a track
  double gps_rate_hz = 0;  // 0: a fix at every sample
  VariantArgs variant;
  SensorFlags sensor_flags;
};

// True (and `speed` set) when `text` is a number as a whole (io's one
// reader of numbers as text); otherwise it names a speed profile file. A
// number beyond a double (1e400) is refused as a number, not opened.
bool ParseSpeed(const std::string& text, double& speed) {
  try {
    speed = io::ParseNumberText(text, "--speed");
  } catch (const InputError& e) {
    if (e.bare_message().rfind("not a finite number", 0) == 0) throw;
    // Neither a number nor a file: say so, not "cannot open for reading".
    std::error_code fs_ec;
    if (!std::filesystem::exists(text, fs_ec))
      throw InputError(
          {"", 0, "--speed"},
          "is neither a speed in m/s nor an existing speed profile file: " + QuoteForMessage(text));
    return false;
  }
  return true;
}

// The simulation options from the command line: the speed a number or a
// speed profile file (speed_file), checked with the flags' names.
vehicle::SimulationOptions OptionsOf(const SimulateArgs& args, bool* speed_file) {
  vehicle::SimulationOptions options = args.options;
  if (args.has_start) options.start_m = args.start_m;
  *speed_file = !ParseSpeed(args.speed, options.speed_m_per_s);
  if (*speed_file) options.speed_profile = vehicle::ReadSpeedProfileCsv(args.speed);
  cli::ValidateFlags(options);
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

// The run with the sensor set's columns: the kinematics at each mount
// point, each sensor's delay, bias and noise, and the speed the set's speed
// sensor gives (held, noisy, x_m left out when it has none).
void WriteWithSensors(const vehicle::SensorSet& set, const vehicle::VehicleParams& params,
                      std::uint64_t seed, const vehicle::Run& run,
                      std::vector<std::string>& comments, const std::string& out) {
  vehicle::Run sensed;
  sensed.t_s = run.t_s;
  sensed.x_m = set.speed.write_x_m ? run.x_m : Vec();
  const bool plain_speed = set.speed.update_hz == 0 && set.speed.noise_rms_m_per_s == 0;
  sensed.speed_m_per_s = plain_speed
                             ? run.speed_m_per_s
                             : vehicle::SensedSpeed(set.speed, run.t_s, run.speed_m_per_s, seed);
  sensed.acc = vehicle::SensorReadings(set, params, run, seed);
  sensed.road = run.road;
  sensed.lat_deg = run.lat_deg;
  sensed.lon_deg = run.lon_deg;
  std::string columns;
  for (const auto& c : set.Columns()) columns += (columns.empty() ? "" : ",") + c;
  comments[2] = "sensors " + set.name + " (" + set.source + "): " + columns +
                "; each sensor's noise, bias and delay from the file, seed " + std::to_string(seed);
  if (!plain_speed || !set.speed.write_x_m)
    comments.push_back("speed_m_per_s as the sensor set's speed sensor gives it: updated at " +
                       (set.speed.update_hz > 0 ? FormatNumber(set.speed.update_hz) + " Hz and held"
                                                : std::string("every sample")) +
                       ", noise RMS " + FormatNumber(set.speed.noise_rms_m_per_s) + " m/s" +
                       (set.speed.write_x_m ? ""
                                            : "; no x_m (as a user without a distance "
                                              "measurement has none)"));
  vehicle::WriteSensorRunCsv(out, set, sensed, comments);
}

// The front axle's position on --route (road chainage = distance along the
// route from its first vertex), held at --gps-rate.
void AddRouteTrack(const SimulateArgs& args, vehicle::Run* run,
                   std::vector<std::string>& comments) {
  const vehicle::Route route = vehicle::ReadRouteCsv(args.route);
  vehicle::PlaceOnRoute(route, run->x_m, &run->lat_deg, &run->lon_deg);
  vehicle::HoldFixes(run->t_s, args.gps_rate_hz, &run->lat_deg, &run->lon_deg);
  comments.push_back("lat_deg, lon_deg: the front axle on the route " + args.route +
                     " (road x = great-circle distance from its first vertex), " +
                     (args.gps_rate_hz > 0
                          ? "fixes at " + FormatNumber(args.gps_rate_hz) + " Hz held between"
                          : std::string("a fix at every sample")));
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
  std::optional<vehicle::SensorSet> sensors;
  if (!args.sensor_flags.sensors.empty()) {
    if (options.noise_rms_m_per_s2 != 0 || options.noise_rms_rad_per_s2 >= 0)
      throw InputError({"", 0, "--noise-rms"},
                       "with --sensors each sensor's noise comes from the sensor file");
    sensors = vehicle::ReadSensorToml(args.sensor_flags.sensors);
    sensors->Validate(params);
  }
  vehicle::Run run = SimulateRun(args, params, road, options);
  std::vector<std::string> comments = RunComments(args, params, options, speed_file, run);
  if (!args.route.empty()) AddRouteTrack(args, &run, comments);
  // Which road the wheels saw, so that `evaluate` can check a road file given as truth.
  comments.push_back(score::RoadIdentityComment(score::RoadIdentityOf(road)));
  if (sensors)
    WriteWithSensors(*sensors, params, options.seed, run, comments, args.out);
  else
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
  app.add_option("--route", args->route,
                 "Route CSV (lat_deg,lon_deg vertices, WGS 84): also write the front axle's "
                 "lat_deg, lon_deg, the road's x being the distance along the route")
      ->check(CLI::ExistingFile);
  app.add_option("--gps-rate", args->gps_rate_hz,
                 "With --route: GPS fixes per second, held between (0: every sample)")
      ->check(CLI::Range(0.0, 1000.0));
  std::vector<std::function<void()>> converters = {AddFlags(app, &o, {"duration"})};
  app.add_option("--start", args->start_m,
                 "Front axle position at t = 0, m (default: road start + wheelbase)")
      ->each([args](const std::string&) { args->has_start = true; });
  converters.push_back(AddFlagsOnly(app, &o, {"duration"}));
  converters.push_back(AddFlags(app, &args->sensor_flags));
  const std::function<void()> convert = Converters(std::move(converters));
  const std::function<void()> convert_variant = AddVariantOptions(app, args->variant);
  app.callback([args, convert, convert_variant] {
    convert();
    convert_variant();
    RunSimulate(*args);
  });
}

}  // namespace

ROADPROF_COMMAND(40, "simulate",
                 "Drive a vehicle over a road: seven accelerations and the true road", Setup);

}  // namespace roadprof::cli::cmd_simulate
