#pragma once
// The vehicle-variant flags shared by `roadprof vehicle` and `roadprof
// simulate` (issue 11.4): --payload, --tyre-factor, --damper-factor.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/variant.h"

namespace roadprof::cli {

struct VariantArgs {
  std::string payload;  // KG[@X[,Y,Z]]
  double tyre_factor = 1;
  double damper_factor = 1;
};

inline void AddVariantOptions(CLI::App& app, VariantArgs& v) {
  app.add_option("--payload", v.payload,
                 "Payload on the sprung body: KG (at its CG), KG@X or KG@X,Y,Z with X forward, Y "
                 "left, Z up from the sprung CG, m (e.g. 150@-0.3; negative KG removes mass, "
                 "at most half the sprung mass; Y and Z enter the inertias only)");
  app.add_option("--tyre-factor", v.tyre_factor,
                 "Tyre vertical stiffness factor (a pressure change), in [0.25, 4]")
      ->capture_default_str();
  app.add_option("--damper-factor", v.damper_factor, "Factor on every damper force, in (0, 10]")
      ->capture_default_str();
}

// The variant of `base` the flags ask for (base itself when none). Errors
// name the flag.
inline vehicle::VehicleParams ApplyVariantOptions(const vehicle::VehicleParams& base,
                                                  const VariantArgs& args,
                                                  vehicle::Variant* variant = nullptr) {
  const vehicle::Variant v =
      vehicle::ParseVariantSpec(args.payload, args.tyre_factor, args.damper_factor);
  if (variant) *variant = v;
  try {
    return vehicle::ApplyVariant(base, v);
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    const std::string& f = e.where().field;
    const char* option = f == "tyre_stiffness_factor" ? "--tyre-factor"
                         : f == "damper_factor"       ? "--damper-factor"
                                                      : "--payload";
    throw InputError({"", 0, option}, e.bare_message());
  }
}

}  // namespace roadprof::cli
