// roadprof calibrate: identify the user's vehicle from a drive over a
// reference section whose profile is known (output error, bounded
// Levenberg-Marquardt; roadprof/calibrate/calibrate.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "apps/roadprof/sensor_flags.h"
#include "roadprof/calibrate/calibrate.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/measured.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/run_speed.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::cli::cmd_calibrate {
namespace {

struct CalibrateArgs {
  std::string run, road, vehicle, out, report;
  SensorFlags sensor_flags;
  calibrate::CalibrationOptions options;
};

// The run with x_m and speed (x integrated from the speed, or the speed
// differentiated from x, when the file has one of them).
vehicle::Run ReadRun(const CalibrateArgs& a, const vehicle::SensorSet& set) {
  const io::CsvTable table = io::ReadCsv(a.run);
  vehicle::Run run = vehicle::SensorRunFromCsvTable(table, set);
  if (run.speed_m_per_s.size() != run.t_s.size()) run.speed_m_per_s = vehicle::RunSpeed(run, a.run);
  if (run.x_m.size() != run.t_s.size())
    throw InputError({a.run, 0, "x_m"},
                     "calibration needs the run's position along the reference (x_m, or "
                     "speed_m_per_s to integrate)");
  return run;
}

void RunCalibrate(const CalibrateArgs& a) {
  io::OutputSet outputs({{"--out", a.out}, {"--report", a.report}});
  ValidateFlags(a.options);
  const vehicle::VehicleParams start =
      a.vehicle.empty() ? vehicle::DefaultJeep() : vehicle::ReadVehicleToml(a.vehicle);
  vehicle::SensorSet set = vehicle::PaperSevenSensors(start);
  if (!a.sensor_flags.sensors.empty()) {
    set = vehicle::ReadSensorToml(a.sensor_flags.sensors);
    set.Validate(start);
  }
  // The free list is checked before anything is read or simulated.
  calibrate::ParseFree(a.options.free, start, set, "--free");
  const vehicle::Run run = ReadRun(a, set);
  const road::RoadProfile reference = road::ReadMeasuredRoad(a.road);
  const std::string vehicle_name = a.vehicle.empty() ? "the built-in jeep" : a.vehicle;
  std::fprintf(stderr, "roadprof calibrate: %s on %s from %s, %zu channel(s), free: %s\n",
               a.run.c_str(), a.road.c_str(), vehicle_name.c_str(), set.sensors.size(),
               a.options.free.c_str());
  calibrate::CalibrationSummary s;
  try {
    s = calibrate::Calibrate(start, set, run, reference, a.options, {a.run, a.road},
                             [](const std::string& line) {
                               std::fprintf(stderr, "roadprof calibrate: %s\n", line.c_str());
                             });
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    throw InputError({"", 0, FlagOf(a.options, e.where().field)}, e.bare_message());
  }
  const std::vector<std::string> header = {
      "roadprof calibrate: " + start.name + " (" + vehicle_name + ") calibrated on the reference " +
          a.road + " with the run " + a.run + " (" + std::to_string(set.sensors.size()) +
          " channels" + (a.sensor_flags.sensors.empty() ? "" : ", " + a.sensor_flags.sensors) + ")",
      "free: " + a.options.free};
  if (!a.out.empty()) io::WriteFileAtomic(a.out, calibrate::CalibratedVehicleToml(s, header));
  if (!a.report.empty())
    io::WriteFileAtomic(a.report, calibrate::CalibrationReportMarkdown(s, header));
  outputs.Commit();
  std::FILE* summary = SummaryStream({a.out, a.report});
  std::fprintf(summary, "%s\n", s.BriefReport().c_str());
  for (const auto& p : s.parameters)
    std::fprintf(summary, "  %-22s %12s %s\n", p.spec.name.c_str(),
                 FormatNumber(p.value, 5).c_str(),
                 p.identified ? ("+- " + FormatNumber(p.sigma, 2) + " " + p.spec.unit).c_str()
                              : ("held: " + p.note).c_str());
  for (const auto& c : s.channels)
    std::fprintf(summary, "  %-10s RMS %.4g -> %.4g, r %.4f -> %.4f\n", c.column.c_str(),
                 c.rms_before, c.rms_after, c.r_before, c.r_after);
}

std::string ParameterHelp() {
  const vehicle::VehicleParams jeep = vehicle::DefaultJeep();
  std::string h =
      "\nParameters (--free), as factors of the start vehicle or offsets, [bounds]; default: " +
      std::string(calibrate::kDefaultFree) + "\n";
  for (const auto& p : calibrate::AllParameters(jeep, vehicle::PaperSevenSensors(jeep))) {
    if (!p.vehicle() && p.sensor > 0) continue;
    std::string name = p.name;
    if (!p.vehicle()) name = name.substr(0, name.find('.')) + ".COLUMN";
    h += "  " + name + std::string(name.size() < 20 ? 20 - name.size() : 1, ' ') + p.help + ", " +
         p.unit + " [" + FormatNumber(p.lower) + ", " + FormatNumber(p.upper) + "]\n";
  }
  h += "  delay, gain, bias      one per sensor of the set\n"
       "Method: output error (simulated - measured accelerations, each channel over its standard "
       "deviation), Levenberg-Marquardt with bounds, central-difference Jacobian; parameters in "
       "flat directions of J^T J are held at the start and reported. Exit 2 when the run and the "
       "reference do not overlap, the overlap is too short, or the run does not show the road.";
  return h;
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  app.add_option("--run", a->run,
                 "Run CSV of the drive over the reference: t_s, x_m (along the reference) and/or "
                 "speed_m_per_s, the sensors' columns (the seven acc_* by default)")
      ->required();
  app.add_option("--road", a->road,
                 "Reference profile: road CSV, 'x z' text or OpenCRG (as road --from reads it)")
      ->required();
  app.add_option("--vehicle", a->vehicle,
                 "Start vehicle TOML (default: the built-in jeep = data/vehicles/jeep.toml)");
  app.add_option("--out", a->out, "Calibrated vehicle TOML to write (the data/vehicles/ format)");
  app.add_option("--report", a->report, "Calibration report to write (markdown)");
  std::vector<std::function<void()>> converters = {AddFlags(app, &a->sensor_flags),
                                                   AddFlags(app, &a->options)};
  const std::function<void()> convert = Converters(std::move(converters));
  app.footer(ParameterHelp());
  app.callback([a, convert] {
    convert();
    RunCalibrate(*a);
  });
}

}  // namespace

ROADPROF_COMMAND(45, "calibrate",
                 "Identify the vehicle from a drive over a reference section of known profile",
                 Setup);

}  // namespace roadprof::cli::cmd_calibrate
