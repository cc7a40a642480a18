#include "roadprof/study/definition.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/nn/delays.h"

namespace roadprof::study {
namespace {

bool IsIsoClass(const std::string& c) { return c.size() == 1 && c[0] >= 'A' && c[0] <= 'H'; }

RoadSpec MakeRoad(std::string name, std::string cls, std::uint64_t seed, std::string role,
                  double length_m) {
  RoadSpec r;
  r.name = std::move(name);
  r.amplitudes = road::Amplitudes::kFixed;  // the paper study stays reproducible
  r.iso_class = std::move(cls);
  r.seed = seed;
  r.role = std::move(role);
  r.length_m = length_m;
  return r;
}

}  // namespace

road::SynthesisOptions ToSynthesisOptions(const RoadSpec& spec) {
  road::SynthesisOptions so;
  so.gd_n0_m3 = spec.gd_n0_m3;
  so.road_class = spec.iso_class.empty() ? "C" : spec.iso_class;
  so.length_m = spec.length_m;
  so.spacing_m = spec.spacing_m;
  so.n_min_cpm = spec.band_min_cycle_per_m;
  so.n_max_cpm = spec.band_max_cycle_per_m;
  so.tracks = 2;
  so.seed = spec.seed;
  so.amplitudes = spec.amplitudes;
  return so;
}

const RoadSpec& StudyDefinition::Road(const std::string& road_name) const {
  for (const auto& r : roads)
    if (r.name == road_name) return r;
  throw InputError({"", 0, "road"}, "no road named '" + road_name + "' in the study");
}

void StudyDefinition::Validate() const {
  Require(!roads.empty(), "roads", "the study needs at least one road");
  // The name is shown in reports and CSV comments, never used as a path.
  Require(name.size() <= 200 && SanitizeForMessage(name) == name, "name",
          "must be at most 200 characters of printable UTF-8 text (no line breaks)");
  std::set<std::string> names;
  for (size_t i = 0; i < roads.size(); ++i) {
    const auto& r = roads[i];
    const std::string f = "roads[" + std::to_string(i) + "]";
    Require(!r.name.empty(), f + ".name", "must not be empty");
    // Road names become file names under --out (roads/NAME.csv).
    Require(io::IsSafeName(r.name), f + ".name",
            std::string(io::kSafeNameRule) + ", got " + QuoteForMessage(r.name));
    Require(names.insert(r.name).second, f + ".name", "duplicate road name '" + r.name + "'");
    Require(r.gd_n0_m3 > 0 || IsIsoClass(r.iso_class), f + ".class",
            "must be one of A..H (or give gd_n0_m3 > 0)");
    Require(std::isfinite(r.gd_n0_m3) && r.gd_n0_m3 >= 0, f + ".gd_n0_m3", "must be >= 0");
    for (const auto& [v, key] : {std::pair{r.length_m, ".length_m"},
                                 {r.spacing_m, ".spacing_m"},
                                 {r.band_min_cycle_per_m, ".band_min_cycle_per_m"},
                                 {r.band_max_cycle_per_m, ".band_max_cycle_per_m"}})
      Require(std::isfinite(v), f + key, "must be a finite number");
    Require(r.length_m > 10.0, f + ".length_m", "must be > 10 m");
    Require(r.spacing_m > 0 && r.spacing_m < r.length_m / 10, f + ".spacing_m",
            "must be > 0 and well below the length");
    Require(r.band_min_cycle_per_m > 0 && r.band_max_cycle_per_m > r.band_min_cycle_per_m,
            f + ".band", "needs 0 < band_min < band_max (cycle/m)");
    Require(r.role.empty() || r.role == "training" || r.role == "test", f + ".role",
            "must be \"training\" or \"test\" (or left out)");
    Require(r.band_max_cycle_per_m <= 0.5 / r.spacing_m, f + ".band_max_cycle_per_m",
            "must not exceed the Nyquist wavenumber 1/(2 spacing)");
    // Every limit of the synthesis (plausible Gd(n0), samples per track),
    // under the study file's key names.
    try {
      ToSynthesisOptions(r).Validate();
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
  Require(speed_m_per_s > 0 && speed_m_per_s < 100, "speed_m_per_s", "must be in (0, 100) m/s");
  Require(rate_hz > 0 && rate_hz <= 10000, "rate_hz", "must be in (0, 10000] Hz");
  Require(
      std::isfinite(noise_rms_m_per_s2) && noise_rms_m_per_s2 >= 0 && noise_rms_m_per_s2 <= 1000,
      "noise_rms_m_per_s2", "must be in [0, 1000] m/s^2 (1000 m/s^2 is 100 g)");
  Require(std::isfinite(skip_m) && skip_m >= 0, "skip_m", "must be a finite number >= 0");
  // The networks' settings; the delay lists are parsed now, so that a typo
  // is refused before any work. Returns the metres of history they need.
  auto check_network = [&](const NetworkSpec& net, const std::string& f) {
    Require(!net.hidden.empty(), f + ".hidden", "needs at least one hidden layer");
    for (int h : net.hidden) Require(h >= 1, f + ".hidden", "layer sizes must be >= 1");
    Require(net.algorithm == "lm" || net.algorithm == "bfgs" || net.algorithm == "scg",
            f + ".algorithm", "must be lm, bfgs or scg");
    Require(net.epochs >= 1, f + ".epochs", "must be >= 1");
    Require(net.max_fail >= 1, f + ".max_fail", "must be >= 1");
    Require(net.restarts >= 1, f + ".restarts", "must be >= 1");
    Require(net.closed_loop_epochs >= 0, f + ".closed_loop_epochs", "must be >= 0");
    Require(std::isfinite(net.closed_loop_window_s), f + ".closed_loop_window_s",
            "must be a number (<= 0: whole blocks)");
    const std::vector<int> din = nn::ParseDelays(net.input_delays, f + ".input_delays");
    const std::vector<int> dfb = nn::ParseDelays(net.feedback_delays, f + ".feedback_delays");
    for (int d : dfb) Require(d >= 1, f + ".feedback_delays", "feedback delays must be >= 1");
    return (std::max(din.back(), dfb.empty() ? 0 : dfb.back()) - std::min(0, din.front())) *
           speed_m_per_s / rate_hz;
  };
  double history_m = check_network(network, "network");
  if (paper_network_rows)
    history_m = std::max(history_m, check_network(paper_network, "paper_network"));
  // Each road must leave samples to train and score after the transient
  // (the run starts with the rear axle on the road: length - 2.3 m or so).
  for (size_t i = 0; i < roads.size(); ++i)
    Require(skip_m + history_m + 64 * speed_m_per_s / rate_hz + 5.0 < roads[i].length_m, "skip_m",
            "leaves too little of road '" + roads[i].name +
                "' to train on and score (skip_m, the delays and 64 samples must fit)");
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
    for (const auto& t : c.train_roads) {
      Require(names.count(t) == 1, f + ".train", "unknown road '" + t + "'");
      Require(t != c.test_road, f + ".test",
              "the test road '" + t + "' is also a training road: the score would not be honest");
    }
    Require(names.count(c.test_road) == 1, f + ".test", "unknown road '" + c.test_road + "'");
    // Table 1's roles, when given, are kept: a "test" road never trains.
    for (const auto& t : c.train_roads)
      Require(Road(t).role != "test", f + ".train",
              "road '" + t + "' has role \"test\" and must not be used for training");
  }
  for (const auto& a : compare_algorithms)
    Require(a == "lm" || a == "bfgs" || a == "scg", "compare.algorithms",
            "must be lm, bfgs or scg");
  Require(compare_combination == 0 || ids.count(compare_combination) == 1, "compare.combination",
          "must be 0 or the id of a combination");
  Require(sensitivity_vehicle_file.empty() || ids.count(sensitivity_combination) == 1,
          "sensitivity.combination", "must be the id of a combination");
  Require(std::isfinite(kalman_noise_rms_m_per_s2) && kalman_noise_rms_m_per_s2 > 0 &&
              kalman_noise_rms_m_per_s2 < 1e3,
          "kalman.noise_rms_m_per_s2", "must be in (0, 1000) m/s^2");
}

NetworkSpec PaperNetwork() {
  NetworkSpec n;
  n.input_delays = "0:2";
  n.feedback_delays = "1:2";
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
  s.roads = {MakeRoad("road1", "E", 101, "training", 1000.0),
             MakeRoad("road2", "F", 102, "training", 1000.0),
             MakeRoad("road3", "E", 103, "test", 1000.0),
             MakeRoad("road4", "F", 104, "test", 1000.0)};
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
  for (auto& r : s.roads) r.length_m = 250.0;
  s.skip_m = 10.0;
  s.network.epochs = 25;
  s.network.input_delays = "-8:2:8";
  s.combinations.resize(2);
  s.compare_algorithms = {"lm", "scg"};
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
  const std::vector<double> fallback(n->hidden.begin(), n->hidden.end());
  const auto hidden = net.NumberArray("hidden", fallback);
  n->hidden.clear();
  for (double h : hidden) {
    // (Compared before the cast: casting 1e300 to int is undefined.)
    if (!(h >= 1 && h <= 1e6) || h != std::floor(h))
      net.Fail("hidden", "layer sizes must be integers in [1, 1000000]");
    n->hidden.push_back(static_cast<int>(h));
  }
  n->input_delays = net.String("input_delays", n->input_delays);
  n->feedback_delays = net.String("feedback_delays", n->feedback_delays);
  n->algorithm = net.String("algorithm", n->algorithm);
  n->epochs = net.Int("epochs", n->epochs, 1);
  n->max_fail = net.Int("max_fail", n->max_fail, 1);
  n->restarts = net.Int("restarts", n->restarts, 1);
  n->seed = net.Seed("seed", n->seed);
  n->closed_loop_epochs = net.Int("closed_loop_epochs", n->closed_loop_epochs, 0);
  n->closed_loop_window_s = net.Number("closed_loop_window_s", n->closed_loop_window_s);
  net.RejectUnknown();
}

StudyDefinition ReadStudyToml(const std::string& path) {
  const toml::table table = io::ParseTomlFile(path);
  io::TomlSection top(table, path);
  StudyDefinition s;
  s.roads.clear();
  s.combinations.clear();
  s.name = top.String("name", "study");
  s.vehicle_file = top.String("vehicle_file", "");
  s.speed_m_per_s = top.Number("speed_m_per_s", s.speed_m_per_s);
  s.rate_hz = top.Number("rate_hz", s.rate_hz);
  s.noise_rms_m_per_s2 = top.Number("noise_rms_m_per_s2", s.noise_rms_m_per_s2);
  s.noise_seed = top.Seed("noise_seed", s.noise_seed);
  s.skip_m = top.Number("skip_m", s.skip_m);
  for (auto& rs : top.TableArray("roads")) {
    RoadSpec r;
    r.name = rs.String("name");
    r.iso_class = rs.String("class", "");
    r.gd_n0_m3 = rs.Number("gd_n0_m3", 0.0);
    r.length_m = rs.Number("length_m", r.length_m);
    r.spacing_m = rs.Number("spacing_m", r.spacing_m);
    r.band_min_cycle_per_m = rs.Number("band_min_cycle_per_m", r.band_min_cycle_per_m);
    r.band_max_cycle_per_m = rs.Number("band_max_cycle_per_m", r.band_max_cycle_per_m);
    r.seed = rs.Seed("seed", 1);
    r.role = rs.String("role", "");
    // New study files get random amplitudes unless they say otherwise.
    try {
      r.amplitudes = road::ParseAmplitudes(rs.String("amplitudes", "random"), "amplitudes");
    } catch (const InputError& e) {
      rs.Fail("amplitudes", e.bare_message());
    }
    rs.RejectUnknown();
    s.roads.push_back(r);
  }
  if (auto net = top.Table("network")) ReadNetwork(*net, &s.network);
  if (auto net = top.Table("paper_network")) {
    s.paper_network_rows = net->Bool("enabled", s.paper_network_rows);
    ReadNetwork(*net, &s.paper_network);
  }
  if (auto sens = top.Table("sensitivity")) {
    s.sensitivity_vehicle_file = sens->String("vehicle_file", "");
    s.sensitivity_combination =
        static_cast<int>(sens->Integer("combination", s.sensitivity_combination));
    sens->RejectUnknown();
  }
  if (auto k = top.Table("kalman")) {
    s.kalman_rows = k->Bool("enabled", s.kalman_rows);
    s.kalman_noise_rms_m_per_s2 = k->Number("noise_rms_m_per_s2", s.kalman_noise_rms_m_per_s2);
    k->RejectUnknown();
  }
  for (auto& cs : top.TableArray("combinations")) {
    Combination c;
    c.id = cs.Int("id", static_cast<int>(s.combinations.size() + 1), 1);
    c.train_roads = cs.StringArray("train", {});
    c.test_road = cs.String("test");
    c.paper_time_correlation = cs.Number("paper_time_correlation", -1);
    c.paper_psd_correlation = cs.Number("paper_psd_correlation", -1);
    cs.RejectUnknown();
    s.combinations.push_back(c);
  }
  if (auto cmp = top.Table("compare")) {
    s.compare_algorithms = cmp->StringArray("algorithms", s.compare_algorithms);
    s.compare_combination = cmp->Int("combination", s.compare_combination, 0);
    s.compare_paper_network = cmp->Bool("paper_network", s.compare_paper_network);
    cmp->RejectUnknown();
  }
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
// Shortest text that reads back to the same double (0.05, not 0.05000000000000000277).
struct Shortest {
  double v;
};
std::ostream& operator<<(std::ostream& o, Shortest x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x.v);
  return o.write(buf, r.ptr - buf);
}
}  // namespace

std::string StudyToToml(const StudyDefinition& s) {
  std::ostringstream o;
  // A TOML basic string: quotes, backslashes and control characters escaped.
  auto str = [](const std::string& v) {
    std::string q = "\"";
    for (const char c : v) {
      if (c == '"' || c == '\\') {
        q += '\\';
        q += c;
      } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
        q += buf;
      } else {
        q += c;
      }
    }
    return q + "\"";
  };
  o << "# roadprof study definition\n";
  o << "name = " << str(s.name) << "\n";
  if (!s.vehicle_file.empty()) o << "vehicle_file = " << str(s.vehicle_file) << "\n";
  o << "speed_m_per_s = " << Shortest{s.speed_m_per_s} << "\n";
  o << "rate_hz = " << Shortest{s.rate_hz} << "\n";
  o << "noise_rms_m_per_s2 = " << Shortest{s.noise_rms_m_per_s2} << "\n";
  o << "noise_seed = " << s.noise_seed << "\n";
  o << "skip_m = " << Shortest{s.skip_m} << "\n\n";
  for (const auto& r : s.roads) {
    o << "[[roads]]\nname = " << str(r.name) << "\n";
    if (!r.iso_class.empty()) o << "class = " << str(r.iso_class) << "\n";
    if (r.gd_n0_m3 > 0) o << "gd_n0_m3 = " << Shortest{r.gd_n0_m3} << "\n";
    o << "length_m = " << Shortest{r.length_m} << "\nspacing_m = " << Shortest{r.spacing_m}
      << "\nband_min_cycle_per_m = " << Shortest{r.band_min_cycle_per_m}
      << "\nband_max_cycle_per_m = " << Shortest{r.band_max_cycle_per_m} << "\nseed = " << r.seed
      << "\namplitudes = " << str(road::AmplitudesName(r.amplitudes)) << "\n";
    if (!r.role.empty()) o << "role = " << str(r.role) << "\n";
    o << "\n";
  }
  auto network = [&](const std::string& table, const NetworkSpec& n, const std::string& extra) {
    o << "[" << table << "]\n" << extra << "hidden = [";
    for (size_t i = 0; i < n.hidden.size(); ++i) o << (i ? ", " : "") << n.hidden[i];
    o << "]\ninput_delays = " << str(n.input_delays)
      << "\nfeedback_delays = " << str(n.feedback_delays) << "\nalgorithm = " << str(n.algorithm)
      << "\nepochs = " << n.epochs << "\nmax_fail = " << n.max_fail << "\nrestarts = " << n.restarts
      << "\nseed = " << n.seed << "\nclosed_loop_epochs = " << n.closed_loop_epochs
      << "\nclosed_loop_window_s = " << Shortest{n.closed_loop_window_s} << "\n\n";
  };
  network("network", s.network, "");
  network("paper_network", s.paper_network,
          std::string("enabled = ") + (s.paper_network_rows ? "true" : "false") + "\n");
  o << "[kalman]\nenabled = " << (s.kalman_rows ? "true" : "false")
    << "\nnoise_rms_m_per_s2 = " << Shortest{s.kalman_noise_rms_m_per_s2} << "\n\n";
  for (const auto& c : s.combinations) {
    o << "[[combinations]]\nid = " << c.id << "\ntrain = [";
    for (size_t i = 0; i < c.train_roads.size(); ++i) o << (i ? ", " : "") << str(c.train_roads[i]);
    o << "]\ntest = " << str(c.test_road) << "\n";
    if (c.paper_time_correlation >= 0)
      o << "paper_time_correlation = " << Shortest{c.paper_time_correlation} << "\n";
    if (c.paper_psd_correlation >= 0)
      o << "paper_psd_correlation = " << Shortest{c.paper_psd_correlation} << "\n";
    o << "\n";
  }
  o << "[compare]\nalgorithms = [";
  for (size_t i = 0; i < s.compare_algorithms.size(); ++i)
    o << (i ? ", " : "") << str(s.compare_algorithms[i]);
  o << "]\ncombination = " << s.compare_combination
    << "\npaper_network = " << (s.compare_paper_network ? "true" : "false") << "\n";
  if (!s.sensitivity_vehicle_file.empty())
    o << "\n[sensitivity]\nvehicle_file = " << str(s.sensitivity_vehicle_file)
      << "\ncombination = " << s.sensitivity_combination << "\n";
  return o.str();
}

}  // namespace roadprof::study
