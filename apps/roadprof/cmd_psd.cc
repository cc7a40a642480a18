// roadprof psd: Welch PSD of one or more columns, CSV and an optional figure.
#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>

#include "apps/roadprof/command.h"
#include "apps/roadprof/flags.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/plot/figure.h"
#include "roadprof/plot/iso_bands.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/welch.h"

namespace roadprof::cli::cmd_psd {
namespace {

struct PsdArgs {
  std::string in;
  std::string columns = "left_m";
  std::string axis;
  // The Welch flags; segment 0: from the data (DefaultSegmentLength).
  roadprof::signal::WelchOptions welch = [] {
    roadprof::signal::WelchOptions w;
    w.segment_length = 0;
    return w;
  }();
  std::string out;
  std::string plot;
  std::string title;
  std::string plot_band;
};

std::vector<std::string> SplitNames(const std::string& s) {
  std::vector<std::string> names;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) names.push_back(item);
  return names;
}

std::function<void()> AddPsdOptions(CLI::App& app, PsdArgs* a) {
  app.add_option("--in", a->in, "input: roadprof CSV, or headerless two-column text 'x z' (m)")
      ->required();
  app.add_option("--column", a->columns,
                 "column(s) to analyse, comma separated (unit u; ignored for two-column text)")
      ->capture_default_str();
  app.add_option("--axis", a->axis,
                 "evenly spaced axis column: x_m (spatial PSD, cycle/m, u^2 m) or t_s (Hz, "
                 "u^2/Hz); default: x_m if present, else t_s");
  std::function<void()> convert = roadprof::cli::AddFlags(app, &a->welch);
  app.add_option("--out", a->out,
                 "output CSV: n_cpm (or f_hz) then psd_<column> (m^3, or u^2/Hz); default: stdout "
                 "unless --plot is given; - or /dev/stdout: standard output");
  app.footer(
      "Input limits: a regular file of at most 256 MiB; profile heights (x_m axis) within +-1e4 m, "
      "other columns within +-1e100; axis within +-1e12, spacing 1e-6..1e4 m or 1e-9..1e6 s.");
  app.add_option("--plot", a->plot,
                 "figure FILE.png or FILE.svg: log-log PSD (with ISO 8608 class bands if spatial)");
  app.add_option("--plot-band", a->plot_band,
                 "frequency range NMIN,NMAX of the figure, cycle/m or Hz; default: all bins");
  app.add_option("--title", a->title,
                 "figure title (gnuplot enhanced text); default: the input file name");
  return convert;
}

namespace rs = roadprof::signal;

rs::WelchOptions WelchOptionsOf(const PsdArgs& a, const roadprof::road::Track& t0) {
  rs::WelchOptions w = a.welch;
  if (w.segment_length == 0) w.segment_length = rs::DefaultSegmentLength(t0.values.size());
  return w;
}

// The PSD of every track; a library field in an error becomes the option.
std::vector<rs::Spectrum> Spectra(const PsdArgs& a,
                                  const std::vector<roadprof::road::Track>& tracks,
                                  const rs::WelchOptions& w) {
  const auto& t0 = tracks.front();
  std::vector<rs::Spectrum> spectra;
  try {
    for (const auto& t : tracks) spectra.push_back(rs::WelchPsd(t.values, 1.0 / t.spacing, w));
  } catch (const roadprof::InputError& e) {
    const std::string f = e.where().field;
    throw roadprof::InputError(
        {a.in, 0, f == "sample_rate" ? t0.axis : roadprof::cli::OptionName(f)}, e.bare_message());
  }
  for (size_t i = 0; i < spectra.size(); ++i)
    if (!spectra[i].density.allFinite())
      throw roadprof::InputError({a.in, 0, tracks[i].column},
                                 "the PSD overflowed: the column's values are too large");
  return spectra;
}

// The comment line of the CSV: how the PSD was estimated.
std::string InfoLine(const PsdArgs& a, const roadprof::road::Track& t0, const rs::WelchOptions& w,
                     const rs::Spectrum& s0) {
  const bool spatial = t0.spatial;
  char info[300];
  std::snprintf(info, sizeof info,
                "roadprof psd of %s: Welch, %s window, segment %d samples (%g %s), overlap %g, "
                "detrend %s, %d segments; PSD in %s",
                a.in.c_str(), rs::WindowName(w.window).c_str(), w.segment_length,
                w.segment_length * t0.spacing, spatial ? "m" : "s", w.overlap,
                rs::DetrendName(w.detrend).c_str(), s0.segments,
                spatial ? "m^3 for heights in m (u^2 per cycle/m)" : "u^2/Hz");
  return info;
}

// The log-log figure of every spectrum (ISO 8608 bands when spatial).
void WritePsdFigure(const PsdArgs& a, const std::vector<roadprof::road::Track>& tracks,
                    const std::vector<rs::Spectrum>& spectra) {
  const bool spatial = tracks.front().spatial;
  roadprof::plot::Figure fig;
  fig.width_px = 1000;
  fig.height_px = 700;
  roadprof::plot::Axes* ax;
  const std::string title = a.title.empty() ? roadprof::plot::Literal(a.in) : a.title;
  if (spatial) {
    ax = &roadprof::plot::AddPsdPanel(fig, title);
  } else {
    ax = &fig.AddPanel();
    ax->title = title;
    ax->x_label = "Frequency f (Hz)";
    ax->y_label = "PSD (unit^2/Hz)";
    ax->x_scale = ax->y_scale = roadprof::plot::Scale::kLog;
  }
  if (!a.plot_band.empty()) ax->x_range = roadprof::road::ParseBand(a.plot_band, "--plot-band");
  for (size_t i = 0; i < spectra.size(); ++i) {
    const long bins = spectra[i].size() - 1;  // drop DC (log axis)
    ax->Add(spectra[i].frequency.tail(bins), spectra[i].density.tail(bins),
            roadprof::plot::Literal(tracks[i].column));
  }
  if (spatial) roadprof::plot::AddIsoClassBands(*ax);
  roadprof::plot::SaveFigure(fig, a.plot);
}

// The CSV goes to --out, or to stdout when neither --out nor --plot is given.
std::string CsvPath(const PsdArgs& a) { return a.out.empty() && a.plot.empty() ? "-" : a.out; }

// The messages once the outputs are written, on stderr when a result is on stdout.
void PrintPsdLog(const PsdArgs& a, long long bins, const std::string& info) {
  std::FILE* log = roadprof::cli::SummaryStream({CsvPath(a), a.plot});
  if (!a.out.empty())
    std::fprintf(log, "%s\nwrote %s (%lld bins)\n", info.c_str(), a.out.c_str(), bins);
  else if (!a.plot.empty())
    std::fprintf(log, "%s\n", info.c_str());
  if (!a.plot.empty()) std::fprintf(log, "wrote %s\n", a.plot.c_str());
}

void RunPsd(const PsdArgs& a) {
  roadprof::io::OutputSet outputs({{"--out", CsvPath(a)}, {"--plot", a.plot}});
  const std::vector<std::string> columns = SplitNames(a.columns);
  if (columns.empty()) throw roadprof::InputError({"", 0, "--column"}, "no column given");
  std::vector<roadprof::road::Track> tracks;
  for (const auto& c : columns) tracks.push_back(roadprof::road::ReadTrack(a.in, c, a.axis));
  const auto& t0 = tracks.front();
  const rs::WelchOptions w = WelchOptionsOf(a, t0);
  const std::vector<rs::Spectrum> spectra = Spectra(a, tracks, w);
  std::vector<std::string> names = {t0.spatial ? "n_cpm" : "f_hz"};
  roadprof::Mat m(spectra[0].size(), 1 + static_cast<long>(spectra.size()));
  m.col(0) = spectra[0].frequency;
  for (size_t i = 0; i < spectra.size(); ++i) {
    names.push_back("psd_" + tracks[i].column);
    m.col(1 + static_cast<long>(i)) = spectra[i].density;
  }
  const std::string info = InfoLine(a, t0, w, spectra[0]);
  if (!a.plot.empty()) WritePsdFigure(a, tracks, spectra);
  if (!CsvPath(a).empty()) roadprof::io::WriteCsv(CsvPath(a), names, m, {info});
  outputs.Commit();
  PrintPsdLog(a, static_cast<long long>(m.rows()), info);
}

void SetupPsd(CLI::App& app) {
  auto a = std::make_shared<PsdArgs>();
  const std::function<void()> convert = AddPsdOptions(app, a.get());
  app.callback([a, convert] {
    convert();
    RunPsd(*a);
  });
}

}  // namespace

ROADPROF_COMMAND(22, "psd", "Welch PSD of profile (cycle/m, m^3) or time-series (Hz) columns",
                 SetupPsd);

}  // namespace roadprof::cli::cmd_psd
