// roadprof classify: ISO 8608 class of a profile from its Welch PSD.
#include <cstdio>
#include <functional>
#include <memory>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/json_file.h"
#include "roadprof/road/classify.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/welch.h"

namespace roadprof::cli::cmd_classify {
namespace {

struct ClassifyArgs {
  std::string in;
  std::string column = "left_m";
  std::string band = "0.1,1";
  // The Welch flags (no detrend: the mean's); segment 0: from the data.
  roadprof::signal::WelchOptions welch = [] {
    roadprof::signal::WelchOptions w;
    w.segment_length = 0;
    return w;
  }();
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

std::function<void()> AddClassifyOptions(CLI::App& app, ClassifyArgs* a) {
  app.add_option("--in", a->in, "input: road CSV (x_m,...) or two-column text 'x z' (m)")
      ->required();
  app.add_option("--column", a->column, "profile column, m (ignored for two-column text)")
      ->capture_default_str();
  app.add_option("--band", a->band, "fit band NMIN,NMAX, cycle/m")->capture_default_str();
  std::function<void()> convert = roadprof::cli::AddFlags(app, &a->welch, {"detrend"});
  app.add_option("--waviness", a->waviness, "w of the fixed-waviness fit, 1")
      ->capture_default_str();
  app.add_option("--json", a->json,
                 "also write the fits as JSON to this file (- or /dev/stdout: standard output)");
  app.footer(
      "Input limits: a regular file of at most 256 MiB; heights within +-1e4 m; x within +-1e12 m, "
      "spacing 1e-6..1e4 m.");
  return convert;
}

namespace rs = roadprof::signal;
namespace rr = roadprof::road;

// A profile's PSD and its two class fits (w fixed and w free).
struct Classification {
  rr::Track t;
  rr::ClassFitOptions fo;
  rr::ProfileClass pc;
};

// The PSD and both fits; a library field in an error becomes the option.
void Fit(const ClassifyArgs& a, Classification* c) {
  std::tie(c->fo.n_min_cpm, c->fo.n_max_cpm) = rr::ParseBand(a.band, "--band");
  c->fo.waviness = a.waviness;
  try {
    c->pc = rr::ClassifyProfile(c->t.values, c->t.spacing, a.welch, c->fo);
  } catch (const roadprof::InputError& e) {
    const std::string f = e.where().field;
    throw roadprof::InputError(
        {a.in, 0, f == "sample_rate" ? c->t.axis : roadprof::cli::OptionName(f)}, e.bare_message());
  }
}

void PrintFits(std::FILE* log, const ClassifyArgs& a, const Classification& c) {
  std::fprintf(log,
               "%s, column %s: Welch %s, segment %d samples (%g m), %d segments, band %g..%g "
               "cycle/m\n",
               a.in.c_str(), c.t.column.c_str(), rs::WindowName(c.pc.welch.window).c_str(),
               c.pc.welch.segment_length, c.pc.welch.segment_length * c.t.spacing,
               c.pc.psd.segments, c.fo.n_min_cpm, c.fo.n_max_cpm);
  for (const auto& [label, fit] :
       {std::pair<const char*, const rr::ClassFit&>{"w fixed:", c.pc.fixed},
        {"w free: ", c.pc.free}})
    std::fprintf(log,
                 "%s class %c  Gd(n0) = %.5g e-6 m^3  w = %.3f  (%d bins, rms log10 "
                 "residual %.3f)\n",
                 label, fit.road_class, fit.gd_n0_m3 * 1e6, fit.waviness, fit.bins,
                 fit.rms_log10_residual);
}

void WriteClassifyJson(const ClassifyArgs& a, const Classification& c) {
  nlohmann::json j = {{"format", "roadprof.classify"},
                      {"format_version", 1},
                      {"input", a.in},
                      {"column", c.t.column},
                      {"spacing_m", c.t.spacing},
                      {"band_cpm", {c.fo.n_min_cpm, c.fo.n_max_cpm}},
                      {"welch",
                       {{"segment_length", c.pc.welch.segment_length},
                        {"overlap", c.pc.welch.overlap},
                        {"window", rs::WindowName(c.pc.welch.window)},
                        {"segments", c.pc.psd.segments}}},
                      {"fixed_waviness", FitJson(c.pc.fixed)},
                      {"free_waviness", FitJson(c.pc.free)}};
  roadprof::io::WriteJsonFile(a.json, j);
}

void RunClassify(const ClassifyArgs& a) {
  roadprof::io::OutputSet outputs({{"--json", a.json}});
  Classification c;
  c.t = rr::ReadTrack(a.in, a.column, "x_m");
  // With the JSON on stdout, the summary goes to stderr.
  std::FILE* log = roadprof::cli::SummaryStream({a.json});
  Fit(a, &c);
  PrintFits(log, a, c);
  if (!a.json.empty()) {
    WriteClassifyJson(a, c);
    outputs.Commit();
    std::fprintf(log, "wrote %s\n", a.json.c_str());
  }
}

void SetupClassify(CLI::App& app) {
  auto a = std::make_shared<ClassifyArgs>();
  const std::function<void()> convert = AddClassifyOptions(app, a.get());
  app.callback([a, convert] {
    convert();
    RunClassify(*a);
  });
}

}  // namespace

ROADPROF_COMMAND(24, "classify",
                 "ISO 8608 class of a profile: Gd(n0) fitted with w = 2 and with w free",
                 SetupClassify);

}  // namespace roadprof::cli::cmd_classify
