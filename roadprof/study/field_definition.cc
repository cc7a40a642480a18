// The field study's definition: defaults, validation, TOML in and out.
#include "roadprof/study/field_definition.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/fields.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/nn/delays.h"

namespace roadprof::study {

NetworkSpec FieldNetwork() {
  NetworkSpec n;
  n.hidden = {8};
  n.input_delays = {-10, -5, 0, 5, 10};
  n.feedback_delays = {};
  n.epochs = 300;
  n.restarts = 1;
  n.seed = 1;
  return n;
}

namespace {

void RequireClasses(const std::vector<std::string>& classes, const std::string& field) {
  if (classes.empty()) throw InputError({"", 0, field}, "needs at least one ISO class");
  for (const auto& c : classes) road::IsoClassOf(c, field);
}

void RequireSpeed(double v, const std::string& field) {
  if (!(v >= 1 && v <= 60)) throw InputError({"", 0, field}, "speeds must be in 1..60 m/s");
}

}  // namespace

void FieldStudyDefinition::Validate() const {
  if (!io::IsSafeName(name)) throw InputError({"", 0, "name"}, "not a safe file name");
  if (!(rate_hz >= 50 && rate_hz <= 5000))
    throw InputError({"", 0, "rate_hz"}, "must be in 50..5000 Hz");
  band.Validate();
  const CorpusSpec& c = corpus;
  RequireClasses(c.classes, "corpus.classes");
  RequireSpeed(c.speed_min_m_per_s, "corpus.speed_min_m_per_s");
  RequireSpeed(c.speed_max_m_per_s, "corpus.speed_max_m_per_s");
  if (c.speed_max_m_per_s < c.speed_min_m_per_s)
    throw InputError({"", 0, "corpus.speed_max_m_per_s"}, "below speed_min_m_per_s");
  if (c.noise_rms_m_per_s2.empty())
    throw InputError({"", 0, "corpus.noise_rms_m_per_s2"}, "needs at least one level (0: none)");
  for (double n : c.noise_rms_m_per_s2)
    if (!(n >= 0 && n <= 100))
      throw InputError({"", 0, "corpus.noise_rms_m_per_s2"}, "0..100 m/s^2");
  if (c.runs < 2 || c.runs > 10000) throw InputError({"", 0, "corpus.runs"}, "must be in 2..10000");
  if (c.varying_every < 0) throw InputError({"", 0, "corpus.varying_every"}, "must be >= 0");
  const double min_len = 2 * skip_m + 100;
  if (!(c.length_m >= min_len && c.length_m <= 1e5))
    throw InputError({"", 0, "corpus.length_m"},
                     "must be in " + FormatNumber(min_len) + "..1e5 m (2 skip_m + 100 m)");
  if (!(test.length_m >= min_len && test.length_m <= 1e5))
    throw InputError({"", 0, "test.length_m"}, "must be in " + FormatNumber(min_len) + "..1e5 m");
  RequireClasses(test.classes, "test.classes");
  for (double v : test.speeds_m_per_s) RequireSpeed(v, "test.speeds_m_per_s");
  for (const auto& p : test.speed_profiles) {
    if (p.size() < 2) throw InputError({"", 0, "test.speed_profiles"}, "a profile needs 2+ knots");
    for (double v : p) RequireSpeed(v, "test.speed_profiles");
  }
  for (double n : test.noise_rows_m_per_s2)
    if (!(n >= 0 && n <= 100))
      throw InputError({"", 0, "test.noise_rows_m_per_s2"}, "0..100 m/s^2");
  for (double f : test.payload_fractions)
    if (!(f > -0.5 && f <= 1)) throw InputError({"", 0, "test.payload_fractions"}, "in (-0.5, 1]");
  for (const auto& m : test.measured) {
    RequireSpeed(m.speed_m_per_s, "test.measured.speed_m_per_s");
    if (!(m.right_shift_m >= 0)) throw InputError({"", 0, "test.measured.right_shift_m"}, ">= 0");
  }
  // Training and test roads never the same: disjoint seed ranges.
  const std::uint64_t rows = 64 + test.classes.size() * (test.speeds_m_per_s.size() + 1) +
                             test.speed_profiles.size() * test.classes.size() +
                             test.noise_rows_m_per_s2.size() + test.payload_fractions.size() + 2;
  const bool disjoint = corpus.seed + static_cast<std::uint64_t>(corpus.runs) <= test.seed ||
                        test.seed + rows <= corpus.seed;
  if (!disjoint)
    throw InputError({"", 0, "test.seed"}, "test road seeds overlap the corpus seeds " +
                                               std::to_string(corpus.seed) + ".." +
                                               std::to_string(corpus.seed + corpus.runs - 1));
  if (!(skip_m >= 0 && iri_segment_m >= 10))
    throw InputError({"", 0, "iri_segment_m"}, "skip_m >= 0 and iri_segment_m >= 10 m");
  if (!(test.gps_update_hz >= 0 && test.gps_update_hz <= 100))
    throw InputError({"", 0, "test.gps_update_hz"}, "must be in [0, 100] Hz (0: no GPS rows)");
  if (!(test.gps_noise_rms_m_per_s >= 0 && test.gps_noise_rms_m_per_s < 5))
    throw InputError({"", 0, "test.gps_noise_rms_m_per_s"}, "must be in [0, 5) m/s");
  truth_variant.Validate();
  if (!(kalman_noise_floor_m_per_s2 > 0))
    throw InputError({"", 0, "kalman_noise_floor_m_per_s2"}, "must be > 0");
  ToNarxOptions(network, 0);  // validates the network
}

FieldStudyDefinition DefaultFieldStudy() { return FieldStudyDefinition{}; }

FieldStudyDefinition QuickFieldStudy() {
  FieldStudyDefinition s;
  s.name = "field_quick";
  s.corpus.runs = 8;
  s.corpus.length_m = 300;
  s.network.epochs = 30;
  s.test.classes = {"C", "E"};
  s.test.speeds_m_per_s = {10, 25};
  s.test.noise_rows_m_per_s2 = {2.0};
  s.test.payload_fractions = {0.15};
  s.test.length_m = 300;
  return s;
}

bool IsFieldStudyFile(const std::string& path) {
  try {
    const toml::table t = io::ParseTomlFile(path);
    const auto* kind = t.get("kind");
    return kind && kind->value<std::string>() == std::string("field");
  } catch (...) {
    return false;
  }
}

namespace {

std::vector<std::vector<double>> ReadProfiles(io::TomlSection& t, const char* key,
                                              std::vector<std::vector<double>> fallback) {
  if (!t.Has(key)) return fallback;
  // As strings "8,25,12": TOML arrays of arrays read poorly in messages.
  std::vector<std::vector<double>> out;
  for (const auto& text : t.StringArray(key, {})) {
    std::vector<double> knots;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v))
        t.Fail(key, "speed profile \"" + text + "\" is not a list of speeds like \"8,25,12\"");
      knots.push_back(v);
    }
    out.push_back(knots);
  }
  return out;
}

void ReadCorpus(io::TomlSection& t, CorpusSpec* c) {
  c->classes = t.StringArray("classes", c->classes);
  c->speed_min_m_per_s = t.Number("speed_min_m_per_s", c->speed_min_m_per_s);
  c->speed_max_m_per_s = t.Number("speed_max_m_per_s", c->speed_max_m_per_s);
  c->varying_every = t.Int("varying_every", c->varying_every, 0);
  c->noise_rms_m_per_s2 = t.NumberArray("noise_rms_m_per_s2", c->noise_rms_m_per_s2);
  c->runs = t.Int("runs", c->runs, 2, 10000);
  c->length_m = t.Number("length_m", c->length_m);
  c->seed = t.Seed("seed", c->seed);
  t.RejectUnknown();
}

void ReadTest(io::TomlSection& t, FieldTestSpec* s) {
  s->classes = t.StringArray("classes", s->classes);
  s->speeds_m_per_s = t.NumberArray("speeds_m_per_s", s->speeds_m_per_s);
  s->speed_profiles = ReadProfiles(t, "speed_profiles", s->speed_profiles);
  s->noise_rms_m_per_s2 = t.Number("noise_rms_m_per_s2", s->noise_rms_m_per_s2);
  s->noise_rows_m_per_s2 = t.NumberArray("noise_rows_m_per_s2", s->noise_rows_m_per_s2);
  s->payload_fractions = t.NumberArray("payload_fractions", s->payload_fractions);
  s->length_m = t.Number("length_m", s->length_m);
  s->seed = t.Seed("seed", s->seed);
  s->gps_update_hz = t.Number("gps_update_hz", s->gps_update_hz);
  s->gps_noise_rms_m_per_s = t.Number("gps_noise_rms_m_per_s", s->gps_noise_rms_m_per_s);
  if (t.Has("measured")) {
    s->measured.clear();
    for (auto& m : t.TableArray("measured")) {
      MeasuredRoadSpec spec;
      spec.file = m.String("file");
      spec.speed_m_per_s = m.Number("speed_m_per_s", spec.speed_m_per_s);
      spec.right_shift_m = m.Number("right_shift_m", spec.right_shift_m);
      m.RejectUnknown();
      s->measured.push_back(spec);
    }
  }
  t.RejectUnknown();
}

}  // namespace

FieldStudyDefinition ReadFieldStudyToml(const std::string& path) {
  const toml::table table = io::ParseTomlFile(path);
  io::TomlSection top(table, path);
  FieldStudyDefinition s;
  s.source_dir = std::filesystem::path(path).parent_path().string();
  if (top.String("kind") != "field") top.Fail("kind", "a field study has kind = \"field\"");
  s.name = top.String("name", s.name);
  s.vehicle_file = top.String("vehicle_file", s.vehicle_file);
  s.sensors_file = top.String("sensors_file", s.sensors_file);
  if (auto* truth = table.get_as<toml::table>("truth_vehicle")) {
    // contact_length_m is the truth's own key; the rest are a variant's.
    toml::table variant = *truth;
    if (const auto* c = truth->get("contact_length_m")) {
      const auto v = c->value<double>();
      if (!v || !(*v >= 0 && *v <= 0.5))
        throw InputError(
            {path, static_cast<int>(c->source().begin.line), "truth_vehicle.contact_length_m"},
            "must be a number in [0, 0.5] m");
      s.truth_contact_length_m = *v;
      variant.erase("contact_length_m");
    }
    s.truth_variant = vehicle::ReadVariantToml(variant, path, "truth_vehicle");
    top.Table("truth_vehicle");  // read above
  }
  s.rate_hz = top.Number("rate_hz", s.rate_hz);
  s.skip_m = top.Number("skip_m", s.skip_m);
  s.iri_segment_m = top.Number("iri_segment_m", s.iri_segment_m);
  if (auto b = top.Table("target_band")) {
    s.band.spacing_m = b->Number("spacing_m", s.band.spacing_m);
    s.band.band_min_cycle_per_m = b->Number("band_min_cycle_per_m", s.band.band_min_cycle_per_m);
    s.band.band_max_cycle_per_m = b->Number("band_max_cycle_per_m", s.band.band_max_cycle_per_m);
    b->RejectUnknown();
  }
  if (auto c = top.Table("corpus")) ReadCorpus(*c, &s.corpus);
  if (auto n = top.Table("network")) ReadNetwork(*n, &s.network);
  if (auto k = top.Table("kalman")) {
    s.kalman_rows = k->Bool("enabled", s.kalman_rows);
    s.kalman_noise_floor_m_per_s2 =
        k->Number("noise_floor_m_per_s2", s.kalman_noise_floor_m_per_s2);
    k->RejectUnknown();
  }
  if (auto t = top.Table("test")) ReadTest(*t, &s.test);
  top.RejectUnknown();
  try {
    s.Validate();
  } catch (const InputError& e) {
    throw InputError({path, 0, e.where().field}, e.bare_message());
  }
  return s;
}

namespace {

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatNumber(v[i], 17);
  return s + "]";
}
std::string List(const std::vector<std::string>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
  return s + "]";
}

}  // namespace

std::string FieldStudyToToml(const FieldStudyDefinition& s) {
  std::ostringstream o;
  o << "kind = \"field\"\nname = \"" << s.name << "\"\nvehicle_file = \"" << s.vehicle_file
    << "\"\n";
  // Written only when set: the seven-channel study's file stays as it was.
  if (!s.sensors_file.empty()) o << "sensors_file = " << io::TomlQuote(s.sensors_file) << "\n";
  o << "rate_hz = " << FormatNumber(s.rate_hz, 17) << "\nskip_m = " << FormatNumber(s.skip_m, 17)
    << "\niri_segment_m = " << FormatNumber(s.iri_segment_m, 17)
    << "\n\n[target_band]\nspacing_m = " << FormatNumber(s.band.spacing_m, 17)
    << "\nband_min_cycle_per_m = " << FormatNumber(s.band.band_min_cycle_per_m, 17)
    << "\nband_max_cycle_per_m = " << FormatNumber(s.band.band_max_cycle_per_m, 17);
  const CorpusSpec& c = s.corpus;
  o << "\n\n[corpus]\nclasses = " << List(c.classes)
    << "\nspeed_min_m_per_s = " << FormatNumber(c.speed_min_m_per_s, 17)
    << "\nspeed_max_m_per_s = " << FormatNumber(c.speed_max_m_per_s, 17)
    << "\nvarying_every = " << c.varying_every
    << "\nnoise_rms_m_per_s2 = " << List(c.noise_rms_m_per_s2) << "\nruns = " << c.runs
    << "\nlength_m = " << FormatNumber(c.length_m, 17) << "\nseed = " << c.seed;
  // The field network has no closed loop: those keys are read, never written.
  o << "\n\n[network]\n"
    << io::WriteTomlFields(s.network, io::kInFile, {"closed_loop_epochs", "closed_loop_window_s"});
  o << "\n[kalman]\nenabled = " << (s.kalman_rows ? "true" : "false")
    << "\nnoise_floor_m_per_s2 = " << FormatNumber(s.kalman_noise_floor_m_per_s2, 17);
  const FieldTestSpec& t = s.test;
  std::vector<std::string> profiles;
  for (const auto& p : t.speed_profiles) {
    std::string text;
    for (size_t i = 0; i < p.size(); ++i) text += (i ? "," : "") + FormatNumber(p[i], 17);
    profiles.push_back(text);
  }
  o << "\n\n[test]\nclasses = " << List(t.classes)
    << "\nspeeds_m_per_s = " << List(t.speeds_m_per_s) << "\nspeed_profiles = " << List(profiles)
    << "\nnoise_rms_m_per_s2 = " << FormatNumber(t.noise_rms_m_per_s2, 17)
    << "\nnoise_rows_m_per_s2 = " << List(t.noise_rows_m_per_s2)
    << "\npayload_fractions = " << List(t.payload_fractions)
    << "\nlength_m = " << FormatNumber(t.length_m, 17) << "\nseed = " << t.seed << "\n";
  if (t.gps_update_hz > 0)
    o << "gps_update_hz = " << FormatNumber(t.gps_update_hz, 17)
      << "\ngps_noise_rms_m_per_s = " << FormatNumber(t.gps_noise_rms_m_per_s, 17) << "\n";
  const vehicle::Variant& v = s.truth_variant;
  if (!v.is_identity() || s.truth_contact_length_m > 0)
    o << "\n[truth_vehicle]\npayload_kg = " << FormatNumber(v.payload_kg, 17)
      << "\npayload_x_m = " << FormatNumber(v.payload_x_m, 17)
      << "\npayload_y_m = " << FormatNumber(v.payload_y_m, 17)
      << "\npayload_z_m = " << FormatNumber(v.payload_z_m, 17)
      << "\ntyre_stiffness_factor = " << FormatNumber(v.tyre_stiffness_factor, 17)
      << "\ndamper_factor = " << FormatNumber(v.damper_factor, 17)
      << "\ncontact_length_m = " << FormatNumber(s.truth_contact_length_m, 17) << "\n";
  for (const auto& m : t.measured)
    o << "\n[[test.measured]]\nfile = \"" << m.file
      << "\"\nspeed_m_per_s = " << FormatNumber(m.speed_m_per_s, 17)
      << "\nright_shift_m = " << FormatNumber(m.right_shift_m, 17) << "\n";
  return o.str();
}

std::vector<FieldRow> ExpandTests(const FieldStudyDefinition& s) {
  const FieldTestSpec& t = s.test;
  std::vector<FieldRow> rows;
  std::uint64_t seed = t.seed;
  auto add = [&](FieldRow r) {
    r.seed = seed++;
    if (r.noise_rms_m_per_s2 < 0) r.noise_rms_m_per_s2 = t.noise_rms_m_per_s2;
    rows.push_back(r);
  };
  for (const auto& c : t.classes) {
    for (double v : t.speeds_m_per_s)
      add({c + " " + FormatNumber(v) + " m/s", "speed", c, {v}, -1, 0, "", 0, 0});
    for (const auto& p : t.speed_profiles) {
      std::string knots;
      for (size_t i = 0; i < p.size(); ++i) knots += (i ? "->" : "") + FormatNumber(p[i]);
      add({c + " " + knots + " m/s", "speed profile", c, p, -1, 0, "", 0, 0});
    }
  }
  for (double n : t.noise_rows_m_per_s2)
    add({"C 20 m/s, noise " + FormatNumber(n) + " m/s^2", "noise", "C", {20}, n, 0, "", 0, 0});
  for (double f : t.payload_fractions)
    add({"C 20 m/s, payload " + std::string(f > 0 ? "+" : "") + FormatNumber(100 * f) + " %",
         "payload",
         "C",
         {20},
         -1,
         f,
         "",
         0,
         0});
  for (const auto& m : t.measured) {
    const std::string stem = std::filesystem::path(m.file).stem().string();
    add({"measured " + stem + " " + FormatNumber(m.speed_m_per_s) + " m/s",
         "measured",
         "",
         {m.speed_m_per_s},
         -1,
         0,
         m.file,
         m.right_shift_m,
         0});
  }
  if (t.gps_update_hz > 0) {
    // After every other row, so the other rows keep their seeds.
    std::vector<FieldRow> gps = {{"C 20 m/s, GPS speed", "gps", "C", {20}, -1, 0, "", 0, 0}};
    if (!t.speed_profiles.empty()) {
      std::string knots;
      for (size_t i = 0; i < t.speed_profiles[0].size(); ++i)
        knots += (i ? "->" : "") + FormatNumber(t.speed_profiles[0][i]);
      gps.push_back(
          {"C " + knots + " m/s, GPS speed", "gps", "C", t.speed_profiles[0], -1, 0, "", 0, 0});
    }
    for (FieldRow& r : gps) {
      r.gps_update_hz = t.gps_update_hz;
      r.gps_noise_rms_m_per_s = t.gps_noise_rms_m_per_s;
      add(r);
    }
  }
  return rows;
}

}  // namespace roadprof::study
