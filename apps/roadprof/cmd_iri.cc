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

namespace roadprof::cli::cmd_iri {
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

void AddIriOptions(CLI::App& app, IriArgs* a) {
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
}

namespace rr = roadprof::road;

// The profile: evenly spaced (a Track) or, if that reader refuses the
// file, unevenly spaced samples (x increasing); if both fail, the first
// reader's error is the one reported.
struct Profile {
  rr::Track t;
  rr::ProfileSamples samples;
  bool even = true;
};

Profile ReadProfile(const IriArgs& a) {
  Profile p;
  try {
    p.t = rr::ReadTrack(a.in, a.column, "x_m");
  } catch (const roadprof::InputError& first) {
    rr::MeasuredRoadOptions mo;
    mo.columns = {a.column};
    mo.columns_for_text = false;
    try {
      p.samples = rr::ReadProfileSamples(a.in, mo);
    } catch (const roadprof::InputError&) {
      throw first;
    }
    if (a.method == "astm") throw first;
    p.even = false;
    p.t.source = a.in;
    p.t.column = p.samples.left_name;
  }
  return p;
}

// IRI per segment: ASTM discrete steps, or the exact piecewise-linear
// method; a library field in an error becomes the option or column.
std::vector<rr::IriSegment> Segments(const IriArgs& a, const Profile& p, rr::IriMethod method,
                                     const rr::IriOptions& o) {
  const rr::Track& t = p.t;
  try {
    o.Validate();
    if (!p.even) return rr::ComputeIriUneven(p.samples.x_m, p.samples.left_m, o);
    return rr::ComputeIriEvenly(t.values, t.x0, t.spacing, method, o);
  } catch (const roadprof::InputError& e) {
    const std::string& f = e.where().field;
    throw roadprof::InputError(
        {a.in, 0, f == "profile" || f == "spacing" ? t.column : roadprof::cli::OptionName(f)},
        e.bare_message());
  }
}

std::string InfoLine(const IriArgs& a, const Profile& p, bool exact, const rr::IriOptions& o) {
  char info[400];
  std::snprintf(
      info, sizeof info,
      "roadprof iri of %s (%s): ASTM E1926 golden car, 80 km/h, 250 mm moving "
      "average, %g m segments%s%s",
      a.in.c_str(), p.t.column.c_str(), o.segment_m,
      std::isnan(o.step_m) ? "" : (" every " + roadprof::FormatNumber(o.step_m) + " m").c_str(),
      !exact   ? ", ASTM discrete steps"
      : p.even ? ", exact piecewise-linear method"
               : ", unevenly spaced: exact piecewise-linear method (Sroubek et al. 2021)");
  return info;
}

// The CSV to stdout, or to --out with the segments printed.
void WriteIriCsv(const IriArgs& a, const std::vector<rr::IriSegment>& segs, const std::string& info,
                 roadprof::io::OutputSet& outputs) {
  roadprof::Mat m(static_cast<long>(segs.size()), 3);
  for (size_t i = 0; i < segs.size(); ++i)
    m.row(static_cast<long>(i)) << segs[i].start_m, segs[i].end_m, segs[i].iri_m_per_km;
  const std::vector<std::string> names = {"start_m", "end_m", "iri_m_per_km"};
  if (a.out.empty() || roadprof::io::ResolveOutput(a.out).to_stdout) {
    roadprof::io::WriteCsv("-", names, m, {info});
    outputs.Commit();
  } else {
    roadprof::io::WriteCsv(a.out, names, m, {info});
    outputs.Commit();
    for (const auto& s : segs)
      std::printf("%10.2f %10.2f  IRI %.3f m/km\n", s.start_m, s.end_m, s.iri_m_per_km);
    std::printf("wrote %s\n", a.out.c_str());
  }
}

void RunIri(const IriArgs& a) {
  const rr::IriMethod method = rr::ParseIriMethod(a.method, "--method");
  roadprof::io::OutputSet outputs({{"--out", a.out.empty() ? "-" : a.out}});
  const Profile p = ReadProfile(a);
  rr::IriOptions o;
  o.segment_m = a.segment_m;
  o.start_m = a.start_m;
  o.step_m = a.step_m;
  const bool exact = !p.even || method == rr::IriMethod::kExact;
  const std::vector<rr::IriSegment> segs = Segments(a, p, method, o);
  WriteIriCsv(a, segs, InfoLine(a, p, exact, o), outputs);
}

void SetupIri(CLI::App& app) {
  auto a = std::make_shared<IriArgs>();
  AddIriOptions(app, a.get());
  app.callback([a] { RunIri(*a); });
}

}  // namespace

ROADPROF_COMMAND(26, "iri", "International Roughness Index per segment (ASTM E1926), m/km",
                 SetupIri);

}  // namespace roadprof::cli::cmd_iri
