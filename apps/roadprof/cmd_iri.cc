// roadprof iri: International Roughness Index per segment (ASTM E1926).
#include <cmath>
#include <cstdio>
#include <memory>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/iri.h"
#include "roadprof/road/track_file.h"

namespace {

struct IriArgs {
  std::string in;
  std::string column = "left_m";
  double segment_m = 100.0;
  double start_m = NAN;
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
  app.add_option("--out", a->out,
                 "output CSV start_m,end_m,iri_m_per_km; default (or -): standard output");
  app.footer(
      "Input limits: a regular file of at most 256 MiB; heights within +-1e4 m; x within +-1e12 m, "
      "spacing 1e-6..1e4 m.");
  app.callback([a] {
    namespace rr = roadprof::road;
    const rr::Track t = rr::ReadTrack(a->in, a->column, "x_m");
    rr::IriOptions o;
    o.segment_m = a->segment_m;
    o.start_m = a->start_m;
    std::vector<rr::IriSegment> segs;
    try {
      o.Validate();
      segs = rr::ComputeIri(t.values, t.x0, t.spacing, o);
    } catch (const roadprof::InputError& e) {
      const std::string& f = e.where().field;
      throw roadprof::InputError(
          {a->in, 0, f == "profile" || f == "spacing" ? t.column : roadprof::cli::OptionName(f)},
          e.bare_message());
    }
    roadprof::Mat m(static_cast<long>(segs.size()), 3);
    for (size_t i = 0; i < segs.size(); ++i)
      m.row(static_cast<long>(i)) << segs[i].start_m, segs[i].end_m, segs[i].iri_m_per_km;
    char info[200];
    std::snprintf(info, sizeof info,
                  "roadprof iri of %s (%s): ASTM E1926 golden car, 80 km/h, 250 mm moving "
                  "average, %g m segments",
                  a->in.c_str(), t.column.c_str(), o.segment_m);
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
