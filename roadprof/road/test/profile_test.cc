#include "roadprof/road/profile.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"

namespace roadprof::road {
namespace {

TEST(RoadProfileTest, CsvRoundTrip) {
  roadprof::testing::TempDir dir;
  RoadProfile r;
  r.x0_m = 10.0;
  r.spacing_m = 0.25;
  r.left_m = Vec::LinSpaced(5, 0.0, 0.004);
  r.right_m = -r.left_m;
  WriteRoadCsv(dir.File("r.csv"), r, {"test"});
  const RoadProfile back = ReadRoadCsv(dir.File("r.csv"));
  EXPECT_DOUBLE_EQ(back.x0_m, 10.0);
  EXPECT_DOUBLE_EQ(back.spacing_m, 0.25);
  EXPECT_EQ(back.left_m, r.left_m);
  EXPECT_EQ(back.right_m, r.right_m);
  EXPECT_DOUBLE_EQ(back.end_m(), 11.0);
}

TEST(RoadProfileTest, InterpolatesAndRefusesOutside) {
  const Vec track = (Vec(3) << 0.0, 1.0, 3.0).finished();
  EXPECT_DOUBLE_EQ(HeightAt(track, 0.0, 0.5, 0.25), 0.5);
  EXPECT_DOUBLE_EQ(HeightAt(track, 0.0, 0.5, 0.75), 2.0);
  EXPECT_DOUBLE_EQ(HeightAt(track, 0.0, 0.5, 1.0), 3.0);
  EXPECT_THROW(HeightAt(track, 0.0, 0.5, 1.01), std::out_of_range);
  EXPECT_THROW(HeightAt(track, 0.0, 0.5, -0.01), std::out_of_range);
}

TEST(RoadProfileTest, RefusesUnevenOrMissingColumns) {
  roadprof::testing::TempDir dir;
  EXPECT_THROW(ReadRoadCsv(dir.Write("a.csv", "x_m,left_m\n0,0\n1,0\n")), InputError);
  EXPECT_THROW(ReadRoadCsv(dir.Write("b.csv", "x_m,left_m,right_m\n0,0,0\n1,0,0\n3,0,0\n")),
               InputError);
}

}  // namespace
}  // namespace roadprof::road

namespace roadprof::road {
namespace {

// Far from the origin, x - x0 carries rounding of the size of |x|'s ulps:
// the end of a road that starts at 1e9 m is still inside it.
TEST(ProfileTest, HeightAtTheEndOfARoadFarFromTheOrigin) {
  const Vec z = Vec::LinSpaced(2001, 0.0, 1.0);
  for (double x0 : {0.0, 1e7, 1e9}) {
    const double end = x0 + 2000 * 0.05;
    EXPECT_NEAR(HeightAt(z, x0, 0.05, end), 1.0, 1e-6) << x0;
    EXPECT_NEAR(HeightAt(z, x0, 0.05, x0), 0.0, 1e-6) << x0;
    EXPECT_THROW(HeightAt(z, x0, 0.05, end + 0.01), std::out_of_range) << x0;
  }
}

}  // namespace
}  // namespace roadprof::road
