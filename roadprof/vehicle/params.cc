#include "roadprof/vehicle/params.h"

#include <cmath>
#include <sstream>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/fields.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/vehicle/force_elements.h"

namespace roadprof::vehicle {
namespace {

void RequireRange(double v, double lo, double hi, const std::string& field, const char* unit,
                  bool lo_open = true) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  Require(ok, field,
          "must be in " + std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " +
              FormatNumber(hi) + "] " + unit + ", got " + FormatNumber(v));
}

// Springs must increase strictly (the static deflection is the inverse);
// dampers need only not decrease (zero damping is allowed, e.g. for tests).
void ValidateCurve(const CurveParams& c, const std::string& x_field, const std::string& f_field,
                   bool strict) {
  Require(c.x.size() >= 2 && c.x.size() <= 32, x_field,
          "needs 2 to 32 points, got " + std::to_string(c.x.size()));
  Require(c.force_N.size() == c.x.size(), f_field,
          "must have as many points as " + x_field + " (" + std::to_string(c.x.size()) + "), got " +
              std::to_string(c.force_N.size()));
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    Require(std::isfinite(c.x[i]), x_field, "point " + std::to_string(i) + " is not finite");
    Require(std::isfinite(c.force_N[i]), f_field, "point " + std::to_string(i) + " is not finite");
    // Plausible for a road vehicle: finite forces and rates a suspension
    // can have, so the model stays integrable.
    const Range& x_range = strict ? kSpringDeflectionRange : kDamperVelocityRange;
    Require(x_range.Contains(c.x[i]), x_field,
            "point " + std::to_string(i) + " (" + FormatNumber(c.x[i]) + ") is outside " +
                x_range.Text());
    Require(kForceRange.Contains(c.force_N[i]), f_field,
            "point " + std::to_string(i) + " (" + FormatNumber(c.force_N[i]) + " N) is outside " +
                kForceRange.Text());
    if (i > 0) {
      const double slope = (c.force_N[i] - c.force_N[i - 1]) / (c.x[i] - c.x[i - 1]);
      Require(slope <= (strict ? 1e8 : 1e6), f_field,
              "rises by " + FormatNumber(slope) + (strict ? " N/m" : " N s/m") +
                  " between points " + std::to_string(i - 1) + " and " + std::to_string(i) +
                  ", beyond " + (strict ? "1e8 N/m" : "1e6 N s/m"));
    }
    if (i > 0) {
      Require(c.x[i] > c.x[i - 1], x_field,
              "must increase strictly, but point " + std::to_string(i) + " (" +
                  FormatNumber(c.x[i]) + ") <= point " + std::to_string(i - 1) + " (" +
                  FormatNumber(c.x[i - 1]) + ")");
      Require(strict ? c.force_N[i] > c.force_N[i - 1] : c.force_N[i] >= c.force_N[i - 1], f_field,
              std::string(strict ? "must increase strictly" : "must not decrease") +
                  " (a force element with a falling curve is unstable), but point " +
                  std::to_string(i) + " (" + FormatNumber(c.force_N[i]) + ") " +
                  (strict ? "<=" : "<") + " point " + std::to_string(i - 1) + " (" +
                  FormatNumber(c.force_N[i - 1]) + ")");
    }
  }
}

void ValidateAxle(const AxleParams& a, const std::string& s) {
  RequireIn(a.load_mass_kg, kAxleMassRange, s + ".load_mass_kg");
  RequireRange(a.unsprung_mass_kg, 0, a.load_mass_kg, s + ".unsprung_mass_kg",
               "kg (less than the axle load)");
  Require(a.unsprung_mass_kg < a.load_mass_kg, s + ".unsprung_mass_kg",
          "must be less than " + s + ".load_mass_kg (" + FormatNumber(a.load_mass_kg) + " kg)");
  RequireIn(a.roll_inertia_kg_m2, kAxleRollInertiaRange, s + ".roll_inertia_kg_m2");
  RequireIn(a.track_m, kTrackRange, s + ".track_m");
  RequireRange(a.spring_spacing_m, 0, a.track_m, s + ".spring_spacing_m", "m (at most the track)");
  RequireRange(a.damper_spacing_m, 0, a.track_m, s + ".damper_spacing_m", "m (at most the track)");
  ValidateCurve(a.spring, s + ".spring_deflection_m", s + ".spring_force_N", true);
  ValidateCurve(a.damper, s + ".damper_velocity_m_per_s", s + ".damper_force_N", false);
  const double load = 0.5 * (a.load_mass_kg - a.unsprung_mass_kg) * kGravity_m_per_s2;
  Require(load >= a.spring.force_N.front() && load <= a.spring.force_N.back(),
          s + ".spring_force_N",
          "must span the static spring load " + FormatNumber(load) +
              " N (so the static deflection comes "
              "from the data, not an extrapolation), but spans [" +
              FormatNumber(a.spring.force_N.front()) + ", " +
              FormatNumber(a.spring.force_N.back()) + "] N");
  std::size_t j = 0;
  while (j < a.damper.x.size() && a.damper.x[j] != 0.0) ++j;
  Require(j > 0 && j + 1 < a.damper.x.size(), s + ".damper_velocity_m_per_s",
          "must contain 0 m/s with points on both sides (rebound < 0 < bump)");
  Require(a.damper.force_N[j] == 0.0, s + ".damper_force_N",
          "must be 0 N at 0 m/s, got " + FormatNumber(a.damper.force_N[j]));
  RequireIn(a.bump_travel_m, kStopTravelRange, s + ".bump_travel_m");
  RequireIn(a.rebound_travel_m, kStopTravelRange, s + ".rebound_travel_m");
}

void StaticsOfAxle(const AxleParams& a, double& wheel_load, double& spring_load, double& deflection,
                   double& rate, double& damper_rate, double& tyre_deflection,
                   const TyreParams& tyre) {
  const PiecewiseLinearCurve spring(a.spring);
  wheel_load = 0.5 * a.load_mass_kg * kGravity_m_per_s2;
  spring_load = 0.5 * (a.load_mass_kg - a.unsprung_mass_kg) * kGravity_m_per_s2;
  deflection = spring.Inverse(spring_load);
  rate = spring.Slope(deflection);
  std::size_t j = 0;
  while (j < a.damper.x.size() && a.damper.x[j] != 0.0) ++j;
  const PiecewiseLinearCurve damper(a.damper);
  if (j > 0 && j + 1 < a.damper.x.size()) {
    const double bump = (a.damper.force_N[j + 1] - a.damper.force_N[j]) / (a.damper.x[j + 1]);
    const double rebound = (a.damper.force_N[j] - a.damper.force_N[j - 1]) / (-a.damper.x[j - 1]);
    damper_rate = 0.5 * (bump + rebound);
  } else {
    damper_rate = damper.Slope(0.0);
  }
  tyre_deflection = wheel_load / tyre.stiffness_N_per_m;
}

}  // namespace

void VehicleParams::Validate() const {
  Require(!name.empty(), "name", "must not be empty");
  for (const char ch : name)
    Require(static_cast<unsigned char>(ch) >= 0x20 && ch != 0x7f, "name",
            "must not contain control characters (a newline would break the run file's "
            "comment lines)");
  RequireIn(wheelbase_m, kWheelbaseRange, "body.wheelbase_m");
  RequireIn(pitch_inertia_kg_m2, kBodyInertiaRange, "body.pitch_inertia_kg_m2");
  RequireIn(roll_inertia_kg_m2, kBodyInertiaRange, "body.roll_inertia_kg_m2");
  RequireIn(yaw_inertia_kg_m2, kBodyInertiaRange, "body.yaw_inertia_kg_m2");
  RequireIn(tyre.stiffness_N_per_m, kTyreStiffnessRange, "tyre.stiffness_N_per_m");
  RequireIn(tyre.damping_N_s_per_m, kTyreDampingRange, "tyre.damping_N_s_per_m");
  RequireIn(tyre.contact_length_m, kContactLengthRange, "tyre.contact_length_m");
  RequireIn(stops.bump_stiffness_N_per_m, kStopStiffnessRange, "stops.bump_stiffness_N_per_m");
  RequireIn(stops.rebound_stiffness_N_per_m, kStopStiffnessRange,
            "stops.rebound_stiffness_N_per_m");
  ValidateAxle(front, "front");
  ValidateAxle(rear, "rear");
  // Radii of gyration a road vehicle can have: an inertia of 1e-300 kg m^2
  // passes "> 0" but makes a mode of ~1e150 Hz that no step resolves.
  auto gyration = [](double inertia, double mass, const std::string& field) {
    const double r = std::sqrt(inertia / mass);
    Require(r >= 0.05 && r <= 10, field,
            "gives a radius of gyration of " + FormatNumber(r) + " m (about " + FormatNumber(mass) +
                " kg); a road vehicle has 0.05-10 m");
  };
  gyration(pitch_inertia_kg_m2, sprung_mass_kg(), "body.pitch_inertia_kg_m2");
  gyration(roll_inertia_kg_m2, sprung_mass_kg(), "body.roll_inertia_kg_m2");
  gyration(front.roll_inertia_kg_m2, front.unsprung_mass_kg, "front.roll_inertia_kg_m2");
  gyration(rear.roll_inertia_kg_m2, rear.unsprung_mass_kg, "rear.roll_inertia_kg_m2");
}

VehicleStatics Statics(const VehicleParams& p) {
  VehicleStatics s;
  s.total_mass_kg = p.total_mass_kg();
  s.sprung_mass_kg = p.sprung_mass_kg();
  s.cg_to_front_axle_m = p.wheelbase_m * p.rear.load_mass_kg / s.total_mass_kg;
  s.sprung_cg_to_front_axle_m =
      p.wheelbase_m * (p.rear.load_mass_kg - p.rear.unsprung_mass_kg) / s.sprung_mass_kg;
  s.sprung_cg_to_rear_axle_m = p.wheelbase_m - s.sprung_cg_to_front_axle_m;
  StaticsOfAxle(p.front, s.wheel_load_front_N, s.spring_load_front_N, s.spring_deflection_front_m,
                s.spring_rate_front_N_per_m, s.damper_rate_front_N_s_per_m,
                s.tyre_deflection_front_m, p.tyre);
  StaticsOfAxle(p.rear, s.wheel_load_rear_N, s.spring_load_rear_N, s.spring_deflection_rear_m,
                s.spring_rate_rear_N_per_m, s.damper_rate_rear_N_s_per_m, s.tyre_deflection_rear_m,
                p.tyre);
  return s;
}

VehicleParams Linearised(const VehicleParams& p) {
  const VehicleStatics s = Statics(p);
  VehicleParams l = p;
  l.name = p.name + " (linearised)";
  auto line = [](double x0, double f0, double k) {
    return CurveParams{{x0 - 1.0, x0 + 1.0}, {f0 - k, f0 + k}};
  };
  l.front.spring =
      line(s.spring_deflection_front_m, s.spring_load_front_N, s.spring_rate_front_N_per_m);
  l.rear.spring =
      line(s.spring_deflection_rear_m, s.spring_load_rear_N, s.spring_rate_rear_N_per_m);
  l.front.damper = {{-1.0, 0.0, 1.0},
                    {-s.damper_rate_front_N_s_per_m, 0.0, s.damper_rate_front_N_s_per_m}};
  l.rear.damper = {{-1.0, 0.0, 1.0},
                   {-s.damper_rate_rear_N_s_per_m, 0.0, s.damper_rate_rear_N_s_per_m}};
  l.stops.bump_stiffness_N_per_m = 0;
  l.stops.rebound_stiffness_N_per_m = 0;
  l.tyre.lift_off = false;
  return l;
}

VehicleParams DefaultJeep() {
  VehicleParams p;
  p.name = "jeep";
  p.wheelbase_m = 2.28;                           // Table 4
  p.pitch_inertia_kg_m2 = 1949;                   // Table 4
  p.roll_inertia_kg_m2 = 569.2;                   // Table 4
  p.yaw_inertia_kg_m2 = 2467;                     // Table 4
  p.front.load_mass_kg = 827;                     // Table 4 (827 kgf)
  p.front.unsprung_mass_kg = 115;                 // assumption
  p.front.roll_inertia_kg_m2 = 45;                // assumption
  p.front.track_m = 1.45;                         // assumption
  p.front.spring_spacing_m = 1.0;                 // assumption
  p.front.damper_spacing_m = 1.1;                 // assumption
  p.front.spring = {{0.0, 0.35}, {0.0, 7875.0}};  // linear 22 500 N/m, Table 4
  p.front.damper = {{-1.0, -0.25, 0.0, 0.25, 1.0},
                    {-1831.25, -732.5, 0, 292.5, 731.25}};  // assumption, knee 0.25 m/s, 50 %
  p.front.bump_travel_m = 0.09;                             // assumption
  p.front.rebound_travel_m = 0.10;                          // assumption
  p.rear.load_mass_kg = 783;                                // Table 4 (783 kgf)
  p.rear.unsprung_mass_kg = 125;                            // assumption
  p.rear.roll_inertia_kg_m2 = 50;                           // assumption
  p.rear.track_m = 1.45;                                    // assumption
  p.rear.spring_spacing_m = 1.0;                            // assumption
  p.rear.damper_spacing_m = 1.1;                            // assumption
  // Progressive, mean slope over 0-140 mm (and rate at the static point)
  // 55 720 N/m; see data/vehicles/jeep.toml for why.
  p.rear.spring = {{0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16},
                   {0, 705.0, 1546.5, 2524.5, 3638.9, 4889.7, 6277.0, 7800.8, 9461.0}};
  p.rear.damper = {{-1.0, -0.25, 0.0, 0.25, 1.0},
                   {-3418.75, -1367.5, 0, 555, 1387.5}};  // assumption, knee 0.25 m/s, 50 %
  p.rear.bump_travel_m = 0.075;                           // assumption
  p.rear.rebound_travel_m = 0.055;                        // assumption
  p.tyre.stiffness_N_per_m = 220e3;                       // Table 4
  p.tyre.damping_N_s_per_m = 300;                         // Table 4
  p.tyre.lift_off = true;
  p.stops.bump_stiffness_N_per_m = 200e3;     // assumption
  p.stops.rebound_stiffness_N_per_m = 200e3;  // assumption
  return p;
}

VehicleParams ParseVehicleToml(const std::string& text, const std::string& source) {
  const toml::table table = io::ParseTomlText(text, source);
  io::TomlSection top(table, source);
  VehicleParams p;
  io::ReadTomlFields(top, &p);
  top.RejectUnknown();
  try {
    p.Validate();
  } catch (const InputError& e) {
    // Validate names the dotted key; add the file and the key's line.
    const std::string& field = e.where().field;
    int line = 0;
    if (const toml::node* n = table.at_path(field).node())
      line = static_cast<int>(n->source().begin.line);
    throw InputError({source, line, field}, e.bare_message());
  }
  return p;
}

std::string VehicleToToml(const VehicleParams& p) {
  return "# roadprof vehicle\n" + io::WriteTomlFields(p);
}

nlohmann::json VehicleToJson(const VehicleParams& p) { return io::WriteJsonFields(p); }

VehicleParams VehicleFromJson(const nlohmann::json& j, const std::string& source) {
  VehicleParams p;
  io::ReadJsonFields(j, source, &p);
  try {
    p.Validate();
  } catch (const InputError& e) {
    throw InputError({source, 0, e.where().field}, e.bare_message());
  }
  return p;
}

VehicleParams ReadVehicleToml(const std::string& path) {
  return ParseVehicleToml(io::ReadFile(path), path);
}

}  // namespace roadprof::vehicle
