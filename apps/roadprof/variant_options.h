#pragma once
// The vehicle-variant flags shared by `roadprof vehicle` and `roadprof
// simulate`: --payload, --tyre-factor, --damper-factor.
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

#include "apps/roadprof/flags.h"
#include "roadprof/common/error.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/variant.h"

namespace roadprof::cli {

struct VariantArgs {
  std::string payload;  // KG[@X[,Y,Z]]
  double tyre_factor = 1;
  double damper_factor = 1;

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "payload",
                .help = "Payload on the sprung body: KG (at its CG), KG@X or KG@X,Y,Z with X "
                        "forward, Y left, Z up from the sprung CG, m (e.g. 150@-0.3; negative KG "
                        "removes mass, at most half the sprung mass; Y and Z enter the inertias "
                        "only)",
                .scope = kOnCommandLine},
      payload);
    v(FieldInfo{.key = "tyre_factor",
                .help = "Tyre vertical stiffness factor (a pressure change)",
                .scope = kOnCommandLine,
                .range = kTyreFactorRange},
      tyre_factor);
    v(FieldInfo{.key = "damper_factor",
                .help = "Factor on every damper force",
                .scope = kOnCommandLine,
                .range = kDamperFactorRange},
      damper_factor);
  }
};

// Adds the variant flags; returns the converter to call first in the callback.
inline std::function<void()> AddVariantOptions(CLI::App& app, VariantArgs& v) {
  return AddFlags(app, &v);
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
