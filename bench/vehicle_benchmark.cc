// Speed of the vehicle simulation: the default jeep over a random rough road
// (1000 m at 30 m/s, 33.3 s simulated, the paper's run), at the default
// output rate 200 Hz and internal step, and at finer steps. The counter
// "realtime_x" is simulated seconds per wall second.
//   build/bench/bench_vehicle --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cmath>

#include "roadprof/common/rng.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/model.h"
#include "roadprof/vehicle/simulate.h"

namespace {

roadprof::road::RoadProfile RandomRoad(double length_m, std::uint64_t seed) {
  roadprof::Rng rng(seed);
  roadprof::road::RoadProfile r;
  r.spacing_m = 0.05;
  const int n = static_cast<int>(length_m / r.spacing_m) + 1;
  r.left_m.resize(n);
  r.right_m.resize(n);
  double a = 0, b = 0;  // low-passed random walks, ~2 cm RMS
  for (int i = 0; i < n; ++i) {
    a = 0.995 * a + 0.002 * rng.Normal();
    b = 0.995 * b + 0.002 * rng.Normal();
    r.left_m[i] = a;
    r.right_m[i] = b;
  }
  return r;
}

// Simulates the run once per iteration; counts simulated seconds per wall
// second ("realtime_x") and the force-law changes located ("events").
void SimulateLoop(benchmark::State& state, const roadprof::vehicle::VehicleParams& params,
                  const roadprof::road::RoadProfile& road,
                  const roadprof::vehicle::SimulationOptions& o) {
  double simulated = 0;
  long events = 0;
  for (auto _ : state) {
    const auto run = roadprof::vehicle::Simulate(params, road, o);
    benchmark::DoNotOptimize(run.acc.data());
    simulated += run.t_s[run.t_s.size() - 1];
    events = run.located_events;
  }
  state.counters["realtime_x"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["events"] = static_cast<double>(events);
}

// One right-hand-side evaluation of the model per iteration.
void DerivativeLoop(benchmark::State& state, const roadprof::vehicle::VehicleParams& params) {
  const roadprof::vehicle::RideModel model(params);
  roadprof::vehicle::State s{}, ds{};
  roadprof::vehicle::RoadInput r{};
  s[0] = 0.01;
  s[7] = 0.1;
  for (auto _ : state) {
    model.Derivative(s, r, ds);
    benchmark::DoNotOptimize(ds);
    s[0] += 1e-12;
  }
}

void BM_SimulateJeep(benchmark::State& state) {
  const auto road = RandomRoad(1000 + 2.28, 1);
  const auto params = roadprof::vehicle::DefaultJeep();
  roadprof::vehicle::SimulationOptions o;
  o.max_step_s = 1e-3 * static_cast<double>(state.range(0)) / 4.0;  // arg: step in 1/4 ms
  SimulateLoop(state, params, road, o);
  state.counters["step_ms"] = o.max_step_s * 1e3;
}
// 2.5 ms (the default), 1 ms, 0.5 ms (the internal step used is 1/(200 k)).
BENCHMARK(BM_SimulateJeep)->Arg(10)->Arg(4)->Arg(2)->Unit(benchmark::kMillisecond);

// The same road and step under a speed profile (the goal: within a few
// times the constant-speed cost): 202 rows 5 m apart, the speed swinging between 20
// and 40 m/s every 100 m (mean 30 m/s, so about the same simulated time as
// BM_SimulateJeep/10). Compare realtime_x.
void BM_SimulateJeepSpeedProfile(benchmark::State& state) {
  const auto road = RandomRoad(1000 + 2.28, 1);
  const auto params = roadprof::vehicle::DefaultJeep();
  roadprof::vehicle::SimulationOptions o;
  roadprof::vehicle::SpeedProfile prof;
  prof.x_m.resize(202);
  prof.speed_m_per_s.resize(202);
  for (int i = 0; i < 202; ++i) {
    prof.x_m[i] = 5.0 * i;
    prof.speed_m_per_s[i] = 30 + 10 * std::sin(2 * 3.141592653589793 * prof.x_m[i] / 100);
  }
  o.speed_profile = prof;
  SimulateLoop(state, params, road, o);
}
BENCHMARK(BM_SimulateJeepSpeedProfile)->Unit(benchmark::kMillisecond);

// The paper's class F test road (seed 104, band 0.1-1 cycle/m, 1000 m), the
// roughest the study drives: tyre lift-off and stop contacts, so many
// located events.
void BM_SimulateJeepPaperRoadF(benchmark::State& state) {
  roadprof::road::SynthesisOptions so;
  so.road_class = 'F';
  so.length_m = 1000;
  so.spacing_m = 0.05;
  so.n_min_cpm = 0.1;
  so.n_max_cpm = 1;
  so.tracks = 2;
  so.seed = 104;
  const auto road = roadprof::road::SynthesizeRoad(so);
  SimulateLoop(state, roadprof::vehicle::DefaultJeep(), road, {});
}
BENCHMARK(BM_SimulateJeepPaperRoadF)->Unit(benchmark::kMillisecond);

// One right-hand-side evaluation of the nonlinear model, and of the linear
// variant (straight-line curves) for comparison.
void BM_Derivative(benchmark::State& state) {
  DerivativeLoop(state, roadprof::vehicle::DefaultJeep());
}
BENCHMARK(BM_Derivative);

void BM_DerivativeLinear(benchmark::State& state) {
  DerivativeLoop(state, roadprof::vehicle::Linearised(roadprof::vehicle::DefaultJeep()));
}
BENCHMARK(BM_DerivativeLinear);

}  // namespace
