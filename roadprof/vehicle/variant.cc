#include "roadprof/vehicle/variant.h"

#include <charconv>
#include <cmath>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"
#include "roadprof/io/fields.h"
#include "roadprof/io/toml_file.h"

namespace roadprof::vehicle {
namespace {

// A number filling all of `cell` (io's one reader of numbers as text).
bool ParseNumber(std::string_view cell, double& x) {
  try {
    x = io::ParseNumberText(cell, "");
  } catch (const InputError&) {
    return false;
  }
  return true;
}

}  // namespace

void Variant::Validate() const {
  roadprof::RequireIn(payload_kg, kPayloadMassRange, "payload_kg");
  roadprof::RequireIn(payload_x_m, kPayloadXRange, "payload_x_m");
  roadprof::RequireIn(payload_y_m, kPayloadYZRange, "payload_y_m");
  roadprof::RequireIn(payload_z_m, kPayloadYZRange, "payload_z_m");
  roadprof::RequireIn(tyre_stiffness_factor, kTyreFactorRange, "tyre_stiffness_factor");
  roadprof::RequireIn(damper_factor, kDamperFactorRange, "damper_factor");
}

std::string Variant::Describe() const {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (payload_kg != 0)
    add((payload_kg > 0 ? "+" : "") + FormatNumber(payload_kg) + " kg at x " +
        FormatNumber(payload_x_m) + " m, y " + FormatNumber(payload_y_m) + " m, z " +
        FormatNumber(payload_z_m) + " m from the sprung CG");
  if (tyre_stiffness_factor != 1) add("tyre stiffness x" + FormatNumber(tyre_stiffness_factor));
  if (damper_factor != 1) add("dampers x" + FormatNumber(damper_factor));
  return s;
}

VehicleParams ApplyVariant(const VehicleParams& p, const Variant& v) {
  v.Validate();
  p.Validate();
  if (v.is_identity()) return p;
  const VehicleStatics s0 = Statics(p);
  const double ms = s0.sprung_mass_kg, mp = v.payload_kg, L = p.wheelbase_m;
  Require(mp >= -0.5 * ms, "payload_kg",
          "must be >= -" + FormatNumber(0.5 * ms) + " kg (at most half the sprung mass " +
              FormatNumber(ms) + " kg removed), got " + FormatNumber(mp));
  VehicleParams q = p;
  q.name = p.name + " (" + v.Describe() + ")";
  q.tyre.stiffness_N_per_m *= v.tyre_stiffness_factor;
  for (AxleParams* a : {&q.front, &q.rear})
    for (double& f : a->damper.force_N) f *= v.damper_factor;
  if (mp != 0) {
    const double a = s0.sprung_cg_to_front_axle_m, b = s0.sprung_cg_to_rear_axle_m;
    const double front_kg = mp * (b + v.payload_x_m) / L, rear_kg = mp * (a - v.payload_x_m) / L;
    q.front.load_mass_kg += front_kg;
    q.rear.load_mass_kg += rear_kg;
    Require(q.front.load_mass_kg > q.front.unsprung_mass_kg &&
                q.rear.load_mass_kg > q.rear.unsprung_mass_kg,
            "payload_x_m",
            "puts " + FormatNumber(front_kg) + " kg on the front axle and " +
                FormatNumber(rear_kg) + " kg on the rear: an axle would lift off");
    const double m1 = ms + mp;
    const double dx = mp * v.payload_x_m / m1, dy = mp * v.payload_y_m / m1,
                 dz = mp * v.payload_z_m / m1;
    const double rx = v.payload_x_m - dx, ry = v.payload_y_m - dy, rz = v.payload_z_m - dz;
    q.pitch_inertia_kg_m2 += ms * (dx * dx + dz * dz) + mp * (rx * rx + rz * rz);
    q.roll_inertia_kg_m2 += ms * (dy * dy + dz * dz) + mp * (ry * ry + rz * rz);
    q.yaw_inertia_kg_m2 += ms * (dx * dx + dy * dy) + mp * (rx * rx + ry * ry);
    Require(q.pitch_inertia_kg_m2 > 0 && q.roll_inertia_kg_m2 > 0 && q.yaw_inertia_kg_m2 > 0,
            "payload_kg", "removes more inertia than the body has");
    // The static working point: the springs' new static deflections on their
    // curves; the stops stay at their deflections from the free length.
    MoveStopTravelsToNewStatics(p, &q);
    Require(q.front.bump_travel_m > 0 && q.rear.bump_travel_m > 0, "payload_kg",
            "sits the body on its bump stops (static travel left: front " +
                FormatNumber(q.front.bump_travel_m) + " m, rear " +
                FormatNumber(q.rear.bump_travel_m) + " m)");
    Require(q.front.rebound_travel_m > 0 && q.rear.rebound_travel_m > 0, "payload_kg",
            "lifts the body onto its rebound stops");
  }
  try {
    q.Validate();
  } catch (const InputError& e) {
    throw InputError({"", 0, "payload_kg"},
                     "gives an invalid vehicle: " + e.where().field + " " + e.bare_message());
  }
  return q;
}

Variant ParseVariantSpec(std::string_view payload, double tyre_stiffness_factor,
                         double damper_factor) {
  Variant v;
  v.tyre_stiffness_factor = tyre_stiffness_factor;
  v.damper_factor = damper_factor;
  if (!payload.empty()) {
    auto bad = [&]() {
      return InputError({"", 0, "--payload"},
                        "expected KG, KG@X or KG@X,Y,Z (kg; m from the sprung CG, x forward, y "
                        "left, z up), got " +
                            QuoteForMessage(payload));
    };
    const auto at = payload.find('@');
    if (!ParseNumber(payload.substr(0, at), v.payload_kg)) throw bad();
    if (at != std::string_view::npos) {
      std::string_view pos = payload.substr(at + 1);
      std::vector<double> xyz;
      for (;;) {
        const auto comma = pos.find(',');
        double x = 0;
        if (!ParseNumber(pos.substr(0, comma), x)) throw bad();
        xyz.push_back(x);
        if (comma == std::string_view::npos) break;
        pos = pos.substr(comma + 1);
      }
      if (xyz.size() != 1 && xyz.size() != 3) throw bad();
      v.payload_x_m = xyz[0];
      if (xyz.size() == 3) {
        v.payload_y_m = xyz[1];
        v.payload_z_m = xyz[2];
      }
    }
  }
  try {
    v.Validate();
  } catch (const InputError& e) {
    const std::string& f = e.where().field;
    const char* option = f == "tyre_stiffness_factor" ? "--tyre-factor"
                         : f == "damper_factor"       ? "--damper-factor"
                                                      : "--payload";
    throw InputError({"", 0, option}, f + " " + e.bare_message());
  }
  return v;
}

Variant ReadVariantToml(const toml::table& t, const std::string& file, const std::string& prefix) {
  io::TomlSection s(t, file, prefix);
  Variant v;
  io::ReadTomlFields(s, &v);
  s.RejectUnknown();
  try {
    v.Validate();
  } catch (const InputError& e) {
    s.Fail(e.where().field, e.bare_message());
  }
  return v;
}

void MoveStopTravelsToNewStatics(const VehicleParams& before, VehicleParams* after) {
  const VehicleStatics s0 = Statics(before), s1 = Statics(*after);
  const double sink_f = s1.spring_deflection_front_m - s0.spring_deflection_front_m;
  const double sink_r = s1.spring_deflection_rear_m - s0.spring_deflection_rear_m;
  after->front.bump_travel_m -= sink_f;
  after->front.rebound_travel_m += sink_f;
  after->rear.bump_travel_m -= sink_r;
  after->rear.rebound_travel_m += sink_r;
}

}  // namespace roadprof::vehicle
