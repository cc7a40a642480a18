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
#include <string>
#include <vector>

namespace roadprof::vehicle {

// A force curve: force_N[i] at x[i], linear between points, extended beyond
// the ends with the end segments' slopes.
struct CurveParams {
  std::vector<double> x;        // [k] deflection (m) or velocity (m/s), increasing
  std::vector<double> force_N;  // [k] force, increasing
  bool operator==(const CurveParams&) const = default;
};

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
};

struct TyreParams {
  double stiffness_N_per_m = 0;  // vertical, per tyre
  double damping_N_s_per_m = 0;  // vertical, per tyre
  bool lift_off = true;          // force clipped at zero (no pulling); false: linear
  // Contact patch length for the basic enveloping model (tyre_contact.h):
  // the tyre sees the road's moving average over it. 0: point contact.
  double contact_length_m = 0;
  bool operator==(const TyreParams&) const = default;
};

struct StopParams {
  double bump_stiffness_N_per_m = 0;     // each bump stop, linear beyond contact; 0: none
  double rebound_stiffness_N_per_m = 0;  // each rebound stop; 0: none
  bool operator==(const StopParams&) const = default;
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

}  // namespace roadprof::vehicle
