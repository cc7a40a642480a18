// Kalman filter + RTS smoother throughput (samples per second, one core).
// Run: build/bench/bench_kalman. Args: road length (m), noise estimated
// (1: --noise-rms auto, its extra filter passes). BM_KalmanSensorSet: the
// same run read by a sensor set (data/sensors/), per sample against the
// seven channels: 0 the built-in seven, 1 phone, 2 axles4, 3 paper7 as a set.
#include <benchmark/benchmark.h>

#include "roadprof/kalman/road_smoother.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace {

void BM_KalmanSmoother(benchmark::State& state) {
  using namespace roadprof;
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  road::SynthesisOptions ro;
  ro.road_class = 'E';
  ro.length_m = static_cast<double>(state.range(0));
  ro.n_min_cpm = 0.1;
  ro.n_max_cpm = 1.0;
  const vehicle::Run run = vehicle::Simulate(p, road::SynthesizeRoad(ro), {});
  const Vec v = Vec::Constant(run.t_s.size(), 30.0);
  kalman::RoadSmootherOptions o;
  o.estimate_noise = state.range(1) != 0;
  for (auto _ : state) {
    const kalman::RoadEstimate e = kalman::EstimateRoad(p, run.acc, v, run.x_m, 200.0, o);
    benchmark::DoNotOptimize(e.road_m.data());
  }
  state.SetItemsProcessed(state.iterations() * run.t_s.size());
}
BENCHMARK(BM_KalmanSmoother)
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->ArgNames({"length_m", "auto"})
    ->Unit(benchmark::kMillisecond);

void BM_KalmanSensorSet(benchmark::State& state) {
  using namespace roadprof;
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  road::SynthesisOptions ro;
  ro.road_class = 'E';
  ro.length_m = 1000;
  ro.n_min_cpm = 0.1;
  ro.n_max_cpm = 1.0;
  const vehicle::Run run = vehicle::Simulate(p, road::SynthesizeRoad(ro), {});
  const Vec v = Vec::Constant(run.t_s.size(), 30.0);
  const char* files[] = {"", "phone.toml", "axles4.toml", "paper7.toml"};
  const std::string file = files[state.range(0)];
  const vehicle::SensorSet set =
      file.empty() ? vehicle::PaperSevenSensors(p)
                   : vehicle::ReadSensorToml(std::string(ROADPROF_DATA_DIR) + "/sensors/" + file);
  const Mat y = file.empty() ? run.acc : vehicle::SensorReadings(set, p, run, 1);
  kalman::RoadSmootherOptions o;
  for (auto _ : state) {
    const kalman::RoadEstimate e = file.empty()
                                       ? kalman::EstimateRoad(p, y, v, run.x_m, 200.0, o)
                                       : kalman::EstimateRoad(p, set, y, v, run.x_m, 200.0, o);
    benchmark::DoNotOptimize(e.road_m.data());
  }
  state.SetItemsProcessed(state.iterations() * run.t_s.size());
}
BENCHMARK(BM_KalmanSensorSet)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->ArgName("set")
    ->Unit(benchmark::kMillisecond);

}  // namespace
