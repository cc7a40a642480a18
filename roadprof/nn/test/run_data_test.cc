// nn::ReadRunFile reads run files through the run file's one reader
// (vehicle::RunFromCsvTable): the same refusals, the same
// optional columns.
#include "roadprof/nn/run_data.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::nn {
namespace {

const std::string kAcc = "t_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll";

TEST(RunDataTest, PartialRoadColumnsAreRefusedAsByTheVehicleReader) {
  testing::TempDir dir;
  const std::string path =
      dir.Write("p.csv", kAcc + ",road_fl\n0,1,2,3,4,5,6,7,0\n0.005,1,2,3,4,5,6,7,0\n");
  std::string nn_field, vehicle_field;
  try {
    ReadRunFile(path, AccChannelNames(), RoadChannelNames(), false);
  } catch (const InputError& e) {
    nn_field = e.where().field;
  }
  try {
    vehicle::ReadRunCsv(path);
  } catch (const InputError& e) {
    vehicle_field = e.where().field;
  }
  EXPECT_EQ(nn_field, "road_fr");
  EXPECT_EQ(nn_field, vehicle_field);
}

TEST(RunDataTest, ReadsSpeedWhenPresentAndOldFilesWithout) {
  testing::TempDir dir;
  const RunData with =
      ReadRunFile(dir.Write("s.csv", "t_s,x_m,speed_m_per_s," + kAcc.substr(4) +
                                         "\n0,2,10,1,2,3,4,5,6,7\n0.005,2.05,10,1,2,3,4,5,6,7\n"),
                  AccChannelNames(), RoadChannelNames(), false);
  ASSERT_EQ(with.speed_m_per_s.size(), 2);
  EXPECT_EQ(with.speed_m_per_s[1], 10);
  EXPECT_EQ(with.x_m[1], 2.05);
  EXPECT_NEAR(with.sample_rate_hz, 200, 1e-9);
  EXPECT_EQ(with.outputs.cols(), 0);
  const RunData old =
      ReadRunFile(dir.Write("o.csv", kAcc + "\n0,1,2,3,4,5,6,7\n0.005,1,2,3,4,5,6,7\n"),
                  AccChannelNames(), RoadChannelNames(), false);
  EXPECT_EQ(old.speed_m_per_s.size(), 0);
  EXPECT_EQ(old.inputs(1, 6), 7);
  EXPECT_THROW(ReadRunFile(dir.Write("z.csv", "t_s,speed_m_per_s," + kAcc.substr(4) +
                                                  "\n0,0,1,2,3,4,5,6,7\n0.005,1,1,2,3,4,5,6,7\n"),
                           AccChannelNames(), RoadChannelNames(), false),
               InputError);
  EXPECT_THROW(ReadRunFile(old.path, AccChannelNames(), RoadChannelNames(), true), InputError);
}

}  // namespace
}  // namespace roadprof::nn
