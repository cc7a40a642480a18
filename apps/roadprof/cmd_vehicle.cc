// roadprof vehicle: the vehicle's parameters and what follows from them
// (masses, centre of gravity, static loads and deflections, the linearised
// model's modes).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/roadprof/command.h"
#include "apps/roadprof/variant_options.h"
#include "roadprof/common/units.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/fields.h"
#include "roadprof/io/json_file.h"
#include "roadprof/vehicle/force_elements.h"
#include "roadprof/vehicle/model.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::cli::cmd_vehicle {
namespace {

struct VehicleArgs {
  std::string vehicle;
  std::string json;
  VariantArgs variant;
};

// What a variant changed: axle loads, sprung mass and CG, inertias, stop
// travels, before -> after.
std::string VariantChanges(const vehicle::VehicleParams& b, const vehicle::VehicleParams& p,
                           const vehicle::Variant& v) {
  const vehicle::VehicleStatics s0 = vehicle::Statics(b), s1 = vehicle::Statics(p);
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "  variant: %s\n"
                "    axle loads front %.1f -> %.1f kg, rear %.1f -> %.1f kg; sprung mass %.1f -> "
                "%.1f kg\n"
                "    centre of gravity behind the front axle: whole vehicle %.4f -> %.4f m, "
                "sprung body %.4f -> %.4f m\n"
                "    inertias pitch %.1f -> %.1f, roll %.1f -> %.1f kg m^2\n"
                "    static spring deflection front %.4f -> %.4f m, rear %.4f -> %.4f m; bump "
                "travel front %.4f -> %.4f m, rear %.4f -> %.4f m\n",
                v.Describe().c_str(), b.front.load_mass_kg, p.front.load_mass_kg,
                b.rear.load_mass_kg, p.rear.load_mass_kg, s0.sprung_mass_kg, s1.sprung_mass_kg,
                s0.cg_to_front_axle_m, s1.cg_to_front_axle_m, s0.sprung_cg_to_front_axle_m,
                s1.sprung_cg_to_front_axle_m, b.pitch_inertia_kg_m2, p.pitch_inertia_kg_m2,
                b.roll_inertia_kg_m2, p.roll_inertia_kg_m2, s0.spring_deflection_front_m,
                s1.spring_deflection_front_m, s0.spring_deflection_rear_m,
                s1.spring_deflection_rear_m, b.front.bump_travel_m, p.front.bump_travel_m,
                b.rear.bump_travel_m, p.rear.bump_travel_m);
  return buf;
}

// What `roadprof vehicle` prints and writes about one vehicle.
struct VehicleAnalysis {
  vehicle::VehicleParams p;
  vehicle::VehicleStatics s;
  std::vector<vehicle::Mode> modes;
  Eigen::Matrix<double, 7, 1> undamped;
  double ride_f = 0, ride_r = 0;          // quarter-car ride frequencies, Hz
  double fast_f = 0, fast_r = 0;          // damper secant rates at 1 m/s, N s/m
  std::vector<vehicle::Mode> fast_modes;  // with the dampers at those rates
};

VehicleAnalysis Analyse(const vehicle::VehicleParams& p) {
  VehicleAnalysis a;
  a.p = p;
  const vehicle::VehicleStatics s = vehicle::Statics(p);
  a.s = s;
  const vehicle::LinearModel lin(p);
  a.modes = lin.Modes();
  a.undamped = lin.UndampedFrequenciesHz();
  // Quarter-car ride frequency of each axle: spring and tyre in series under
  // the sprung load of one corner.
  auto ride_hz = [&](double k_s, double spring_load) {
    const double k = k_s * p.tyre.stiffness_N_per_m / (k_s + p.tyre.stiffness_N_per_m);
    return std::sqrt(k / (spring_load / kGravity_m_per_s2)) / (2 * kPi);
  };
  a.ride_f = ride_hz(s.spring_rate_front_N_per_m, s.spring_load_front_N);
  a.ride_r = ride_hz(s.spring_rate_rear_N_per_m, s.spring_load_rear_N);
  // On rough roads the dampers run at 1-2 m/s (E/F roads at 30 m/s): the
  // modes with each damper replaced by its secant rate at 1 m/s (mean of
  // bump and rebound), which sets the wheel-hop damping there.
  constexpr double kFastDamper_m_per_s = 1.0;
  auto secant = [&](const vehicle::CurveParams& c) {
    const vehicle::PiecewiseLinearCurve d(c);
    return 0.5 * (d(kFastDamper_m_per_s) - d(-kFastDamper_m_per_s)) / kFastDamper_m_per_s;
  };
  a.fast_f = secant(p.front.damper);
  a.fast_r = secant(p.rear.damper);
  vehicle::VehicleParams pf = vehicle::Linearised(p);
  pf.front.damper = {{-1.0, 0.0, 1.0}, {-a.fast_f, 0.0, a.fast_f}};
  pf.rear.damper = {{-1.0, 0.0, 1.0}, {-a.fast_r, 0.0, a.fast_r}};
  a.fast_modes = vehicle::LinearModel(pf).Modes();

  return a;
}

// Geometry, masses, inertias and the centre of gravity.
void PrintGeometry(std::ostream& o, const VehicleAnalysis& a) {
  const vehicle::VehicleParams& p = a.p;
  const vehicle::VehicleStatics& s = a.s;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "  wheelbase %.3f m; track front %.3f m, rear %.3f m\n"
                "  total mass %.1f kg = sprung %.1f kg + front axle %.1f kg + rear axle %.1f kg\n"
                "  inertias (sprung body): pitch %.1f, roll %.1f, yaw %.1f kg m^2; axle roll "
                "front %.1f, rear %.1f kg m^2\n"
                "  centre of gravity behind the front axle: whole vehicle %.4f m, sprung body "
                "%.4f m (%.4f m ahead of the rear axle)\n",
                p.wheelbase_m, p.front.track_m, p.rear.track_m, s.total_mass_kg, s.sprung_mass_kg,
                p.front.unsprung_mass_kg, p.rear.unsprung_mass_kg, p.pitch_inertia_kg_m2,
                p.roll_inertia_kg_m2, p.yaw_inertia_kg_m2, p.front.roll_inertia_kg_m2,
                p.rear.roll_inertia_kg_m2, s.cg_to_front_axle_m, s.sprung_cg_to_front_axle_m,
                s.sprung_cg_to_rear_axle_m);
  o << buf;
}

// The static state per corner, front and rear.
void PrintStatics(std::ostream& o, const VehicleAnalysis& a) {
  const vehicle::VehicleStatics& s = a.s;
  char buf[1024];
  o << "  static, per corner:           front       rear\n";
  auto row = [&](const char* name, double f, double r, const char* unit) {
    std::snprintf(buf, sizeof buf, "    %-26s %10.4g %10.4g  %s\n", name, f, r, unit);
    o << buf;
  };
  row("wheel load", s.wheel_load_front_N, s.wheel_load_rear_N, "N");
  row("spring load", s.spring_load_front_N, s.spring_load_rear_N, "N");
  row("spring deflection", s.spring_deflection_front_m, s.spring_deflection_rear_m, "m");
  row("spring rate (tangent)", s.spring_rate_front_N_per_m, s.spring_rate_rear_N_per_m, "N/m");
  row("damper rate (equivalent)", s.damper_rate_front_N_s_per_m, s.damper_rate_rear_N_s_per_m,
      "N s/m");
  row("tyre deflection", s.tyre_deflection_front_m, s.tyre_deflection_rear_m, "m");
  row("ride frequency (quarter car)", a.ride_f, a.ride_r, "Hz");
  row("damper rate at 1 m/s (secant)", a.fast_f, a.fast_r, "N s/m");
}

// The linearised modes, the damping ratios on rough roads and the undamped
// frequencies.
void PrintModes(std::ostream& o, const VehicleAnalysis& a) {
  char buf[1024];
  o << "  linearised modes (eigen-analysis of the 7-DOF model):\n"
    << "    f_n (Hz)  f_d (Hz)  zeta    dominant            shape: zb th ph zf phf zr phr (|.|, "
       "m or rad per unit dominant)\n";
  for (const auto& m : a.modes) {
    std::snprintf(buf, sizeof buf, "    %8.3f  %8.3f  %6.3f  %-18s ", m.natural_frequency_hz,
                  m.damped_frequency_hz, m.damping_ratio, vehicle::DofName(m.dominant_dof).c_str());
    o << buf;
    for (const auto& c : m.shape) {
      std::snprintf(buf, sizeof buf, " %6.3f", std::abs(c));
      o << buf;
    }
    o << "\n";
  }
  o << "  damping ratios with the dampers at their 1 m/s secant rates (rough roads):\n   ";
  for (const auto& m : a.fast_modes) {
    std::snprintf(buf, sizeof buf, " %s %.3f;", vehicle::DofName(m.dominant_dof).c_str(),
                  m.damping_ratio);
    o << buf;
  }
  o << "\n";
  o << "  undamped natural frequencies (Hz):";
  for (int i = 0; i < 7; ++i) {
    std::snprintf(buf, sizeof buf, " %.3f", a.undamped[i]);
    o << buf;
  }
  o << "\n";
}

nlohmann::json StaticsJson(const VehicleAnalysis& a) {
  const vehicle::VehicleStatics& s = a.s;
  nlohmann::json j;
  j["statics"] = {
      {"total_mass_kg", s.total_mass_kg},
      {"sprung_mass_kg", s.sprung_mass_kg},
      {"cg_to_front_axle_m", s.cg_to_front_axle_m},
      {"sprung_cg_to_front_axle_m", s.sprung_cg_to_front_axle_m},
      {"sprung_cg_to_rear_axle_m", s.sprung_cg_to_rear_axle_m},
      {"wheel_load_N", {s.wheel_load_front_N, s.wheel_load_rear_N}},
      {"spring_load_N", {s.spring_load_front_N, s.spring_load_rear_N}},
      {"spring_deflection_m", {s.spring_deflection_front_m, s.spring_deflection_rear_m}},
      {"spring_rate_N_per_m", {s.spring_rate_front_N_per_m, s.spring_rate_rear_N_per_m}},
      {"damper_rate_N_s_per_m", {s.damper_rate_front_N_s_per_m, s.damper_rate_rear_N_s_per_m}},
      {"tyre_deflection_m", {s.tyre_deflection_front_m, s.tyre_deflection_rear_m}},
      {"ride_frequency_hz", {a.ride_f, a.ride_r}},
      {"damper_secant_rate_1m_per_s_N_s_per_m", {a.fast_f, a.fast_r}}};
  return j["statics"];
}

// The modes, the modes with fast dampers, the DOF order and the undamped
// frequencies.
void AddModesJson(nlohmann::json& j, const VehicleAnalysis& a) {
  nlohmann::json jm = nlohmann::json::array();
  for (const auto& m : a.modes) {
    nlohmann::json shape_re = nlohmann::json::array(), shape_im = nlohmann::json::array();
    for (const auto& c : m.shape) {
      shape_re.push_back(c.real());
      shape_im.push_back(c.imag());
    }
    jm.push_back({{"natural_frequency_hz", m.natural_frequency_hz},
                  {"damped_frequency_hz", m.damped_frequency_hz},
                  {"damping_ratio", m.damping_ratio},
                  {"dominant", vehicle::DofName(m.dominant_dof)},
                  {"shape_re", shape_re},
                  {"shape_im", shape_im}});
  }
  j["modes"] = jm;
  nlohmann::json jf = nlohmann::json::array();
  for (const auto& m : a.fast_modes)
    jf.push_back({{"dominant", vehicle::DofName(m.dominant_dof)},
                  {"natural_frequency_hz", m.natural_frequency_hz},
                  {"damping_ratio", m.damping_ratio}});
  j["modes_dampers_at_1m_per_s"] = jf;
  j["dof_order"] = {"body bounce (m)",       "body pitch (rad)",      "body roll (rad)",
                    "front axle bounce (m)", "front axle roll (rad)", "rear axle bounce (m)",
                    "rear axle roll (rad)"};
  std::vector<double> und(a.undamped.data(), a.undamped.data() + 7);
  j["undamped_frequencies_hz"] = und;
}

void WriteVehicleJson(const std::string& path, const vehicle::Variant& variant,
                      const VehicleAnalysis& a) {
  nlohmann::json j;
  j["format"] = "roadprof.vehicle";
  j["format_version"] = 1;
  j["variant"] = io::WriteJsonFields(variant);
  j["params"] = vehicle::VehicleToJson(a.p);
  j["statics"] = StaticsJson(a);
  AddModesJson(j, a);
  io::WriteJsonFile(path, j);
}

void RunVehicle(const VehicleArgs& args) {
  io::OutputSet outputs({{"--json", args.json}});
  const vehicle::VehicleParams base =
      args.vehicle.empty() ? vehicle::DefaultJeep() : vehicle::ReadVehicleToml(args.vehicle);
  vehicle::Variant variant;
  const vehicle::VehicleParams p = ApplyVariantOptions(base, args.variant, &variant);
  p.Validate();
  const VehicleAnalysis a = Analyse(p);
  std::ostringstream o;
  o << "vehicle: " << p.name
    << (args.vehicle.empty() ? " (built-in default)" : " (" + args.vehicle + ")") << "\n";
  if (!variant.is_identity()) o << VariantChanges(base, p, variant);
  PrintGeometry(o, a);
  PrintStatics(o, a);
  PrintModes(o, a);
  if (!args.json.empty()) WriteVehicleJson(args.json, variant, a);
  outputs.Commit();
  // The report is the summary: on stderr when the JSON is on stdout (--json -).
  std::fputs(o.str().c_str(), SummaryStream({args.json}));
}

void Setup(CLI::App& app) {
  auto args = std::make_shared<VehicleArgs>();
  app.add_option("--vehicle", args->vehicle,
                 "Vehicle TOML file (default: the built-in jeep, = data/vehicles/jeep.toml)");
  app.add_option("--json", args->json,
                 "Also write parameters, statics and modes to this JSON file");
  const std::function<void()> convert = AddVariantOptions(app, args->variant);
  app.callback([args, convert] {
    convert();
    RunVehicle(*args);
  });
}

}  // namespace

ROADPROF_COMMAND(30, "vehicle", "Print a vehicle's parameters, static state and linearised modes",
                 Setup);

}  // namespace roadprof::cli::cmd_vehicle
