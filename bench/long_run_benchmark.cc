// Long survey runs: the Kalman smoother and the field network on a
// changing-speed drive (8-30 m/s, ramps of about 1 m/s^2) at 200 Hz, of
// 20 km and 100 km. Run: build/bench/bench_long_run (--benchmark_filter=
// Kalman or Field). The run is a 5 km simulated drive (jeep, class C)
// repeated end to end (x continued, the speed profile returns to its start
// speed, so the seams are a change of road, not of speed): the estimators'
// cost does not depend on the road. Counters: km of road per second (one
// core: both estimators are single-threaded), and the process's peak
// resident memory while estimating, with the run already in memory
// (`peak_MiB`; the peak is reset before each estimate, through
// /proc/self/clear_refs) and its growth over the resident size before
// (`estimator_MiB`: what the estimate itself holds).
#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include "bench/long_run_tile.h"
#include "roadprof/field/field_model.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/simulate.h"

namespace {

using namespace roadprof;

// VmRSS or VmHWM of this process, MiB.
double StatusMiB(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) / 1024;
  return 0;
}

void ResetPeak() { std::ofstream("/proc/self/clear_refs") << "5"; }

// The 5 km tile (long_run_tile.h), simulated once.
const vehicle::Run& Tile() {
  static const vehicle::Run tile = bench::LongRunTile();
  return tile;
}

// `length_m` of road from tiles end to end.
vehicle::Run LongRun(double length_m) {
  const vehicle::Run& t = Tile();
  const long m = t.t_s.size();
  const double span = t.x_m(m - 1) - t.x_m(0) + t.speed_m_per_s(m - 1) / 200;
  const long tiles = static_cast<long>(std::ceil(length_m / span));
  vehicle::Run r;
  r.t_s.resize(m * tiles);
  r.x_m.resize(m * tiles);
  r.speed_m_per_s.resize(m * tiles);
  r.acc.resize(m * tiles, 7);
  for (long i = 0; i < tiles; ++i) {
    r.x_m.segment(i * m, m) = t.x_m.array() + static_cast<double>(i) * span;
    r.speed_m_per_s.segment(i * m, m) = t.speed_m_per_s;
    r.acc.middleRows(i * m, m) = t.acc;
  }
  for (long k = 0; k < m * tiles; ++k) r.t_s(k) = static_cast<double>(k) / 200;
  return r;
}

void Report(benchmark::State& state, const vehicle::Run& run, double rss_before) {
  const double km = (run.x_m(run.x_m.size() - 1) - run.x_m(0)) / 1000;
  state.counters["km_per_s"] =
      benchmark::Counter(km * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["samples"] = static_cast<double>(run.t_s.size());
  state.counters["peak_MiB"] = StatusMiB("VmHWM");
  state.counters["estimator_MiB"] = StatusMiB("VmHWM") - rss_before;
}

void BM_KalmanLongRun(benchmark::State& state) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  const vehicle::Run run = LongRun(static_cast<double>(state.range(0)));
  kalman::RoadSmootherOptions o;
  const double before = StatusMiB("VmRSS");
  ResetPeak();
  for (auto _ : state) {
    const kalman::RoadEstimate e =
        kalman::EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200.0, o);
    benchmark::DoNotOptimize(e.road_m.data());
  }
  Report(state, run, before);
}
BENCHMARK(BM_KalmanLongRun)
    ->Arg(20000)
    ->Arg(100000)
    ->ArgName("length_m")
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

// Cost per sample at a constant and a changing speed, on the whole-run
// path (time-varying filter; what a run of at most window_samples takes)
// and on the windowed one (steady gains per speed bin), over the 5 km tile.
// Args: changing speed (0: the tile's mean speed throughout), windowed.
void BM_KalmanPerSample(benchmark::State& state) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  const vehicle::Run& t = Tile();
  const Vec v =
      state.range(0) ? t.speed_m_per_s : Vec::Constant(t.t_s.size(), t.speed_m_per_s.mean());
  kalman::RoadSmootherOptions o;
  o.force_windowed = state.range(1) != 0;
  o.tie_front_rear = false;
  for (auto _ : state) {
    const kalman::RoadEstimate e = kalman::EstimateRoad(p, t.acc, v, Vec(), 200.0, o);
    benchmark::DoNotOptimize(e.road_m.data());
  }
  state.SetItemsProcessed(state.iterations() * t.t_s.size());
}
BENCHMARK(BM_KalmanPerSample)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->ArgNames({"changing", "windowed"})
    ->Unit(benchmark::kMillisecond);

// A field model of the field study's shape (8 tanh, delays -10:5:10 grid
// samples), its weights from one epoch: the cost is the shape's.
const field::FieldModel& Model() {
  static const field::FieldModel model = [] {
    const vehicle::Run& t = Tile();
    field::FieldTrainOptions o;
    o.narx.hidden = {8};
    o.narx.input_delays = {-10, -5, 0, 5, 10};
    o.narx.feedback_delays = {};
    o.narx.epochs = 1;
    vehicle::Run a = t;
    a.road = t.road;
    return field::TrainField({&a}, {"tile"}, o).model;
  }();
  return model;
}

void BM_FieldLongRun(benchmark::State& state) {
  const field::FieldModel& m = Model();
  const vehicle::Run run = LongRun(static_cast<double>(state.range(0)));
  const double before = StatusMiB("VmRSS");
  ResetPeak();
  for (auto _ : state) {
    const field::FieldEstimate e = field::EstimateField(m, run, "run");
    benchmark::DoNotOptimize(e.road_m.data());
  }
  Report(state, run, before);
}
BENCHMARK(BM_FieldLongRun)
    ->Arg(20000)
    ->Arg(100000)
    ->ArgName("length_m")
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

namespace {

// One speed bin's discrete model (Van Loan's matrix exponential), the part
// of a bin's cost that the whole-run path pays too.
void BM_DiscretiseOneSpeed(benchmark::State& state) {
  const roadprof::vehicle::VehicleParams p = roadprof::vehicle::DefaultJeep();
  roadprof::kalman::RoadSmootherOptions o;
  double v = 8;
  for (auto _ : state) {
    const roadprof::kalman::DiscreteModel m = roadprof::kalman::Discretise(p, o, v, 1.0 / 200);
    benchmark::DoNotOptimize(m.F.data());
    v = v < 30 ? v + 0.05 : 8;
  }
}
BENCHMARK(BM_DiscretiseOneSpeed)->Unit(benchmark::kMillisecond);

}  // namespace
