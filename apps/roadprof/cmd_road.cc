// roadprof road: synthesise an ISO 8608 random road profile, or convert a
// measured one (--from: "x z" text, CSV or OpenCRG); writes a road CSV or,
// for an --out ending in .crg, an OpenCRG file.
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/road/crg.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/road/measured.h"
#include "roadprof/road/profile.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/stats.h"
#include "roadprof/signal/welch.h"

namespace roadprof::cli::cmd_road {
namespace {

// "VL,VR": two finite numbers (m).
std::pair<double, double> ParseOffsets(const std::string& text) {
  const size_t comma = text.find(',');
  double a = 0, b = 0;
  auto parse = [](std::string s, double& v) {
    try {
      size_t used = 0;
      v = std::stod(s, &used);
      while (used < s.size() && s[used] == ' ') ++used;
      return used == s.size() && std::isfinite(v);
    } catch (const std::exception&) {
      return false;
    }
  };
  if (comma == std::string::npos || !parse(text.substr(0, comma), a) ||
      !parse(text.substr(comma + 1), b))
    throw roadprof::InputError(
        {"", 0, "--offsets"},
        "expected VL,VR (two finite numbers, m), got " + roadprof::QuoteForMessage(text));
  if (!(std::abs(a - b) >= 1e-6))
    throw roadprof::InputError({"", 0, "--offsets"}, "the left and right offsets must differ");
  return {a, b};
}

struct RoadArgs {
  // The synthesis flags fill this directly (its field list), its defaults
  // theirs; the class and Gd(n0) have none (one of them must be given).
  roadprof::road::SynthesisOptions synthesis = [] {
    roadprof::road::SynthesisOptions o;
    o.road_class = '\0';
    return o;
  }();
  // The command's own forms of two synthesis settings: Gd(n0) in 1e-6 m^3,
  // the band as one NMIN,NMAX.
  double gd_n0_micro = 0.0;
  std::string band = BandText(synthesis);
  std::string out;
  std::string from;
  std::string offsets = "0.725,-0.725";
  std::string detrend = "none";
  std::string column;
  double right_shift_m = 0.0;
  std::string crg_format = "KDBI";

  static std::string BandText(const roadprof::road::SynthesisOptions& o) {
    return roadprof::FormatNumber(o.n_min_cpm) + "," + roadprof::FormatNumber(o.n_max_cpm);
  }
};

// Writes the road as a CSV, or as OpenCRG if the path ends in .crg.
void WriteRoad(const RoadArgs& a, const roadprof::road::RoadProfile& r, const std::string& info) {
  namespace rr = roadprof::road;
  roadprof::io::OutputSet outputs({{"--out", a.out}});
  if (a.out.size() >= 4 && rr::LooksLikeCrg(a.out, "")) {
    rr::CrgWriteOptions c;
    c.format = rr::ParseCrgFormat(a.crg_format, "--crg-format");
    std::tie(c.left_offset_m, c.right_offset_m) = ParseOffsets(a.offsets);
    c.comments = {"roadprof road: " + info};
    rr::WriteCrg(a.out, r, c);
  } else {
    rr::WriteRoadCsv(a.out, r, {"roadprof road: " + info});
  }
  outputs.Commit();
}

// With the road on stdout, the summary goes to stderr.
std::FILE* LogStream(const RoadArgs& a) {
  return roadprof::io::ResolveOutput(a.out).to_stdout ? stderr : stdout;
}

// --from: a measured road resampled and written.
void ConvertMeasured(const RoadArgs& a, bool spacing_given) {
  namespace rr = roadprof::road;
  rr::MeasuredRoadOptions m;
  if (spacing_given) m.spacing_m = a.synthesis.spacing_m;
  std::tie(m.left_offset_m, m.right_offset_m) = ParseOffsets(a.offsets);
  m.detrend = roadprof::signal::ParseDetrend(a.detrend, "--detrend");
  m.right_shift_m = a.right_shift_m;
  if (!a.column.empty()) {
    const size_t comma = a.column.find(',');
    m.columns.push_back(a.column.substr(0, comma));
    if (comma != std::string::npos) m.columns.push_back(a.column.substr(comma + 1));
  }
  rr::MeasuredRoadInfo info;
  rr::RoadProfile r;
  try {
    r = rr::ReadMeasuredRoad(a.from, m, &info);
  } catch (const roadprof::InputError& e) {
    if (!e.where().file.empty()) throw;
    throw roadprof::InputError({"", 0, roadprof::cli::OptionName(e.where().field)},
                               e.bare_message());
  }
  WriteRoad(a, r, info.description);
  std::fprintf(LogStream(a), "%s\nwrote %s: %lld samples at %g m, x %.10g..%.10g m\n",
               info.description.c_str(), a.out.c_str(), static_cast<long long>(r.size()),
               r.spacing_m, r.x0_m, r.end_m());
}

// The synthesis options from the flags, validated under their flags' names.
roadprof::road::SynthesisOptions SynthesisFromFlags(const RoadArgs& a) {
  namespace rr = roadprof::road;
  rr::SynthesisOptions o = a.synthesis;
  if (a.gd_n0_micro != 0.0) {
    if (!(a.gd_n0_micro > 0.0))
      throw roadprof::InputError({"", 0, "--gd-n0"}, "must be positive (1e-6 m^3)");
    if (!(a.gd_n0_micro >= rr::kMinGdN0_m3 / roadprof::kMicro &&
          a.gd_n0_micro <= rr::kMaxGdN0_m3 / roadprof::kMicro))
      throw roadprof::InputError(
          {"", 0, "--gd-n0"},
          "must be in the plausible range 1e-4..1e6 (1e-6 m^3): class H's geometric mean is "
          "262144");
    o.gd_n0_m3 = a.gd_n0_micro * roadprof::kMicro;
  } else if (o.road_class == '\0') {
    throw roadprof::InputError({"", 0, "--class"},
                               "give --class A..H or --gd-n0 VALUE (or --from FILE)");
  }
  std::tie(o.n_min_cpm, o.n_max_cpm) = rr::ParseBand(a.band, "--band");
  try {
    roadprof::cli::ValidateFlags(o);
  } catch (const roadprof::InputError& e) {
    // The two settings whose flags are the command's own.
    const std::string& f = e.where().field;
    if (f == "--gd-n0-m3") throw roadprof::InputError({"", 0, "--gd-n0"}, e.bare_message());
    if (f.rfind("--band-", 0) == 0) throw roadprof::InputError({"", 0, "--band"}, e.bare_message());
    throw;
  }
  return o;
}

// An ISO 8608 road synthesised and written.
void Synthesize(const RoadArgs& a) {
  namespace rr = roadprof::road;
  const rr::SynthesisOptions o = SynthesisFromFlags(a);
  const rr::RoadProfile r = rr::SynthesizeRoad(o);
  const double gd = o.EffectiveGd();
  char info[320];
  std::snprintf(info, sizeof info,
                "ISO 8608 road: Gd(n0) = %.6g e-6 m^3 (class %c), w = %g, band %g..%g cycle/m, "
                "length %g m, spacing %g m, %d track(s), coherence %g, %s amplitudes, seed %llu",
                gd * 1e6, rr::ClassOfGd(gd), o.waviness, o.n_min_cpm, o.n_max_cpm, o.length_m,
                o.spacing_m, o.tracks, o.coherence_n_cpm, rr::AmplitudesName(o.amplitudes).c_str(),
                static_cast<unsigned long long>(o.seed));
  WriteRoad(a, r, info);
  std::fprintf(LogStream(a),
               "%s\nwrote %s: %lld samples, rms left %.4g mm, right %.4g mm (target %.4g mm)\n",
               info, a.out.c_str(), static_cast<long long>(r.size()),
               1e3 * roadprof::signal::Rms(r.left_m), 1e3 * roadprof::signal::Rms(r.right_m),
               1e3 * std::sqrt(rr::SynthesisVariance(o)));
}

// The synthesis flags (SynthesisOptions's field list, and the command's
// own --gd-n0 and --band); returns the converter.
std::function<void()> AddSynthesisFlags(CLI::App& app, RoadArgs* a) {
  namespace cli = roadprof::cli;
  std::vector<std::function<void()>> convert = {cli::AddFlagsOnly(app, &a->synthesis, {"class"})};
  auto* cls = app.get_option("--class");
  cls->description(
      "ISO 8608 class A..H (Gd(n0) = class geometric mean); no default: give --class or --gd-n0");
  auto* gd =
      app.add_option("--gd-n0", a->gd_n0_micro,
                     "Gd(n0) at n0 = 0.1 cycle/m, 1e-6 m^3 (instead of --class; no default)");
  cls->excludes(gd);
  gd->excludes(cls);
  convert.push_back(cli::AddFlagsOnly(app, &a->synthesis, {"waviness", "length_m", "spacing_m"}));
  app.add_option("--band", a->band, "spatial-frequency band NMIN,NMAX, cycle/m")
      ->capture_default_str();
  convert.push_back(
      cli::AddFlagsOnly(app, &a->synthesis, {"tracks", "coherence_cycle_per_m", "amplitudes"}));
  convert.push_back(cli::AddFlagsOnly(app, &a->synthesis, {"seed"}));
  return cli::Converters(std::move(convert));
}

// The conversion flags (--from and what only it uses); returns --from.
CLI::Option* AddConversionFlags(CLI::App& app, RoadArgs* a) {
  auto* from = app.add_option(
      "--from", a->from,
      "convert a measured road instead of synthesising one: headerless text 'x z' or "
      "'x left right' (m, '#' comments), a CSV with x_m (--column), or an OpenCRG .crg file "
      "(LRFI, LDFI, KRBI, KDBI; straight flat reference line)");
  from->excludes(app.get_option("--class"));
  from->excludes(app.get_option("--gd-n0"));
  app.add_option("--offsets", a->offsets,
                 "OpenCRG lateral positions VL,VR of the left and right tracks, m (OpenCRG's v: "
                 "positive to the left of the reference line); also the tracks' v when writing "
                 ".crg")
      ->capture_default_str();
  app.add_option("--detrend", a->detrend,
                 "with --from: none, mean or linear (least squares, per track, after resampling)")
      ->capture_default_str();
  app.add_option("--column", a->column,
                 "with --from a CSV: LEFT[,RIGHT] profile columns, m (default left_m,right_m, or "
                 "the only column besides x_m)");
  app.add_option("--right-shift", a->right_shift_m,
                 "with --from a one-track source: right track = the same profile this far on, m "
                 "(the road ends that much earlier); 0: right = left")
      ->capture_default_str();
  return from;
}

void SetupRoad(CLI::App& app) {
  auto a = std::make_shared<RoadArgs>();
  const std::function<void()> convert = AddSynthesisFlags(app, a.get());
  CLI::Option* spacing = app.get_option("--spacing");
  app.add_option("--out", a->out,
                 "output road CSV x_m,left_m,right_m (m); - or /dev/stdout: standard output; "
                 "a name ending in .crg: an OpenCRG file (--crg-format)")
      ->required();
  CLI::Option* from = AddConversionFlags(app, a.get());
  app.add_option("--crg-format", a->crg_format,
                 "data format of an --out .crg: KDBI (binary float64), KRBI (binary float32, "
                 "OpenCRG's default), LDFI or LRFI (text)")
      ->capture_default_str();
  // Synthesis options mean nothing for a converted road, and the conversion
  // options nothing for a synthesised one: refused, not ignored.
  for (const char* name :
       {"--waviness", "--length", "--band", "--tracks", "--coherence", "--amplitudes", "--seed"})
    from->excludes(app.get_option(name));
  for (const char* name : {"--detrend", "--column", "--right-shift"})
    app.get_option(name)->needs(from);
  app.footer(
      "Limits: Gd(n0) in 1e-4..1e6 (1e-6 m^3); at most 4e6 samples (length/spacing) per track, "
      "so that the file stays below the readers' 256 MiB input limit.");
  app.callback([a, spacing, convert] {
    convert();
    if (!a->from.empty())
      ConvertMeasured(*a, spacing->count() > 0);
    else
      Synthesize(*a);
  });
}

}  // namespace

ROADPROF_COMMAND(20, "road",
                 "Synthesise an ISO 8608 random road profile (two tracks), or convert a measured "
                 "one (--from text, CSV or OpenCRG)",
                 SetupRoad);

}  // namespace roadprof::cli::cmd_road
