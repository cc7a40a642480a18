#include "roadprof/study/definition.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/fields.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/nn/delays.h"

namespace roadprof::study {
namespace {

bool IsIsoClass(char c) { return c >= 'A' && c <= 'H'; }

RoadSpec MakeRoad(std::string name, char cls, std::uint64_t seed, std::string role,
                  double length_m) {
  RoadSpec r;
  r.name = std::move(name);
  r.synthesis.amplitudes = road::Amplitudes::kFixed;  // the paper study stays reproducible
  r.synthesis.road_class = cls;
  r.synthesis.seed = seed;
  r.role = std::move(role);
  r.synthesis.length_m = length_m;
  return r;
}

// Every limit of the synthesis (plausible Gd(n0), samples per track), under
// the road's key: the synthesis names its fields by the keys study files use.
void ValidateSynthesis(const road::SynthesisOptions& so, const std::string& f) {
  try {
    so.Validate();
  } catch (const InputError& e) {
    throw InputError({"", 0, f + "." + e.where().field}, e.bare_message());
  }
}

void ValidateRoad(const RoadSpec& r, const std::string& f) {
  const road::SynthesisOptions& so = r.synthesis;
  Require(!r.name.empty(), f + ".name", "must not be empty");
  // Road names become file names under --out (roads/NAME.csv).
  Require(io::IsSafeName(r.name), f + ".name",
          std::string(io::kSafeNameRule) + ", got " + QuoteForMessage(r.name));
  Require(so.gd_n0_m3 > 0 || IsIsoClass(so.road_class), f + ".class",
          "must be one of A..H (or give gd_n0_m3 > 0)");
  Require(std::isfinite(so.gd_n0_m3) && so.gd_n0_m3 >= 0, f + ".gd_n0_m3", "must be >= 0");
  for (const auto& [v, key] : {std::pair{so.length_m, ".length_m"},
                               {so.spacing_m, ".spacing_m"},
                               {so.n_min_cpm, ".band_min_cycle_per_m"},
                               {so.n_max_cpm, ".band_max_cycle_per_m"}})
    Require(std::isfinite(v), f + key, "must be a finite number");
  Require(so.length_m > 10.0, f + ".length_m", "must be > 10 m");
  Require(so.spacing_m > 0 && so.spacing_m < so.length_m / 10, f + ".spacing_m",
          "must be > 0 and well below the length");
  Require(so.n_min_cpm > 0 && so.n_max_cpm > so.n_min_cpm, f + ".band",
          "needs 0 < band_min < band_max (cycle/m)");
  Require(r.role.empty() || r.role == "training" || r.role == "test", f + ".role",
          "must be \"training\" or \"test\" (or left out)");
  Require(so.n_max_cpm <= 0.5 / so.spacing_m, f + ".band_max_cycle_per_m",
          "must not exceed the Nyquist wavenumber 1/(2 spacing)");
  Require(so.tracks == 2, f + ".tracks", "a study road has two tracks");
  ValidateSynthesis(so, f);
}

// The network's settings under the study's key ("network.epochs"); returns
// the metres of history its delays need.
double ValidateNetwork(const NetworkSpec& net, const std::string& f, double speed_m_per_s,
                       double rate_hz) {
  try {
    net.Validate();
  } catch (const InputError& e) {
    throw InputError({"", 0, f + "." + e.where().field}, e.bare_message());
  }
  const std::vector<int>& din = net.input_delays;
  const std::vector<int>& dfb = net.feedback_delays;
  const int last = std::max(*std::max_element(din.begin(), din.end()),
                            dfb.empty() ? 0 : *std::max_element(dfb.begin(), dfb.end()));
  const int first = std::min(0, *std::min_element(din.begin(), din.end()));
  return (last - first) * speed_m_per_s / rate_hz;
}

// A test road that would be one of its combination's training roads again.
// Synthesis draws the phase of each cosine from the seed, bin after bin over
// the band at 1/length spacing: the same seed, length and band give the same
// phases, hence the same profile up to the amplitude of each cosine (the
// class and the amplitudes scale them, the spacing only samples them, and a
// correlation ignores scale). Such a "test" road would score the network on
// what it trained on; refused, as the field study refuses overlapping seeds.
void RequireUnseenTestRoads(const StudyDefinition& s) {
  auto index = [&](const std::string& name) {
    size_t i = 0;
    while (i < s.roads.size() && s.roads[i].name != name) ++i;
    return std::to_string(i);
  };
  for (const Combination& c : s.combinations)
    for (const std::string& name : c.train_roads) {
      const road::SynthesisOptions& test = s.Road(c.test_road).synthesis;
      const road::SynthesisOptions& train = s.Road(name).synthesis;
      if (test.seed != train.seed || test.length_m != train.length_m ||
          test.n_min_cpm != train.n_min_cpm || test.n_max_cpm != train.n_max_cpm)
        continue;
      const std::string t = "roads[" + index(c.test_road) + "]", r = "roads[" + index(name) + "]";
      throw InputError({"", 0, t + ".seed"},
                       "the test road '" + c.test_road + "' of combination " +
                           std::to_string(c.id) + " is its training road '" + name +
                           "' again: " + t + " and " + r +
                           " have the same seed, length_m, band_min_cycle_per_m and "
                           "band_max_cycle_per_m, so the same cosine phases (class and "
                           "amplitudes only scale them): the network would be scored on a road "
                           "it trained on; give the test road another seed");
    }
}

}  // namespace

road::SynthesisOptions StudyRoadSynthesis() {
  road::SynthesisOptions so;
  so.road_class = '\0';  // not given
  so.n_min_cpm = 0.1;
  so.n_max_cpm = 1.0;
  so.tracks = 2;
  return so;
}

const RoadSpec& StudyDefinition::Road(const std::string& road_name) const {
  for (const auto& r : roads)
    if (r.name == road_name) return r;
  throw InputError({"", 0, "road"}, "no road named '" + road_name + "' in the study");
}

void StudyDefinition::ValidateRoads() const {
  Require(!roads.empty(), "roads", "the study needs at least one road");
  std::set<std::string> names;
  for (size_t i = 0; i < roads.size(); ++i) {
    const std::string f = "roads[" + std::to_string(i) + "]";
    ValidateRoad(roads[i], f);
    Require(names.insert(roads[i].name).second, f + ".name",
            "duplicate road name '" + roads[i].name + "'");
  }
}

void StudyDefinition::ValidateRun() const {
  // The name is shown in reports and CSV comments, never used as a path.
  Require(name.size() <= 200 && SanitizeForMessage(name) == name, "name",
          "must be at most 200 characters of printable UTF-8 text (no line breaks)");
  RequireIn(speed_m_per_s, kSpeedRange, "speed_m_per_s");
  RequireIn(rate_hz, kSampleRateRange, "rate_hz");
  RequireIn(noise_rms_m_per_s2, kNoiseRmsRange, "noise_rms_m_per_s2");
  RequireIn(skip_m, kRoadLengthRangeWithZero, "skip_m");
}

void StudyDefinition::ValidateNetworks() const {
  double history_m = ValidateNetwork(network, "network", speed_m_per_s, rate_hz);
  if (paper_network_rows)
    history_m = std::max(history_m,
                         ValidateNetwork(paper_network, "paper_network", speed_m_per_s, rate_hz));
  // Each road must leave samples to train and score after the transient
  // (the run starts with the rear axle on the road: length - 2.3 m or so).
  for (const auto& r : roads)
    Require(skip_m + history_m + 64 * speed_m_per_s / rate_hz + 5.0 < r.synthesis.length_m,
            "skip_m",
            "leaves too little of road '" + r.name +
                "' to train on and score (skip_m, the delays and 64 samples must fit)");
}

void StudyDefinition::ValidateCombinations() const {
  Require(!combinations.empty(), "combinations", "the study needs at least one combination");
  std::set<int> ids;
  for (size_t i = 0; i < combinations.size(); ++i) {
    const auto& c = combinations[i];
    const std::string f = "combinations[" + std::to_string(i) + "]";
    Require(c.id >= 1 && ids.insert(c.id).second, f + ".id", "must be a unique integer >= 1");
    for (const auto& [v, key] : {std::pair{c.paper_time_correlation, ".paper_time_correlation"},
                                 {c.paper_psd_correlation, ".paper_psd_correlation"}})
      Require(std::isfinite(v) && v >= -1 && v <= 1, f + key,
              "must be a correlation in [-1, 1] (-1: none)");
    Require(!c.train_roads.empty(), f + ".train", "needs at least one training road");
    const auto known = [&](const std::string& n) {
      return std::any_of(roads.begin(), roads.end(),
                         [&](const RoadSpec& r) { return r.name == n; });
    };
    for (const auto& t : c.train_roads) {
      Require(known(t), f + ".train", "unknown road '" + t + "'");
      Require(t != c.test_road, f + ".test",
              "the test road '" + t + "' is also a training road: the score would not be honest");
    }
    Require(known(c.test_road), f + ".test", "unknown road '" + c.test_road + "'");
    // Table 1's roles, when given, are kept: a "test" road never trains.
    for (const auto& t : c.train_roads)
      Require(Road(t).role != "test", f + ".train",
              "road '" + t + "' has role \"test\" and must not be used for training");
  }
}

void StudyDefinition::ValidateComparisons() const {
  const auto is_id = [&](int id) {
    return std::any_of(combinations.begin(), combinations.end(),
                       [&](const Combination& c) { return c.id == id; });
  };
  Require(compare_combination == 0 || is_id(compare_combination), "compare.combination",
          "must be 0 or the id of a combination");
  Require(sensitivity_vehicle_file.empty() || is_id(sensitivity_combination),
          "sensitivity.combination", "must be the id of a combination");
  RequireIn(kalman_noise_rms_m_per_s2, kNoiseRmsRange, "kalman.noise_rms_m_per_s2");
  Require(kalman_noise_rms_m_per_s2 > 0, "kalman.noise_rms_m_per_s2",
          "must be > 0 m/s^2 (a floor > 0 stands for model error)");
}

void StudyDefinition::Validate() const {
  ValidateRoads();
  ValidateRun();
  ValidateNetworks();
  ValidateCombinations();
  RequireUnseenTestRoads(*this);
  ValidateComparisons();
}

NetworkSpec PaperNetwork() {
  NetworkSpec n;
  n.input_delays = {0, 1, 2};
  n.feedback_delays = {1, 2};
  // Measured (README): 50 closed-loop epochs lift combination 1 from r = 0.34
  // (open loop only) to about 0.8; three restarts guard against a poor start.
  n.restarts = 3;
  n.closed_loop_epochs = 50;
  return n;
}

StudyDefinition PaperStudy() {
  StudyDefinition s;
  s.name = "paper";
  // Table 1. Distinct seeds; the test roads are never seen in training.
  s.roads = {MakeRoad("road1", 'E', 101, "training", 1000.0),
             MakeRoad("road2", 'F', 102, "training", 1000.0),
             MakeRoad("road3", 'E', 103, "test", 1000.0),
             MakeRoad("road4", 'F', 104, "test", 1000.0)};
  // Table 2 with Table 3's values.
  s.combinations = {{1, {"road1"}, "road3", 0.95, 0.96},
                    {2, {"road2"}, "road4", 0.81, 0.99},
                    {3, {"road2"}, "road3", 0.80, 0.98},
                    {4, {"road1", "road2"}, "road4", 0.82, 0.99},
                    {5, {"road1", "road2"}, "road3", 0.81, 0.98}};
  // The other reading of the jeep's rear spring and dampers,
  // relative to the working folder: found when run from the repository.
  s.sensitivity_vehicle_file = "data/vehicles/jeep_other_reading.toml";
  return s;
}

StudyDefinition QuickStudy() {
  StudyDefinition s = PaperStudy();
  s.name = "quick";
  for (auto& r : s.roads) r.synthesis.length_m = 250.0;
  s.skip_m = 10.0;
  s.network.epochs = 25;
  s.network.input_delays = nn::ParseDelays("-8:2:8", "input_delays");
  s.combinations.resize(2);
  s.compare_algorithms = {train::Trainer::kLm, train::Trainer::kScg};
  s.paper_network.epochs = 25;
  s.paper_network.restarts = 1;
  s.paper_network.closed_loop_epochs = 5;
  s.sensitivity_vehicle_file.clear();
  return s;
}

namespace {
// The source line of a dotted field such as "roads[1].class" in the TOML
// table (0 if it is not there, e.g. a default that was never written): the
// line of the deepest part of the path that exists.
int LineOf(const toml::table& table, const std::string& field) {
  const toml::node* node = &table;
  int line = 0;
  size_t pos = 0;
  while (node != nullptr && pos < field.size()) {
    size_t end = field.find('.', pos);
    if (end == std::string::npos) end = field.size();
    std::string part = field.substr(pos, end - pos);
    int index = -1;
    if (const size_t b = part.find('['); b != std::string::npos) {
      index = std::atoi(part.c_str() + b + 1);
      part = part.substr(0, b);
    }
    const toml::table* t = node->as_table();
    node = t != nullptr ? t->get(part) : nullptr;
    if (node != nullptr && index >= 0) {
      const toml::array* a = node->as_array();
      node = a != nullptr && index < static_cast<int>(a->size())
                 ? a->get(static_cast<size_t>(index))
                 : nullptr;
    }
    if (node != nullptr) line = static_cast<int>(node->source().begin.line);
    pos = end + 1;
  }
  return line;
}

}  // namespace

void ReadNetwork(io::TomlSection& net, NetworkSpec* n) {
  io::ReadTomlFields(net, n);
  net.RejectUnknown();
}

StudyDefinition ReadStudyToml(const std::string& path) {
  const toml::table table = io::ParseTomlFile(path);
  io::TomlSection top(table, path);
  // kind = "field" makes a field study (IsFieldStudyFile); any other kind is
  // a mistyped kind, not an unknown key.
  if (top.Has("kind"))
    top.Fail("kind",
             "must be \"field\" (a field study; lower case) or left out (a paper-style "
             "study), got " +
                 QuoteForMessage(top.String("kind")));
  StudyDefinition s;
  s.name = "study";  // a file's study without a name
  io::ReadTomlFields(top, &s);
  top.RejectUnknown();
  // A combination's id left out is its place in the file.
  for (size_t i = 0; i < s.combinations.size(); ++i)
    if (s.combinations[i].id == 0) s.combinations[i].id = static_cast<int>(i + 1);
  try {
    s.Validate();
  } catch (const InputError& e) {
    // Re-raise with the file name and the line of the field's key.
    throw InputError({path, LineOf(table, e.where().field), e.where().field}, e.bare_message());
  }
  return s;
}

std::string StudyToToml(const StudyDefinition& s) {
  return "# roadprof study definition\n" + io::WriteTomlFields(s);
}

nn::NarxOptions ToNarxOptions(const NetworkSpec& net, double skip_s) {
  nn::NarxOptions o = net;
  o.skip_s = skip_s;
  o.Validate();
  return o;
}

}  // namespace roadprof::study
