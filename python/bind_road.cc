// Roads and profile analysis: the Road type, synthesis, measured roads, IRI,
// Welch PSD and the ISO 8608 class (what `roadprof road`, `iri`, `psd` and
// `classify` call).
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "python/bind.h"
#include "roadprof/io/fields.h"
#include "roadprof/road/classify.h"
#include "roadprof/road/iri.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/road/measured.h"
#include "roadprof/road/track_file.h"
#include "roadprof/signal/welch.h"

namespace roadprof::python {
namespace {

namespace rr = roadprof::road;
using namespace pybind11::literals;

rr::RoadProfile MakeRoad(const py::handle& left, const py::handle& right, double spacing_m,
                         double x0_m) {
  rr::RoadProfile r;
  r.left_m = ToVec(left, "left_m");
  r.right_m = right.is_none() ? r.left_m : ToVec(right, "right_m");
  r.spacing_m = spacing_m;
  r.x0_m = x0_m;
  Require(r.right_m.size() == r.left_m.size(), "right_m", "needs as many samples as left_m");
  Require(r.size() >= 2, "left_m", "needs at least two samples");
  rr::RequireRoadLimits(r, "Road");
  return r;
}

rr::RoadProfile Synthesize(std::optional<std::string> iso_class, std::optional<double> gd_n0_m3,
                           double length_m, double spacing_m, std::pair<double, double> band,
                           double waviness, int tracks, double coherence_cycle_per_m,
                           const std::string& amplitudes, std::uint64_t seed, double x0_m) {
  rr::SynthesisOptions o;
  o.road_class = '\0';
  return RenamingFields(
      {{"class", "iso_class"},
       {"band_min_cycle_per_m", "band"},
       {"band_max_cycle_per_m", "band"},
       {"amplitudes", "amplitudes"}},
      [&] {
        if (gd_n0_m3) {
          Require(!iso_class, "gd_n0_m3", "give iso_class or gd_n0_m3, not both");
          Require(*gd_n0_m3 > 0, "gd_n0_m3", "must be positive (m^3)");
          o.gd_n0_m3 = *gd_n0_m3;
        } else if (iso_class) {
          o.road_class = rr::ParseIsoClass(*iso_class, "class");
        } else {
          throw InputError({"", 0, "iso_class"}, "give iso_class A..H or gd_n0_m3");
        }
        o.length_m = length_m;
        o.spacing_m = spacing_m;
        std::tie(o.n_min_cpm, o.n_max_cpm) = band;
        o.waviness = waviness;
        o.tracks = tracks;
        o.coherence_n_cpm = coherence_cycle_per_m;
        o.amplitudes = rr::ParseAmplitudes(amplitudes);
        o.seed = seed;
        o.x0_m = x0_m;
        o.Validate();
        return WithoutGil([&] { return rr::SynthesizeRoad(o); });
      });
}

rr::RoadProfile ReadRoad(const std::string& path, std::pair<double, double> offsets,
                         std::optional<double> spacing_m, const std::string& detrend,
                         std::optional<std::vector<std::string>> columns, double right_shift_m) {
  return RenamingFields(
      {{"spacing", "spacing_m"}, {"right_shift", "right_shift_m"}, {"column", "columns"}}, [&] {
        rr::MeasuredRoadOptions m;
        if (spacing_m) m.spacing_m = *spacing_m;
        std::tie(m.left_offset_m, m.right_offset_m) = offsets;
        m.detrend = signal::ParseDetrend(detrend, "detrend");
        m.right_shift_m = right_shift_m;
        if (columns) m.columns = *columns;
        return WithoutGil([&] { return rr::ReadMeasuredRoad(path, m); });
      });
}

py::dict Iri(const py::handle& x, const py::handle& z, double segment_m,
             std::optional<double> start_m, std::optional<double> step_m,
             const std::string& method) {
  rr::IriOptions o;
  o.segment_m = segment_m;
  if (start_m) o.start_m = *start_m;
  if (step_m) o.step_m = *step_m;
  const std::vector<rr::IriSegment> segs =
      RenamingFields({{"segment", "segment_m"}, {"start", "start_m"}, {"step", "step_m"}}, [&] {
        const rr::IriMethod m = rr::ParseIriMethod(method, "method");
        const Vec xv = ToVec(x, "x_m");
        const Vec zv = ToVec(z, "z_m");
        return WithoutGil([&] { return rr::IriOfSamples(xv, zv, m, o, "iri"); });
      });
  Vec start(static_cast<Eigen::Index>(segs.size())), end(start.size()), iri(start.size());
  for (size_t i = 0; i < segs.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    start[k] = segs[i].start_m;
    end[k] = segs[i].end_m;
    iri[k] = segs[i].iri_m_per_km;
  }
  return py::dict("start_m"_a = start, "end_m"_a = end, "iri_m_per_km"_a = iri);
}

// An evenly spaced track from arrays, checked as the file readers check one.
rr::Track TrackOf(const py::handle& x, const py::handle& z, const std::string& axis,
                  const std::string& source) {
  const Vec xv = ToVec(x, axis);
  const Vec zv = ToVec(z, "z");
  Require(xv.size() == zv.size(), "z", "needs one value per sample of " + axis);
  Require(xv.size() >= 2, axis, "needs at least two samples");
  return rr::MakeTrack(xv, zv, source, axis, "z");
}

signal::WelchOptions WelchOf(const py::kwargs& kwargs, const std::string& source) {
  signal::WelchOptions w;
  w.segment_length = 0;  // from the data
  io::ReadJsonFields(KwargsJson(kwargs), source, &w, io::kEverywhere);
  return w;
}

py::tuple WelchPsd(const py::handle& x, const py::handle& z, const std::string& axis,
                   const py::kwargs& kwargs) {
  Require(axis == "x_m" || axis == "t_s", "axis", "must be x_m (distance) or t_s (time)");
  const rr::Track t = TrackOf(x, z, axis, "welch_psd");
  signal::WelchOptions w = WelchOf(kwargs, "welch_psd");
  if (w.segment_length == 0) w.segment_length = signal::DefaultSegmentLength(t.values.size());
  const signal::Spectrum s =
      WithoutGil([&] { return signal::WelchPsd(t.values, 1.0 / t.spacing, w); });
  return py::make_tuple(s.frequency, s.density);
}

py::dict FitDict(const rr::ClassFit& f) {
  return py::dict("gd_n0_m3"_a = f.gd_n0_m3, "gd_n0_1e-6_m3"_a = f.gd_n0_m3 * 1e6,
                  "waviness"_a = f.waviness, "waviness_fitted"_a = f.waviness_fitted,
                  "class"_a = std::string(1, f.road_class), "bins"_a = f.bins,
                  "n_min_cpm"_a = f.n_min_cpm, "n_max_cpm"_a = f.n_max_cpm,
                  "rms_log10_residual"_a = f.rms_log10_residual);
}

py::dict Classify(const py::handle& x, const py::handle& z, std::pair<double, double> band,
                  double waviness, const py::kwargs& kwargs) {
  const rr::Track t = TrackOf(x, z, "x_m", "classify");
  const signal::WelchOptions w = WelchOf(kwargs, "classify");
  rr::ClassFitOptions fo;
  std::tie(fo.n_min_cpm, fo.n_max_cpm) = band;
  fo.waviness = waviness;
  const rr::ProfileClass c = RenamingFields({{"n_min", "band"}, {"n_max", "band"}}, [&] {
    return WithoutGil([&] { return rr::ClassifyProfile(t.values, t.spacing, w, fo); });
  });
  py::dict welch("segment_length"_a = c.welch.segment_length, "overlap"_a = c.welch.overlap,
                 "window"_a = signal::WindowName(c.welch.window), "segments"_a = c.psd.segments);
  return py::dict("class"_a = std::string(1, c.fixed.road_class), "gd_n0_m3"_a = c.fixed.gd_n0_m3,
                  "spacing_m"_a = t.spacing,
                  "band_cpm"_a = py::make_tuple(fo.n_min_cpm, fo.n_max_cpm), "welch"_a = welch,
                  "fixed_waviness"_a = FitDict(c.fixed), "free_waviness"_a = FitDict(c.free));
}

}  // namespace

void BindRoad(py::module_& m) {
  py::class_<rr::RoadProfile>(m, "Road",
                              "A road: two evenly spaced wheel tracks (left, right) over "
                              "distance, heights in m.")
      .def(py::init(&MakeRoad), "left_m"_a, "right_m"_a = py::none(), "spacing_m"_a = 0.05,
           "x0_m"_a = 0.0,
           "A road from its tracks (numpy arrays, m; right_m None: the same as left_m), "
           "checked against roadprof's road limits.")
      .def_property_readonly("x_m", &rr::RoadProfile::x_m, "Sample positions, m.")
      .def_readonly("left_m", &rr::RoadProfile::left_m, "Left-track heights, m.")
      .def_readonly("right_m", &rr::RoadProfile::right_m, "Right-track heights, m.")
      .def_readonly("spacing_m", &rr::RoadProfile::spacing_m, "Sample spacing, m.")
      .def_readonly("x0_m", &rr::RoadProfile::x0_m, "Position of the first sample, m.")
      .def_property_readonly("length_m", &rr::RoadProfile::length_m, "Last x - first x, m.")
      .def("__len__", &rr::RoadProfile::size)
      .def(
          "write_csv",
          [](const rr::RoadProfile& r, const std::string& path) {
            WithoutGil([&] {
              rr::WriteRoadCsv(path, r, {"roadprof (Python): Road.write_csv"});
              return 0;
            });
          },
          "path"_a, "Writes the road CSV x_m,left_m,right_m (atomically, as `roadprof road`).")
      .def("__repr__", [](const rr::RoadProfile& r) {
        return "<roadprof.Road " + std::to_string(r.size()) + " samples, " + FormatNumber(r.x0_m) +
               ".." + FormatNumber(r.end_m()) + " m every " + FormatNumber(r.spacing_m) + " m>";
      });

  m.def("synthesize_road", &Synthesize, "iso_class"_a = py::none(), py::kw_only(),
        "gd_n0_m3"_a = py::none(), "length_m"_a = 1000.0, "spacing_m"_a = 0.05,
        "band"_a = std::pair<double, double>(0.01, 10.0), "waviness"_a = 2.0, "tracks"_a = 2,
        "coherence_cycle_per_m"_a = 0.0, "amplitudes"_a = "random", "seed"_a = 1, "x0_m"_a = 0.0,
        "An ISO 8608 random road (`roadprof road --class ...`): Gd(n0) from iso_class 'A'..'H' "
        "or gd_n0_m3 (m^3), over band (NMIN, NMAX) cycle/m; tracks 1 (right = left) or 2, "
        "coherence_cycle_per_m 0 for independent tracks; amplitudes 'random' or 'fixed'; the "
        "same seed gives the same road, bit for bit.");
  m.def("read_road", &ReadRoad, "path"_a, py::kw_only(),
        "offsets"_a = std::pair<double, double>(0.725, -0.725), "spacing_m"_a = py::none(),
        "detrend"_a = "none", "columns"_a = py::none(), "right_shift_m"_a = 0.0,
        "A measured road (`roadprof road --from`): headerless text 'x z' or 'x left right', a "
        "CSV with x_m (columns: [LEFT, RIGHT]) or an OpenCRG file (offsets: the tracks' lateral "
        "positions VL, VR, m), resampled to spacing_m (None: the source's if even, else 0.05 "
        "m); detrend 'none', 'mean' or 'linear'; right_shift_m for one-track sources.");
  m.def("iri", &Iri, "x_m"_a, "z_m"_a, "segment_m"_a = 100.0, py::kw_only(),
        "start_m"_a = py::none(), "step_m"_a = py::none(), "method"_a = "auto",
        "IRI per segment (`roadprof iri`, ASTM E1926), m/km: a dict of arrays start_m, end_m, "
        "iri_m_per_km. x_m increasing (evenly spaced: ASTM steps; uneven: the exact "
        "piecewise-linear method); method 'auto', 'astm' or 'exact'; segments start at start_m "
        "(None: the first sample) every step_m (None: segment_m).");
  m.def("welch_psd", &WelchPsd, "x_m"_a, "z_m"_a, py::kw_only(), "axis"_a = "x_m",
        "Welch PSD (`roadprof psd`) of evenly spaced samples: returns (frequency, density), "
        "cycle/m and m^3 for a profile (axis 'x_m'), Hz and unit^2/Hz for a time series "
        "(axis 't_s'). Keywords as the command's flags: segment (samples, 0: from the data), "
        "overlap, window ('hann', 'hamming', 'rectangular'), detrend ('none', 'mean', "
        "'linear').");
  m.def("classify", &Classify, "x_m"_a, "z_m"_a, py::kw_only(),
        "band"_a = std::pair<double, double>(0.1, 1.0), "waviness"_a = 2.0,
        "ISO 8608 class of an evenly spaced profile (`roadprof classify`): Gd(n0) fitted to its "
        "Welch PSD over band (cycle/m) with w fixed at waviness and with w free. Returns a dict: "
        "class and gd_n0_m3 of the fixed-w fit, spacing_m, band_cpm, welch, fixed_waviness and "
        "free_waviness (the fits, as `classify --json` writes them). Welch keywords as for "
        "welch_psd.");
}

}  // namespace roadprof::python
