// No heap allocation inside the stepping loop: the number of allocations of
// a simulation does not grow with its length (roadprof/testing/
// allocation_counter.h: operator new, and malloc outside sanitizer builds).
#include <gtest/gtest.h>

#include "roadprof/testing/allocation_counter.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

// `field`: a speed profile (as many rows for every length) and a tyre
// contact filter.
long NewsForRun(double length_m, bool field = false) {
  road::RoadProfile road;
  road.spacing_m = 0.05;
  const int n = static_cast<int>(length_m / road.spacing_m) + 1;
  road.left_m = Vec::LinSpaced(n, 0.0, 0.3).array().sin() * 0.01;
  road.right_m = Vec::LinSpaced(n, 0.0, 0.5).array().cos() * 0.01;
  VehicleParams p = DefaultJeep();
  SimulationOptions o;
  if (field) {
    p.tyre.contact_length_m = 0.2;
    SpeedProfile prof;
    prof.x_m = Vec::LinSpaced(5, 0.0, length_m);
    prof.speed_m_per_s = Vec::LinSpaced(5, 10.0, 30.0);
    o.speed_profile = prof;
  }
  roadprof::testing::AllocationCounter counter;
  const vehicle::Run run = Simulate(p, road, o);
  const long count = counter.Stop();
  EXPECT_GT(run.t_s.size(), 100);
  return count;
}

TEST(AllocationTest, SimulationAllocationsDoNotGrowWithRunLength) {
  const long short_run = NewsForRun(100), long_run = NewsForRun(1000);
  EXPECT_GT(short_run, 0);  // the counter works (set-up allocates)
  EXPECT_EQ(long_run, short_run);
  EXPECT_EQ(NewsForRun(1000, true), NewsForRun(100, true));
}

}  // namespace
}  // namespace roadprof::vehicle
