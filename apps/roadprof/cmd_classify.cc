// roadprof classify: ISO 8608 class of a profile from its Welch PSD.
#include <cstdio>
#include <memory>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/json_file.h"
#include "roadprof/road/classify.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/welch.h"

namespace {

struct ClassifyArgs {
  std::string in;
  std::string column = "left_m";
  std::string band = "0.1,1";
  int segment = 0;
  double overlap = 0.5;
  std::string window = "hann";
  double waviness = 2.0;
  std::string json;
};

nlohmann::json FitJson(const roadprof::road::ClassFit& f) {
  return {{"gd_n0_m3", f.gd_n0_m3},
          {"gd_n0_1e-6_m3", f.gd_n0_m3 * 1e6},
          {"waviness", f.waviness},
          {"waviness_fitted", f.waviness_fitted},
          {"class", std::string(1, f.road_class)},
          {"bins", f.bins},
          {"n_min_cpm", f.n_min_cpm},
          {"n_max_cpm", f.n_max_cpm},
          {"rms_log10_residual", f.rms_log10_residual}};
}

void SetupClassify(CLI::App& app) {
  auto a = std::make_shared<ClassifyArgs>();
  app.add_option("--in", a->in, "input: road CSV (x_m,...) or two-column text 'x z' (m)")
      ->required();
  app.add_option("--column", a->column, "profile column, m (ignored for two-column text)")
      ->capture_default_str();
  app.add_option("--band", a->band, "fit band NMIN,NMAX, cycle/m")->capture_default_str();
  app.add_option("--segment", a->segment,
                 "Welch segment length, samples; 0 = largest power of 2 <= samples/4, at most 4096")
      ->capture_default_str();
  app.add_option("--overlap", a->overlap, "Welch segment overlap, fraction in [0, 1)")
      ->capture_default_str();
  app.add_option("--window", a->window, "Welch window: hann, hamming or rectangular")
      ->capture_default_str();
  app.add_option("--waviness", a->waviness, "w of the fixed-waviness fit, 1")
      ->capture_default_str();
  app.add_option("--json", a->json,
                 "also write the fits as JSON to this file (- or /dev/stdout: standard output)");
  app.footer(
      "Input limits: a regular file of at most 256 MiB; heights within +-1e4 m; x within +-1e12 m, "
      "spacing 1e-6..1e4 m.");
  app.callback([a] {
    namespace rs = roadprof::signal;
    namespace rr = roadprof::road;
    const rr::Track t = rr::ReadTrack(a->in, a->column, "x_m");
    rs::WelchOptions w;
    w.overlap = a->overlap;
    w.window = rs::ParseWindow(a->window, "--window");
    w.segment_length = a->segment == 0 ? rs::DefaultSegmentLength(t.values.size()) : a->segment;
    rr::ClassFitOptions fo;
    std::tie(fo.n_min_cpm, fo.n_max_cpm) = rr::ParseBand(a->band, "--band");
    roadprof::Require(fo.n_max_cpm <= 0.5 / t.spacing, "--band",
                      "NMAX is above the profile's Nyquist wavenumber 1/(2 spacing) = " +
                          std::to_string(0.5 / t.spacing) + " cycle/m");
    fo.waviness = a->waviness;
    rs::Spectrum psd;
    rr::ClassFit fixed, free;
    // With the JSON on stdout, the summary goes to stderr.
    std::FILE* log =
        !a->json.empty() && roadprof::io::ResolveOutput(a->json).to_stdout ? stderr : stdout;
    try {
      psd = rs::WelchPsd(t.values, 1.0 / t.spacing, w);
      fixed = rr::FitIsoClass(psd, fo);
      fo.fix_waviness = false;
      free = rr::FitIsoClass(psd, fo);
    } catch (const roadprof::InputError& e) {
      const std::string f = e.where().field;
      throw roadprof::InputError({a->in, 0,
                                  f == "segment_length" ? "--segment"
                                  : f == "sample_rate"  ? t.axis
                                                        : roadprof::cli::OptionName(f)},
                                 e.bare_message());
    }
    std::fprintf(log,
                 "%s, column %s: Welch %s, segment %d samples (%g m), %d segments, band %g..%g "
                 "cycle/m\n",
                 a->in.c_str(), t.column.c_str(), rs::WindowName(w.window).c_str(),
                 w.segment_length, w.segment_length * t.spacing, psd.segments, fo.n_min_cpm,
                 fo.n_max_cpm);
    std::fprintf(log,
                 "w fixed: class %c  Gd(n0) = %.5g e-6 m^3  w = %.3f  (%d bins, rms log10 "
                 "residual %.3f)\n",
                 fixed.road_class, fixed.gd_n0_m3 * 1e6, fixed.waviness, fixed.bins,
                 fixed.rms_log10_residual);
    std::fprintf(log,
                 "w free:  class %c  Gd(n0) = %.5g e-6 m^3  w = %.3f  (%d bins, rms log10 "
                 "residual %.3f)\n",
                 free.road_class, free.gd_n0_m3 * 1e6, free.waviness, free.bins,
                 free.rms_log10_residual);
    if (!a->json.empty()) {
      nlohmann::json j = {{"format", "roadprof.classify"},
                          {"format_version", 1},
                          {"input", a->in},
                          {"column", t.column},
                          {"spacing_m", t.spacing},
                          {"band_cpm", {fo.n_min_cpm, fo.n_max_cpm}},
                          {"welch",
                           {{"segment_length", w.segment_length},
                            {"overlap", w.overlap},
                            {"window", rs::WindowName(w.window)},
                            {"segments", psd.segments}}},
                          {"fixed_waviness", FitJson(fixed)},
                          {"free_waviness", FitJson(free)}};
      roadprof::io::WriteJsonFile(a->json, j);
      std::fprintf(log, "wrote %s\n", a->json.c_str());
    }
  });
}

}  // namespace

ROADPROF_COMMAND(24, "classify",
                 "ISO 8608 class of a profile: Gd(n0) fitted with w = 2 and with w free",
                 SetupClassify);
