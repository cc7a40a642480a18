// No heap allocation inside the stepping loop: the number of operator-new
// calls of a simulation does not grow with its length. (Counts C++ operator
// new, which std::vector and std::function use; the loop holds no dynamic
// Eigen types either, which would show up as longer runs costing more.)
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "roadprof/vehicle/simulate.h"

namespace {
std::atomic<long> g_news{0};
}  // namespace

// The replacement pair allocates with malloc and frees with free, which is
// consistent; GCC's -Wmismatched-new-delete cannot see that once it inlines
// them (seen at -O2 -g), hence the pragma.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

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
  const long before = g_news.load();
  const vehicle::Run run = Simulate(p, road, o);
  EXPECT_GT(run.t_s.size(), 100);
  return g_news.load() - before;
}

TEST(AllocationTest, SimulationAllocationsDoNotGrowWithRunLength) {
  const long short_run = NewsForRun(100), long_run = NewsForRun(1000);
  EXPECT_GT(short_run, 0);  // the counter works (set-up allocates)
  EXPECT_EQ(long_run, short_run);
  EXPECT_EQ(NewsForRun(1000, true), NewsForRun(100, true));
}

}  // namespace
}  // namespace roadprof::vehicle
