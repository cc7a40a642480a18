#pragma once
// Vehicle variants: the same vehicle loaded differently, as a
// small override of a vehicle file. Users never know their vehicle exactly;
// a study drives a few variants of it.
//
// Payload. A point mass m_p on the sprung body at (x_p, y_p, z_p) from the
// sprung body's centre of gravity (x forward, y left, z up). It is shared
// between the axles by the lever rule, front m_p (b + x_p) / L and rear
// m_p (a - x_p) / L (a, b the sprung CG's distances to the front and rear
// axles, L the wheelbase), so the axle loads, the sprung mass
// m_s' = m_s + m_p and its centre of gravity (moved by m_p r_p / m_s') follow
// the usual bookkeeping of params.h. The body's inertias about the new
// centre of gravity follow from the parallel-axis (Huygens-Steiner) theorem
// for the old body and the point mass:
//   I_y' = I_y + m_s (dx^2 + dz^2) + m_p ((x_p - dx)^2 + (z_p - dz)^2)
// (dx, dz the CG shift; I_x' with y for x, the yaw inertia with x and y). A
// negative payload removes mass (an unloaded vehicle), at most half the
// sprung mass. The ride model is laterally symmetric and has no CG height:
// y_p and z_p enter the inertias only (a lateral payload's static roll and
// left/right load split are not modelled).
//
// Static working point. The springs' static deflections follow from the new
// spring loads on their curves (Statics(), as when a vehicle file is read);
// the stops stay where they are on the spring (contact at a fixed
// deflection from the free length), so a payload that sits the body lower by
// d uses d of the bump travel and adds d to the rebound travel. A payload
// that puts the static point on a bump stop is refused.
//
// Tyres and dampers. tyre_stiffness_factor scales the vertical tyre
// stiffness (a pressure change; the static tyre deflection follows);
// damper_factor scales every damper curve's forces (worn or uprated
// dampers).
#include <toml++/toml.h>

#include <string>
#include <string_view>

#include "roadprof/vehicle/params.h"

namespace roadprof::vehicle {

// A payload's mass and its place from the sprung CG (the quantities of a
// variant beside those of common/quantities.h).
inline constexpr Range kPayloadMassRange{-1e5, 1e5, false, false, "kg"};
inline constexpr Range kPayloadXRange{-10, 10, false, false, "m"};
inline constexpr Range kPayloadYZRange{-2, 2, false, false, "m"};

struct Variant {
  double payload_kg = 0;             // may be negative down to -0.5 x the sprung mass
  double payload_x_m = 0;            // longitudinal position of the payload's centre, m from the
                                     // sprung mass CG, + forward
  double payload_y_m = 0;            // lateral, + left (inertias only)
  double payload_z_m = 0;            // height above the CG (inertias only)
  double tyre_stiffness_factor = 1;  // in [0.25, 4]
  double damper_factor = 1;          // in (0, 10]
  // Throws InputError naming the field and the bound. The payload's bound
  // against the sprung mass is ApplyVariant's (it needs the vehicle).
  void Validate() const;
  bool is_identity() const {
    return payload_kg == 0 && tyre_stiffness_factor == 1 && damper_factor == 1;
  }
  // "+150 kg at x -0.3 m, tyres x0.9, dampers x1.1" (empty for the identity).
  std::string Describe() const;
  bool operator==(const Variant&) const = default;

  // The keys of a [variant]-like table and of `roadprof vehicle --json`'s
  // "variant" (the CLI's --payload KG@X,Y,Z is ParseVariantSpec's).
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    v(FieldInfo{.key = "payload_kg", .help = "kg", .scope = kInFile, .range = kPayloadMassRange},
      payload_kg);
    v(FieldInfo{.key = "payload_x_m", .help = "m", .scope = kInFile, .range = kPayloadXRange},
      payload_x_m);
    v(FieldInfo{.key = "payload_y_m", .help = "m", .scope = kInFile, .range = kPayloadYZRange},
      payload_y_m);
    v(FieldInfo{.key = "payload_z_m", .help = "m", .scope = kInFile, .range = kPayloadYZRange},
      payload_z_m);
    v(FieldInfo{.key = "tyre_stiffness_factor",
                .help = "1",
                .scope = kInFile,
                .range = kTyreFactorRange},
      tyre_stiffness_factor);
    v(FieldInfo{.key = "damper_factor", .help = "1", .scope = kInFile, .range = kDamperFactorRange},
      damper_factor);
  }
};

// The variant of `p`; returns p itself for the identity variant. Throws
// InputError (field as in Variant) when the result is not a valid vehicle:
// too much mass removed, the static point beyond a stop, an inertia that
// becomes implausible.
VehicleParams ApplyVariant(const VehicleParams& p, const Variant& v);

// After a change of masses or springs the body settles at a new static
// working point; the stops stay at their deflections from the free length,
// so the travel left to each stop moves by the springs' extra sink from the
// working point of `before` (what ApplyVariant and calibrate both need).
void MoveStopTravelsToNewStatics(const VehicleParams& before, VehicleParams* after);

// From the CLI: `payload` is "KG" (at the CG) or "KG@X" or "KG@X,Y,Z" (m
// from the sprung CG, x forward, y left, z up), empty for none. Errors name
// "--payload", "--tyre-factor" or "--damper-factor".
Variant ParseVariantSpec(std::string_view payload, double tyre_stiffness_factor = 1,
                         double damper_factor = 1);

// From a TOML table with the keys payload_kg, payload_x_m, payload_y_m,
// payload_z_m, tyre_stiffness_factor, damper_factor (all optional, defaults
// as above); an unknown key or a bad value is refused naming file:line:key.
// `prefix` is the table's dotted path in the file, for messages
// ("variant" gives "variant.payload_kg").
Variant ReadVariantToml(const toml::table& t, const std::string& file,
                        const std::string& prefix = "");

}  // namespace roadprof::vehicle
