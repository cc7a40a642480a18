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
#include "roadprof/road/iso8608.h"

namespace roadprof::study {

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
  for (double n : c.noise_rms_m_per_s2) RequireIn(n, kNoiseRmsRange, "corpus.noise_rms_m_per_s2");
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
  RequireIn(test.noise_rms_m_per_s2, kNoiseRmsRange, "test.noise_rms_m_per_s2");
  for (double n : test.noise_rows_m_per_s2)
    RequireIn(n, kNoiseRmsRange, "test.noise_rows_m_per_s2");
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
  if (calibration.enabled) {
    road::ParseIsoClass(calibration.iso_class, "calibration.class");
    if (!(calibration.length_m >= 200 && calibration.length_m <= 5000))
      throw InputError({"", 0, "calibration.length_m"}, "must be in [200, 5000] m");
    if (!(calibration.speed_m_per_s >= 5 && calibration.speed_m_per_s <= 40))
      throw InputError({"", 0, "calibration.speed_m_per_s"}, "must be in [5, 40] m/s");
    const std::uint64_t c = calibration.seed;
    if ((c >= corpus.seed && c - corpus.seed < static_cast<std::uint64_t>(corpus.runs)) ||
        (c >= test.seed && c - test.seed < 1000))
      throw InputError({"", 0, "calibration.seed"},
                       "must not be a corpus or test road's seed (the reference is a road of "
                       "its own)");
  }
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

std::vector<double> ParseKnots(std::string_view text, std::string_view field) {
  std::vector<double> knots;
  for (size_t start = 0; start <= text.size();) {
    size_t comma = text.find(',', start);
    if (comma == std::string_view::npos) comma = text.size();
    try {
      knots.push_back(io::ParseNumberText(text.substr(start, comma - start), field));
    } catch (const InputError&) {
      throw InputError(
          {"", 0, std::string(field)},
          "speed profile \"" + std::string(text) + "\" is not a list of speeds like \"8,25,12\"");
    }
    start = comma + 1;
  }
  return knots;
}

std::string KnotsText(const std::vector<double>& knots) {
  std::string text;
  for (size_t i = 0; i < knots.size(); ++i)
    text += (i ? "," : "") + FormatNumber(knots[i], kFieldStudyDigits);
  return text;
}

FieldStudyDefinition ReadFieldStudyToml(const std::string& path) {
  const toml::table table = io::ParseTomlFile(path);
  io::TomlSection top(table, path);
  FieldStudyDefinition s;
  s.source_dir = std::filesystem::path(path).parent_path().string();
  if (top.String("kind") != "field") top.Fail("kind", "a field study has kind = \"field\"");
  io::ReadTomlFields(top, &s);
  top.RejectUnknown();
  try {
    s.Validate();
  } catch (const InputError& e) {
    throw InputError({path, 0, e.where().field}, e.bare_message());
  }
  return s;
}

std::string FieldStudyToToml(const FieldStudyDefinition& s) {
  // The field network has no closed loop: those keys are read, never written.
  std::vector<std::string_view> skip = {"closed_loop_epochs", "closed_loop_window_s"};
  if (s.test.gps_update_hz == 0) skip.push_back("gps_noise_rms_m_per_s");
  if (s.truth_variant.is_identity() && s.truth_contact_length_m == 0)
    skip.push_back("truth_vehicle");
  if (!s.calibration.enabled) skip.push_back("calibration");
  return "kind = \"field\"\n" + io::WriteTomlFields(s, io::kInFile, skip);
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
