#include "roadprof/nn/model_file.h"

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/io/json_file.h"
#include "roadprof/nn/delays.h"

namespace roadprof::nn {
namespace {

using nlohmann::json;

json VecToJson(const Vec& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

[[noreturn]] void Fail(const std::string& source, const std::string& field,
                       const std::string& msg) {
  throw InputError({source, 0, field}, msg);
}

const json& Field(const json& j, const std::string& key, const std::string& source) {
  if (!j.contains(key)) Fail(source, key, "missing");
  return j.at(key);
}

Vec VecFrom(const json& j, const std::string& key, const std::string& source) {
  const json& a = Field(j, key, source);
  if (!a.is_array()) Fail(source, key, "expected an array of numbers");
  Vec v(static_cast<long>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) Fail(source, key, "element " + std::to_string(i) + " is not a number");
    v(static_cast<long>(i)) = a[i].get<double>();
    if (!std::isfinite(v(static_cast<long>(i))))
      Fail(source, key, "element " + std::to_string(i) + " is not finite");
  }
  return v;
}

// An integer in [lo, hi], read in 64 bits so that a huge value is refused
// as itself instead of wrapping into range.
int IntFrom(const json& e, const std::string& key, const std::string& source, long long lo,
            long long hi) {
  if (!e.is_number_integer()) Fail(source, key, "expected an integer");
  if (e.is_number_unsigned() ? e.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                             : e.get<long long>() < lo || e.get<long long>() > hi)
    Fail(source, key,
         e.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(e.get<long long>());
}

std::vector<int> IntsFrom(const json& j, const std::string& key, const std::string& source) {
  const json& a = Field(j, key, source);
  if (!a.is_array()) Fail(source, key, "expected an array of integers");
  std::vector<int> v;
  for (const auto& e : a) v.push_back(IntFrom(e, key, source, -kMaxDelay, kMaxDelay));
  return v;
}

std::vector<std::string> NamesFrom(const json& j, const std::string& key,
                                   const std::string& source) {
  const json& a = Field(j, key, source);
  if (!a.is_array()) Fail(source, key, "expected an array of names");
  std::vector<std::string> v;
  for (const auto& e : a) {
    if (!e.is_string()) Fail(source, key, "expected strings");
    v.push_back(e.get<std::string>());
  }
  return v;
}

MinMaxScaling ScalingFrom(const json& j, const std::string& key, const std::string& source) {
  const json& s = Field(j, key, source);
  if (!s.is_object()) Fail(source, key, "expected an object with min and max");
  if (s.value("method", std::string("mapminmax")) != "mapminmax")
    Fail(source, key + ".method", "only mapminmax is supported");
  return {VecFrom(s, "min", source + " (" + key + ")"),
          VecFrom(s, "max", source + " (" + key + ")")};
}

json ScalingToJson(const MinMaxScaling& s) {
  return {{"method", "mapminmax"}, {"min", VecToJson(s.min)}, {"max", VecToJson(s.max)}};
}

}  // namespace

json NarxToJson(const NarxModel& m) {
  json layers = json::array();
  for (const auto& l : m.shape.layers())
    layers.push_back({{"size", l.size}, {"activation", ActivationName(l.activation)}});
  json j;
  j["format"] = kNarxFormat;
  j["format_version"] = kNarxFormatVersion;
  j["sample_rate_hz"] = m.sample_rate_hz;
  j["input_channels"] = m.input_channels;
  j["output_channels"] = m.output_channels;
  j["input_delays"] = m.input_delays;
  j["feedback_delays"] = m.feedback_delays;
  j["num_network_inputs"] = m.shape.num_inputs();
  j["layers"] = layers;
  j["input_scaling"] = ScalingToJson(m.input_scaling);
  j["output_scaling"] = ScalingToJson(m.output_scaling);
  j["weight_layout"] = "per layer [W b] column-major";
  j["weights"] = VecToJson(m.weights);
  j["training"] = m.training;
  return j;
}

NarxModel NarxFromJson(const json& j, const std::string& source) {
  // The version in 64 bits first: read as int, 99999999999999 would be
  // reported as 276447231.
  if (j.is_object() && j.contains("format_version") && j["format_version"].is_number_integer() &&
      j.value("format", std::string()) == kNarxFormat &&
      (j["format_version"].is_number_unsigned()
           ? j["format_version"].get<unsigned long long>() !=
                 static_cast<unsigned long long>(kNarxFormatVersion)
           : j["format_version"].get<long long>() != kNarxFormatVersion))
    Fail(source, "format_version",
         "version " + j["format_version"].dump() + " is not supported (this roadprof reads " +
             std::to_string(kNarxFormatVersion) + ")");
  io::RequireJsonFormat(j, source, kNarxFormat, kNarxFormatVersion);
  NarxModel m;
  const json& fs = Field(j, "sample_rate_hz", source);
  if (!fs.is_number()) Fail(source, "sample_rate_hz", "expected a number");
  m.sample_rate_hz = fs.get<double>();
  m.input_channels = NamesFrom(j, "input_channels", source);
  m.output_channels = NamesFrom(j, "output_channels", source);
  m.input_delays = IntsFrom(j, "input_delays", source);
  m.feedback_delays = IntsFrom(j, "feedback_delays", source);
  const int nin = IntFrom(Field(j, "num_network_inputs", source), "num_network_inputs", source, 1,
                          kMaxNetworkInputs);
  const json& layers = Field(j, "layers", source);
  if (!layers.is_array() || layers.empty() || layers.size() > static_cast<size_t>(kMaxLayers))
    Fail(source, "layers", "expected an array of 1 to " + std::to_string(kMaxLayers) + " layers");
  std::vector<LayerSpec> specs;
  for (const auto& l : layers) {
    if (!l.is_object() || !l.contains("size") || !l.contains("activation") ||
        !l["activation"].is_string())
      Fail(source, "layers", "each layer needs an integer size >= 1 and an activation name");
    const int size = IntFrom(l["size"], "layers", source, 1, kMaxLayerSize);
    try {
      specs.push_back({size, ParseActivation(l["activation"].get<std::string>(), "layers")});
    } catch (const InputError& e) {
      Fail(source, "layers", e.bare_message());
    }
  }
  try {
    m.shape = MlpShape(nin, std::move(specs));
  } catch (const InputError& e) {
    Fail(source, "layers", e.bare_message());
  }
  if (j.value("weight_layout", std::string()) != "per layer [W b] column-major")
    Fail(source, "weight_layout", "expected \"per layer [W b] column-major\"");
  m.input_scaling = ScalingFrom(j, "input_scaling", source);
  m.output_scaling = ScalingFrom(j, "output_scaling", source);
  m.weights = VecFrom(j, "weights", source);
  if (j.contains("training")) m.training = j["training"];
  try {
    m.Validate();
  } catch (const InputError& e) {
    Fail(source, e.where().field, e.bare_message());
  }
  return m;
}

void SaveNarx(const std::string& path, const NarxModel& model) {
  model.Validate();
  io::WriteJsonFile(path, NarxToJson(model));
}

NarxModel LoadNarx(const std::string& path) { return NarxFromJson(io::ReadJsonFile(path), path); }

}  // namespace roadprof::nn
