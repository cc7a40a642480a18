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
// the study file's key names (SynthesisOptions::Validate names its fields
// by `roadprof road`'s flags).
void ValidateSynthesis(const road::SynthesisOptions& so, const std::string& f) {
  try {
    so.Validate();
  } catch (const InputError& e) {
    const std::string& k = e.where().field;
    const std::string key = k == "gd_n0"     ? "gd_n0_m3"
                            : k == "length"  ? "length_m"
                            : k == "spacing" ? "spacing_m"
                            : k == "band"    ? "band_max_cycle_per_m"
                                             : k;
    throw InputError({"", 0, f + "." + key}, e.bare_message());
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
  Require(speed_m_per_s > 0 && speed_m_per_s < 100, "speed_m_per_s", "must be in (0, 100) m/s");
  Require(rate_hz > 0 && rate_hz <= 10000, "rate_hz", "must be in (0, 10000] Hz");
  Require(
      std::isfinite(noise_rms_m_per_s2) && noise_rms_m_per_s2 >= 0 && noise_rms_m_per_s2 <= 1000,
      "noise_rms_m_per_s2", "must be in [0, 1000] m/s^2 (1000 m/s^2 is 100 g)");
  Require(std::isfinite(skip_m) && skip_m >= 0, "skip_m", "must be a finite number >= 0");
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
  Require(std::isfinite(kalman_noise_rms_m_per_s2) && kalman_noise_rms_m_per_s2 > 0 &&
              kalman_noise_rms_m_per_s2 < 1e3,
          "kalman.noise_rms_m_per_s2", "must be in (0, 1000) m/s^2");
}

void StudyDefinition::Validate() const {
  ValidateRoads();
  ValidateRun();
  ValidateNetworks();
  ValidateCombinations();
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
  // The other reading of the jeep's rear spring and dampers (issue 8.7),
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

void ReadTop(io::TomlSection& top, StudyDefinition* s) {
  s->name = top.String("name", "study");
  s->vehicle_file = top.String("vehicle_file", "");
  s->speed_m_per_s = top.Number("speed_m_per_s", s->speed_m_per_s);
  s->rate_hz = top.Number("rate_hz", s->rate_hz);
  s->noise_rms_m_per_s2 = top.Number("noise_rms_m_per_s2", s->noise_rms_m_per_s2);
  s->noise_seed = top.Seed("noise_seed", s->noise_seed);
  s->skip_m = top.Number("skip_m", s->skip_m);
}

void ReadRoads(io::TomlSection& top, StudyDefinition* s) {
  s->roads.clear();
  for (auto& rs : top.TableArray("roads")) {
    RoadSpec r;
    io::ReadTomlFields(rs, &r);
    rs.RejectUnknown();
    s->roads.push_back(r);
  }
}

void ReadCombinations(io::TomlSection& top, StudyDefinition* s) {
  s->combinations.clear();
  for (auto& cs : top.TableArray("combinations")) {
    Combination c;
    c.id = cs.Int("id", static_cast<int>(s->combinations.size() + 1), 1);
    c.train_roads = cs.StringArray("train", {});
    c.test_road = cs.String("test");
    c.paper_time_correlation = cs.Number("paper_time_correlation", -1);
    c.paper_psd_correlation = cs.Number("paper_psd_correlation", -1);
    cs.RejectUnknown();
    s->combinations.push_back(c);
  }
}

void ReadCompare(io::TomlSection& cmp, StudyDefinition* s) {
  std::vector<std::string> names;
  for (train::Trainer t : s->compare_algorithms) names.push_back(train::TrainerName(t));
  s->compare_algorithms.clear();
  for (const std::string& a : cmp.StringArray("algorithms", names)) {
    try {
      s->compare_algorithms.push_back(train::ParseTrainer(a, "algorithms"));
    } catch (const InputError& e) {
      cmp.Fail("algorithms", e.bare_message());
    }
  }
  s->compare_combination = cmp.Int("combination", s->compare_combination, 0);
  s->compare_paper_network = cmp.Bool("paper_network", s->compare_paper_network);
  cmp.RejectUnknown();
}

// The optional tables other than the network's: [sensitivity], [kalman], [compare].
void ReadOptionalTables(io::TomlSection& top, StudyDefinition* s) {
  if (auto sens = top.Table("sensitivity")) {
    s->sensitivity_vehicle_file = sens->String("vehicle_file", "");
    s->sensitivity_combination =
        static_cast<int>(sens->Integer("combination", s->sensitivity_combination));
    sens->RejectUnknown();
  }
  if (auto k = top.Table("kalman")) {
    s->kalman_rows = k->Bool("enabled", s->kalman_rows);
    s->kalman_noise_rms_m_per_s2 = k->Number("noise_rms_m_per_s2", s->kalman_noise_rms_m_per_s2);
    k->RejectUnknown();
  }
  if (auto cmp = top.Table("compare")) ReadCompare(*cmp, s);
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
  ReadTop(top, &s);
  ReadRoads(top, &s);
  if (auto net = top.Table("network")) ReadNetwork(*net, &s.network);
  if (auto net = top.Table("paper_network")) {
    s.paper_network_rows = net->Bool("enabled", s.paper_network_rows);
    ReadNetwork(*net, &s.paper_network);
  }
  ReadOptionalTables(top, &s);
  ReadCombinations(top, &s);
  top.RejectUnknown();
  try {
    s.Validate();
  } catch (const InputError& e) {
    // Re-raise with the file name and the line of the field's key.
    throw InputError({path, LineOf(table, e.where().field), e.where().field}, e.bare_message());
  }
  return s;
}

namespace {

using io::ShortestNumber;
using io::TomlQuote;

const char* Bool(bool b) { return b ? "true" : "false"; }

void WriteTop(const StudyDefinition& s, std::ostringstream& o) {
  o << "# roadprof study definition\n";
  o << "name = " << TomlQuote(s.name) << "\n";
  if (!s.vehicle_file.empty()) o << "vehicle_file = " << TomlQuote(s.vehicle_file) << "\n";
  o << "speed_m_per_s = " << ShortestNumber(s.speed_m_per_s) << "\n";
  o << "rate_hz = " << ShortestNumber(s.rate_hz) << "\n";
  o << "noise_rms_m_per_s2 = " << ShortestNumber(s.noise_rms_m_per_s2) << "\n";
  o << "noise_seed = " << s.noise_seed << "\n";
  o << "skip_m = " << ShortestNumber(s.skip_m) << "\n\n";
}

void WriteCombinations(const StudyDefinition& s, std::ostringstream& o) {
  for (const auto& c : s.combinations) {
    o << "[[combinations]]\nid = " << c.id << "\ntrain = [";
    for (size_t i = 0; i < c.train_roads.size(); ++i)
      o << (i ? ", " : "") << TomlQuote(c.train_roads[i]);
    o << "]\ntest = " << TomlQuote(c.test_road) << "\n";
    if (c.paper_time_correlation >= 0)
      o << "paper_time_correlation = " << ShortestNumber(c.paper_time_correlation) << "\n";
    if (c.paper_psd_correlation >= 0)
      o << "paper_psd_correlation = " << ShortestNumber(c.paper_psd_correlation) << "\n";
    o << "\n";
  }
}

void WriteCompareAndSensitivity(const StudyDefinition& s, std::ostringstream& o) {
  o << "[compare]\nalgorithms = [";
  for (size_t i = 0; i < s.compare_algorithms.size(); ++i)
    o << (i ? ", " : "") << TomlQuote(train::TrainerName(s.compare_algorithms[i]));
  o << "]\ncombination = " << s.compare_combination
    << "\npaper_network = " << Bool(s.compare_paper_network) << "\n";
  if (!s.sensitivity_vehicle_file.empty())
    o << "\n[sensitivity]\nvehicle_file = " << TomlQuote(s.sensitivity_vehicle_file)
      << "\ncombination = " << s.sensitivity_combination << "\n";
}

}  // namespace

std::string StudyToToml(const StudyDefinition& s) {
  std::ostringstream o;
  WriteTop(s, o);
  for (const auto& r : s.roads) o << "[[roads]]\n" << io::WriteTomlFields(r) << "\n";
  o << "[network]\n" << io::WriteTomlFields(s.network) << "\n";
  o << "[paper_network]\nenabled = " << Bool(s.paper_network_rows) << "\n"
    << io::WriteTomlFields(s.paper_network) << "\n";
  o << "[kalman]\nenabled = " << Bool(s.kalman_rows)
    << "\nnoise_rms_m_per_s2 = " << ShortestNumber(s.kalman_noise_rms_m_per_s2) << "\n\n";
  WriteCombinations(s, o);
  WriteCompareAndSensitivity(s, o);
  return o.str();
}

}  // namespace roadprof::study
