#pragma once
// Vehicle parameters of the rigid-axle full-vehicle ride model (model.h) and
// the quantities that follow from them (masses, centre of gravity, static
// loads and deflections).
//
// The default is the paper's jeep (Yousefzadeh, Azadi and Soltani 2010,
// Table 4). The paper does not give unsprung masses, track, spring and damper
// spacing, axle roll inertias, damper curves (its Fig. 13 is not readable in
// our copy), nor stops; those are assumptions, marked as such in
// data/vehicles/jeep.toml, which DefaultJeep() equals (tested).
//
// Mass bookkeeping (a choice, documented): the axle loads of Table 4 (827 and
// 783 kgf) are what the wheels carry at rest, so they include the axles; they
// sum to the table's total mass 1610 kg, which therefore includes the axles.
// The sprung mass is 1610 kg minus both axle masses, and its centre of gravity
// lies where the sprung shares of the axle loads put it. The pitch and roll
// inertias of Table 4 are taken as the sprung body's.
//
// Sign conventions: suspension deflection and velocity are positive in
// compression; spring curves give force against deflection from the spring's
// free length; damper curves give force against compression velocity.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/io/field_info.h"

namespace roadprof::vehicle {

// A force curve: force_N[i] at x[i], linear between points, extended beyond
// the ends with the end segments' slopes.
struct CurveParams {
  std::vector<double> x;        // [k] deflection (m) or velocity (m/s), increasing
  std::vector<double> force_N;  // [k] force, increasing
  bool operator==(const CurveParams&) const = default;
};

// A curve's fields under its table's keys: flat in the axle's TOML table
// (x_key, force_key: "spring_deflection_m", "spring_force_N"), an object
// {"x", "force_N"} in JSON (json_key: "spring").
template <class V>
void VisitCurve(V& v, CurveParams& c, std::string_view json_key, std::string_view x_key,
                std::string_view x_help, const Range& x_range, std::string_view force_key) {
  using io::FieldInfo;
  v.Table(
      FieldInfo{.key = "", .help = x_help, .json_key = json_key}, io::FieldGroup{[&](auto& w) {
        w(
            FieldInfo{
                .key = x_key, .help = x_help, .required = true, .range = x_range, .json_key = "x"},
            c.x);
        w(FieldInfo{.key = force_key,
                    .help = "force at each point, N",
                    .required = true,
                    .range = kForceRange,
                    .json_key = "force_N"},
          c.force_N);
      }});
}

struct AxleParams {
  double load_mass_kg = 0;        // static axle load as a mass (load in kgf)
  double unsprung_mass_kg = 0;    // axle, wheels, tyres, brakes, half the links
  double roll_inertia_kg_m2 = 0;  // of the axle assembly about its centre
  double track_m = 0;             // distance between the tyre contact centres
  double spring_spacing_m = 0;    // lateral distance between the two springs
  double damper_spacing_m = 0;    // lateral distance between the two dampers
  CurveParams spring;             // one spring: deflection (m) -> force (N)
  CurveParams damper;             // one damper: compression velocity (m/s) -> force (N)
  double bump_travel_m = 0;       // compression from static to bump-stop contact
  double rebound_travel_m = 0;    // extension from static to rebound-stop contact
  bool operator==(const AxleParams&) const = default;

  // The keys of a [front] or [rear] table, every one required.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo;
    v(FieldInfo{.key = "load_mass_kg",
                .help = "static axle load as a mass, kg",
                .required = true,
                .range = kAxleMassRange},
      load_mass_kg);
    v(FieldInfo{.key = "unsprung_mass_kg",
                .help = "axle, wheels, tyres, brakes, half the links, kg",
                .required = true,
                .range = kAxleMassRange},
      unsprung_mass_kg);
    v(FieldInfo{.key = "roll_inertia_kg_m2",
                .help = "axle assembly about its centre, kg m^2",
                .required = true,
                .range = kAxleRollInertiaRange},
      roll_inertia_kg_m2);
    v(FieldInfo{.key = "track_m",
                .help = "between the tyre contact centres, m",
                .required = true,
                .range = kTrackRange},
      track_m);
    v(FieldInfo{.key = "spring_spacing_m",
                .help = "between the two springs, m",
                .required = true,
                .range = kSpacingRange},
      spring_spacing_m);
    v(FieldInfo{.key = "damper_spacing_m",
                .help = "between the two dampers, m",
                .required = true,
                .range = kSpacingRange},
      damper_spacing_m);
    VisitCurve(v, spring, "spring", "spring_deflection_m",
               "one spring's deflection from free length, m", kSpringDeflectionRange,
               "spring_force_N");
    VisitCurve(v, damper, "damper", "damper_velocity_m_per_s",
               "one damper's compression velocity, m/s", kDamperVelocityRange, "damper_force_N");
    v(FieldInfo{.key = "bump_travel_m",
                .help = "compression from static to bump-stop contact, m",
                .required = true,
                .range = kStopTravelRange},
      bump_travel_m);
    v(FieldInfo{.key = "rebound_travel_m",
                .help = "extension from static to rebound-stop contact, m",
                .required = true,
                .range = kStopTravelRange},
      rebound_travel_m);
  }
};

struct TyreParams {
  double stiffness_N_per_m = 0;  // vertical, per tyre
  double damping_N_s_per_m = 0;  // vertical, per tyre
  bool lift_off = true;          // force clipped at zero (no pulling); false: linear
  // Contact patch length for the basic enveloping model (tyre_contact.h):
  // the tyre sees the road's moving average over it. 0: point contact.
  double contact_length_m = 0;
  bool operator==(const TyreParams&) const = default;

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo;
    v(FieldInfo{.key = "stiffness_N_per_m",
                .help = "vertical, per tyre, N/m",
                .required = true,
                .range = kTyreStiffnessRange},
      stiffness_N_per_m);
    v(FieldInfo{.key = "damping_N_s_per_m",
                .help = "vertical, per tyre, N s/m",
                .required = true,
                .range = kTyreDampingRange},
      damping_N_s_per_m);
    v(FieldInfo{.key = "lift_off", .help = "force clipped at zero", .required = true}, lift_off);
    v(FieldInfo{.key = "contact_length_m",
                .help = "contact patch length, m (0: point contact; optional)",
                .range = kContactLengthRange},
      contact_length_m);
  }
};

struct StopParams {
  double bump_stiffness_N_per_m = 0;     // each bump stop, linear beyond contact; 0: none
  double rebound_stiffness_N_per_m = 0;  // each rebound stop; 0: none
  bool operator==(const StopParams&) const = default;

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo;
    v(FieldInfo{.key = "bump_stiffness_N_per_m",
                .help = "each bump stop, N/m (0: none)",
                .required = true,
                .range = kStopStiffnessRange},
      bump_stiffness_N_per_m);
    v(FieldInfo{.key = "rebound_stiffness_N_per_m",
                .help = "each rebound stop, N/m (0: none)",
                .required = true,
                .range = kStopStiffnessRange},
      rebound_stiffness_N_per_m);
  }
};

struct VehicleParams {
  std::string name;
  double wheelbase_m = 0;
  double pitch_inertia_kg_m2 = 0;  // sprung body about its centre of gravity
  double roll_inertia_kg_m2 = 0;   // sprung body about its centre of gravity
  double yaw_inertia_kg_m2 = 0;    // not used by the ride model, kept from Table 4
  AxleParams front;
  AxleParams rear;
  TyreParams tyre;
  StopParams stops;

  // Throws InputError naming the field (dotted, as in the TOML file, e.g.
  // "front.unsprung_mass_kg") and the violated bound.
  void Validate() const;

  // The keys of a vehicle file, every table and key required but
  // tyre.contact_length_m: TOML (data/vehicles/jeep.toml) with a [body]
  // table; JSON (`roadprof vehicle --json`) with the body's keys at the top.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo;
    v(FieldInfo{.key = "name", .help = "vehicle name", .required = true}, name);
    v.Table(
        FieldInfo{.key = "body", .help = "sprung body", .required = true, .json_key = ""},
        io::FieldGroup{[this](auto& w) {
          w(
              FieldInfo{
                  .key = "wheelbase_m", .help = "m", .required = true, .range = kWheelbaseRange},
              wheelbase_m);
          w(FieldInfo{.key = "pitch_inertia_kg_m2",
                      .help = "sprung body about its CG, kg m^2",
                      .required = true,
                      .range = kBodyInertiaRange},
            pitch_inertia_kg_m2);
          w(FieldInfo{.key = "roll_inertia_kg_m2",
                      .help = "sprung body about its CG, kg m^2",
                      .required = true,
                      .range = kBodyInertiaRange},
            roll_inertia_kg_m2);
          w(FieldInfo{.key = "yaw_inertia_kg_m2",
                      .help = "not used by the ride model, kg m^2",
                      .required = true,
                      .range = kBodyInertiaRange},
            yaw_inertia_kg_m2);
        }});
    v.Table(FieldInfo{.key = "front", .help = "front axle", .required = true}, front);
    v.Table(FieldInfo{.key = "rear", .help = "rear axle", .required = true}, rear);
    v.Table(FieldInfo{.key = "tyre", .help = "tyres", .required = true}, tyre);
    v.Table(FieldInfo{.key = "stops", .help = "bump and rebound stops", .required = true}, stops);
  }

  double total_mass_kg() const { return front.load_mass_kg + rear.load_mass_kg; }
  double sprung_mass_kg() const {
    return total_mass_kg() - front.unsprung_mass_kg - rear.unsprung_mass_kg;
  }
  bool operator==(const VehicleParams&) const = default;
};

// What follows from the parameters at rest on a flat road.
struct VehicleStatics {
  double total_mass_kg = 0;
  double sprung_mass_kg = 0;
  double cg_to_front_axle_m = 0;         // whole vehicle
  double sprung_cg_to_front_axle_m = 0;  // a
  double sprung_cg_to_rear_axle_m = 0;   // b = wheelbase - a
  double wheel_load_front_N = 0;         // per tyre
  double wheel_load_rear_N = 0;
  double spring_load_front_N = 0;  // per spring
  double spring_load_rear_N = 0;
  double spring_deflection_front_m = 0;  // from free length, static
  double spring_deflection_rear_m = 0;
  double spring_rate_front_N_per_m = 0;  // tangent at the static deflection
  double spring_rate_rear_N_per_m = 0;
  double damper_rate_front_N_s_per_m = 0;  // equivalent linear: mean of the
  double damper_rate_rear_N_s_per_m = 0;   // low-speed bump and rebound slopes
  double tyre_deflection_front_m = 0;      // static
  double tyre_deflection_rear_m = 0;
};

VehicleStatics Statics(const VehicleParams& p);

// The paper's jeep (Table 4 plus the documented assumptions).
VehicleParams DefaultJeep();

// The linear variant of `p` (same layout): springs replaced by straight lines
// tangent at the static deflection, dampers by straight lines through zero
// with the equivalent linear rate, no stops, tyres that can pull (no
// lift-off). Its static state equals that of `p`.
VehicleParams Linearised(const VehicleParams& p);

// Reads a vehicle TOML file (every key required but the optional
// tyre.contact_length_m, default 0; see data/vehicles/jeep.toml).
// Unknown keys and out-of-range values are refused with an InputError naming
// file, line and key.
VehicleParams ReadVehicleToml(const std::string& path);
VehicleParams ParseVehicleToml(const std::string& text, const std::string& source);
// The TOML text of a vehicle (ParseVehicleToml reads it back field for field).
std::string VehicleToToml(const VehicleParams& p);
// The JSON object of a vehicle's parameters (as `roadprof vehicle --json`
// writes them under "params"), and its reader (every key checked as in a
// file; unknown keys refused).
nlohmann::json VehicleToJson(const VehicleParams& p);
VehicleParams VehicleFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace roadprof::vehicle
