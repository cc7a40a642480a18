// roadprof road: synthesise an ISO 8608 random road profile.
#include <cstdio>
#include <memory>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/common/units.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/road/profile.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/stats.h"

namespace {

struct RoadArgs {
  std::string road_class;
  double gd_n0_micro = 0.0;
  double waviness = 2.0;
  double length_m = 1000.0;
  double spacing_m = 0.05;
  std::string band = "0.01,10";
  int tracks = 2;
  double coherence = 0.0;
  std::string amplitudes = "random";
  std::uint64_t seed = 1;
  std::string out;
};

void SetupRoad(CLI::App& app) {
  auto a = std::make_shared<RoadArgs>();
  auto* cls = app.add_option(
      "--class", a->road_class,
      "ISO 8608 class A..H (Gd(n0) = class geometric mean); no default: give --class or --gd-n0");
  auto* gd =
      app.add_option("--gd-n0", a->gd_n0_micro,
                     "Gd(n0) at n0 = 0.1 cycle/m, 1e-6 m^3 (instead of --class; no default)");
  cls->excludes(gd);
  gd->excludes(cls);
  app.add_option("--waviness", a->waviness, "waviness w of Gd(n) = Gd(n0)(n/n0)^-w, 1")
      ->capture_default_str();
  app.add_option("--length", a->length_m, "road length, m")->capture_default_str();
  app.add_option("--spacing", a->spacing_m, "sample spacing, m")->capture_default_str();
  app.add_option("--band", a->band, "spatial-frequency band NMIN,NMAX, cycle/m")
      ->capture_default_str();
  app.add_option("--tracks", a->tracks, "1 (right = left) or 2 tracks")->capture_default_str();
  app.add_option("--coherence", a->coherence,
                 "left/right coherence scale n_c, cycle/m: rho(n) = exp(-n/n_c); 0 = independent")
      ->capture_default_str();
  app.add_option(
         "--amplitudes", a->amplitudes,
         "random: Rayleigh amplitudes and uniform phases (a Gaussian road; two seeds differ "
         "in their spectra too); fixed: amplitude sqrt(2 Gd dn) per bin, random phases only "
         "(the paper study's choice)")
      ->capture_default_str();
  app.add_option("--seed", a->seed, "random seed, an integer in [0, 2^64-1] (same seed, same road)")
      ->capture_default_str();
  app.add_option("--out", a->out,
                 "output road CSV x_m,left_m,right_m (m); - or /dev/stdout: standard output")
      ->required();
  app.footer(
      "Limits: Gd(n0) in 1e-4..1e6 (1e-6 m^3); at most 4e6 samples (length/spacing) per track, "
      "so that the file stays below the readers' 256 MiB input limit.");
  app.callback([a] {
    roadprof::road::SynthesisOptions o;
    if (a->gd_n0_micro != 0.0) {
      if (!(a->gd_n0_micro > 0.0))
        throw roadprof::InputError({"", 0, "--gd-n0"}, "must be positive (1e-6 m^3)");
      if (!(a->gd_n0_micro >= roadprof::road::kMinGdN0_m3 / roadprof::kMicro &&
            a->gd_n0_micro <= roadprof::road::kMaxGdN0_m3 / roadprof::kMicro))
        throw roadprof::InputError(
            {"", 0, "--gd-n0"},
            "must be in the plausible range 1e-4..1e6 (1e-6 m^3): class H's geometric mean is "
            "262144");
      o.gd_n0_m3 = a->gd_n0_micro * roadprof::kMicro;
    } else if (!a->road_class.empty()) {
      o.road_class = a->road_class;
    } else {
      throw roadprof::InputError({"", 0, "--class"}, "give --class A..H or --gd-n0 VALUE");
    }
    o.waviness = a->waviness;
    o.length_m = a->length_m;
    o.spacing_m = a->spacing_m;
    std::tie(o.n_min_cpm, o.n_max_cpm) = roadprof::road::ParseBand(a->band, "--band");
    o.tracks = a->tracks;
    o.coherence_n_cpm = a->coherence;
    o.seed = a->seed;
    o.amplitudes = roadprof::road::ParseAmplitudes(a->amplitudes, "--amplitudes");
    try {
      o.Validate();
    } catch (const roadprof::InputError& e) {
      throw roadprof::InputError({"", 0, roadprof::cli::OptionName(e.where().field)},
                                 e.bare_message());
    }
    const roadprof::road::RoadProfile r = roadprof::road::SynthesizeRoad(o);
    const double gd = o.EffectiveGd();
    char info[320];
    std::snprintf(info, sizeof info,
                  "ISO 8608 road: Gd(n0) = %.6g e-6 m^3 (class %c), w = %g, band %g..%g cycle/m, "
                  "length %g m, spacing %g m, %d track(s), coherence %g, %s amplitudes, seed %llu",
                  gd * 1e6, roadprof::road::ClassOfGd(gd), o.waviness, o.n_min_cpm, o.n_max_cpm,
                  o.length_m, o.spacing_m, o.tracks, o.coherence_n_cpm,
                  roadprof::road::AmplitudesName(o.amplitudes).c_str(),
                  static_cast<unsigned long long>(o.seed));
    roadprof::road::WriteRoadCsv(a->out, r, {std::string("roadprof road: ") + info});
    // With the road on stdout, the summary goes to stderr.
    std::FILE* log = roadprof::io::ResolveOutput(a->out).to_stdout ? stderr : stdout;
    std::fprintf(log,
                 "%s\nwrote %s: %lld samples, rms left %.4g mm, right %.4g mm (target %.4g mm)\n",
                 info, a->out.c_str(), static_cast<long long>(r.size()),
                 1e3 * roadprof::signal::Rms(r.left_m), 1e3 * roadprof::signal::Rms(r.right_m),
                 1e3 * std::sqrt(roadprof::road::SynthesisVariance(o)));
  });
}

}  // namespace

ROADPROF_COMMAND(20, "road", "Synthesise an ISO 8608 random road profile (two tracks)", SetupRoad);
