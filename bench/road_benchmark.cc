// Road synthesis, class fit, IRI and measured roads in. Rerun: build/bench/bench_road
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "roadprof/road/classify.h"
#include "roadprof/road/crg.h"
#include "roadprof/road/iri.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/road/measured.h"

namespace rr = roadprof::road;

// A road of range(0) m at 0.05 m, two tracks (10 km: 200 001 samples each).
static void BM_SynthesizeRoad(benchmark::State& state) {
  rr::SynthesisOptions o;
  o.road_class = 'E';
  o.length_m = static_cast<double>(state.range(0));
  for (auto _ : state) {
    const rr::RoadProfile r = rr::SynthesizeRoad(o);
    benchmark::DoNotOptimize(r.left_m.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(o.length_m / o.spacing_m));
}
BENCHMARK(BM_SynthesizeRoad)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

// A length whose interval count has a large prime factor (Bluestein path):
// 10 000.05 m at 0.05 m = 200 001 intervals = 3 x 66 667.
static void BM_SynthesizeRoadAwkwardLength(benchmark::State& state) {
  rr::SynthesisOptions o;
  o.road_class = 'E';
  o.length_m = 10000.05;
  for (auto _ : state) {
    const rr::RoadProfile r = rr::SynthesizeRoad(o);
    benchmark::DoNotOptimize(r.left_m.data());
  }
}
BENCHMARK(BM_SynthesizeRoadAwkwardLength)->Unit(benchmark::kMillisecond);

// The track the IRI benchmarks measure: 10 km of class C at 0.05 m.
static rr::RoadProfile TenKilometresOfClassC() {
  rr::SynthesisOptions o;
  o.road_class = 'C';
  o.length_m = 10000;
  o.tracks = 1;
  return rr::SynthesizeRoad(o);
}

// IRI of a 10 km track at 0.05 m (100 m segments).
static void BM_Iri(benchmark::State& state) {
  const rr::RoadProfile r = TenKilometresOfClassC();
  for (auto _ : state) {
    const auto segs = rr::ComputeIri(r.left_m, 0.0, r.spacing_m, rr::IriOptions{});
    benchmark::DoNotOptimize(segs.data());
  }
  state.SetItemsProcessed(state.iterations() * r.size());
}
BENCHMARK(BM_Iri)->Unit(benchmark::kMillisecond);

// IRI of the same track from its positions and heights in memory, as the
// Python module's roadprof.iri calls it: the track's checks (even spacing,
// limits), then BM_Iri's work. bench/python_iri_overhead.py compares.
static void BM_IriOfSamples(benchmark::State& state) {
  const rr::RoadProfile r = TenKilometresOfClassC();
  const roadprof::Vec x = r.x_m();
  for (auto _ : state) {
    const auto segs =
        rr::IriOfSamples(x, r.left_m, rr::IriMethod::kAuto, rr::IriOptions{}, "benchmark");
    benchmark::DoNotOptimize(segs.data());
  }
  state.SetItemsProcessed(state.iterations() * r.size());
}
BENCHMARK(BM_IriOfSamples)->Unit(benchmark::kMillisecond);

// The exact piecewise-linear IRI of the same 10 km track, at its even
// positions (0) and with every position moved by up to +-40 % of a step (1).
static void BM_IriUneven(benchmark::State& state) {
  const rr::RoadProfile r = TenKilometresOfClassC();
  roadprof::Vec x = r.x_m();
  if (state.range(0) == 1)
    for (Eigen::Index i = 1; i + 1 < x.size(); ++i)
      x[i] += 0.4 * std::sin(1e3 * static_cast<double>(i)) * r.spacing_m;
  for (auto _ : state) {
    const auto segs = rr::ComputeIriUneven(x, r.left_m, rr::IriOptions{});
    benchmark::DoNotOptimize(segs.data());
  }
  state.SetItemsProcessed(state.iterations() * r.size());
}
BENCHMARK(BM_IriUneven)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Measured roads in (roadprof road --from): a 10 km profile at 0.05 m
// (200 001 samples) as a road CSV (the baseline), as "x z" text, as uneven
// text (resampled), and as OpenCRG KRBI and LDFI files.
namespace {

struct MeasuredFiles {
  std::string dir, road_csv, text, uneven, krbi, ldfi;
  MeasuredFiles() {
    dir =
        (std::filesystem::temp_directory_path() / ("roadprof_bench_" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(dir);
    rr::SynthesisOptions o;
    o.road_class = 'C';
    o.length_m = 10000;
    const rr::RoadProfile r = rr::SynthesizeRoad(o);
    road_csv = dir + "/road.csv";
    rr::WriteRoadCsv(road_csv, r);
    const roadprof::Vec x = r.x_m();
    std::string t, u;
    char buf[80];
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.10g %.10g\n", x[i], r.left_m[i]);
      t += buf;
      // Uneven: every position moved by up to +-40 % of a step (seeded, fixed).
      const double jitter = 0.4 * std::sin(1e3 * static_cast<double>(i));
      std::snprintf(buf, sizeof buf, "%.10g %.10g\n",
                    x[i] + (i > 0 && i + 1 < r.size() ? jitter * r.spacing_m : 0.0), r.left_m[i]);
      u += buf;
    }
    text = dir + "/road.txt";
    std::ofstream(text) << t;
    uneven = dir + "/uneven.txt";
    std::ofstream(uneven) << u;
    rr::CrgWriteOptions c;
    c.format = rr::CrgFormat::kKrbi;
    krbi = dir + "/road_krbi.crg";
    rr::WriteCrg(krbi, r, c);
    c.format = rr::CrgFormat::kLdfi;
    ldfi = dir + "/road_ldfi.crg";
    rr::WriteCrg(ldfi, r, c);
  }
  ~MeasuredFiles() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

const MeasuredFiles& Files() {
  static const MeasuredFiles f;
  return f;
}

}  // namespace

static void BM_ReadRoadCsv10km(benchmark::State& state) {
  const MeasuredFiles& f = Files();
  for (auto _ : state) {
    const rr::RoadProfile r = rr::ReadRoadCsv(f.road_csv);
    benchmark::DoNotOptimize(r.left_m.data());
  }
}
BENCHMARK(BM_ReadRoadCsv10km)->Unit(benchmark::kMillisecond);

static void BM_ReadMeasured10km(benchmark::State& state) {
  const MeasuredFiles& f = Files();
  const std::string* paths[] = {&f.text, &f.uneven, &f.krbi, &f.ldfi};
  const std::string& path = *paths[state.range(0)];
  rr::MeasuredRoadOptions o;
  if (state.range(0) == 1) o.spacing_m = 0.05;
  for (auto _ : state) {
    const rr::RoadProfile r = rr::ReadMeasuredRoad(path, o);
    benchmark::DoNotOptimize(r.left_m.data());
  }
  state.SetLabel(state.range(0) == 0   ? "x z text"
                 : state.range(0) == 1 ? "uneven x z text, resampled"
                 : state.range(0) == 2 ? "OpenCRG KRBI"
                                       : "OpenCRG LDFI");
}
BENCHMARK(BM_ReadMeasured10km)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
