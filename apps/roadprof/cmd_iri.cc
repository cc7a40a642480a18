// roadprof iri: International Roughness Index per segment (ASTM E1926), on
// evenly or unevenly spaced profiles.
#include <cmath>
#include <cstdio>
#include <memory>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/iri.h"
#include "roadprof/road/measured.h"
#include "roadprof/road/track_file.h"

namespace {

struct IriArgs {
  std::string in;
  std::string column = "left_m";
  double segment_m = 100.0;
  double start_m = NAN;
  double step_m = NAN;
  std::string method = "auto";
  std::string out;
};

void SetupIri(CLI::App& app) {
  auto a = std::make_shared<IriArgs>();
  app.add_option("--in", a->in, "input: two-column text 'x z' (m) or road CSV (x_m,...)")
      ->required();
  app.add_option("--column", a->column, "profile column of a CSV, m (ignored for 'x z' text)")
      ->capture_default_str();
  app.add_option("--segment", a->segment_m,
                 "segment length, m (at least the sample spacing; at most 1e6 segments)")
      ->capture_default_str();
  app.add_option("--start", a->start_m, "start of the first segment, m (default: first sample)");
  app.add_option("--step", a->step_m,
                 "distance between segment starts, m (default: the segment length, consecutive "
                 "segments; shorter: overlapping segments)");
  app.add_option("--method", a->method,
                 "auto: ASTM E1926 on evenly spaced profiles, exact piecewise-linear (Sroubek, "
                 "Sorel, Zak 2021) on unevenly spaced ones; astm; exact (on any profile)")
      ->capture_default_str();
  app.add_option("--out", a->out,
                 "output CSV start_m,end_m,iri_m_per_km; default (or -): standard output");
  app.footer(
      "Input limits: a regular file of at most 256 MiB; heights within +-1e4 m; x within +-1e12 m, "
      "spacing 1e-6..1e4 m.");
  app.callback([a] {
    namespace rr = roadprof::road;
    if (a->method != "auto" && a->method != "astm" && a->method != "exact")
      throw roadprof::InputError({"", 0, "--method"}, "expected auto, astm or exact, got " +
                                                          roadprof::QuoteForMessage(a->method));
    // An evenly spaced profile is read as before; a file that reader refuses
    // is tried as an unevenly spaced one (x increasing), and if that fails
    // too, the first reader's error is the one reported.
    rr::Track t;
    rr::ProfileSamples samples;
    bool even = true;
    try {
      t = rr::ReadTrack(a->in, a->column, "x_m");
    } catch (const roadprof::InputError& first) {
      rr::MeasuredRoadOptions mo;
      mo.columns = {a->column};
      mo.columns_for_text = false;
      try {
        samples = rr::ReadProfileSamples(a->in, mo);
      } catch (const roadprof::InputError&) {
        throw first;
      }
      if (a->method == "astm") throw first;
      even = false;
      t.source = a->in;
      t.column = samples.left_name;
    }
    rr::IriOptions o;
    o.segment_m = a->segment_m;
    o.start_m = a->start_m;
    o.step_m = a->step_m;
    const bool exact = !even || a->method == "exact";
    std::vector<rr::IriSegment> segs;
    try {
      o.Validate();
      if (!exact) {
        segs = rr::ComputeIri(t.values, t.x0, t.spacing, o);
      } else if (even) {
        const roadprof::Vec x =
            (roadprof::Vec::LinSpaced(t.values.size(), 0.0,
                                      static_cast<double>(t.values.size() - 1)) *
             t.spacing)
                .array() +
            t.x0;
        segs = rr::ComputeIriUneven(x, t.values, o);
      } else {
        segs = rr::ComputeIriUneven(samples.x_m, samples.left_m, o);
      }
    } catch (const roadprof::InputError& e) {
      const std::string& f = e.where().field;
      throw roadprof::InputError(
          {a->in, 0, f == "profile" || f == "spacing" ? t.column : roadprof::cli::OptionName(f)},
          e.bare_message());
    }
    roadprof::Mat m(static_cast<long>(segs.size()), 3);
    for (size_t i = 0; i < segs.size(); ++i)
      m.row(static_cast<long>(i)) << segs[i].start_m, segs[i].end_m, segs[i].iri_m_per_km;
    char info[400];
    std::snprintf(
        info, sizeof info,
        "roadprof iri of %s (%s): ASTM E1926 golden car, 80 km/h, 250 mm moving "
        "average, %g m segments%s%s",
        a->in.c_str(), t.column.c_str(), o.segment_m,
        std::isnan(o.step_m) ? "" : (" every " + roadprof::FormatNumber(o.step_m) + " m").c_str(),
        !exact ? ", ASTM discrete steps"
        : even ? ", exact piecewise-linear method"
               : ", unevenly spaced: exact piecewise-linear method (Sroubek et al. 2021)");
    const std::vector<std::string> names = {"start_m", "end_m", "iri_m_per_km"};
    if (a->out.empty() || roadprof::io::ResolveOutput(a->out).to_stdout) {
      roadprof::io::WriteCsv("-", names, m, {info});
    } else {
      roadprof::io::WriteCsv(a->out, names, m, {info});
      for (const auto& s : segs)
        std::printf("%10.2f %10.2f  IRI %.3f m/km\n", s.start_m, s.end_m, s.iri_m_per_km);
      std::printf("wrote %s\n", a->out.c_str());
    }
  });
}

}  // namespace

ROADPROF_COMMAND(26, "iri", "International Roughness Index per segment (ASTM E1926), m/km",
                 SetupIri);
