// The estimate file written row by row (EstimateFileStream) against the
// whole writer: the same bytes; nothing left behind when it fails.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/testing/cli.h"

namespace roadprof::score {
namespace {

EstimateFile Example(bool with_x) {
  EstimateFile f;
  const long n = 1000;
  f.t_s = Vec::LinSpaced(n, 0, 4.995);
  if (with_x) f.x_m = Vec::LinSpaced(n, 2.28, 102.28);
  f.channels = {"road_fl", "road_fr", "road_rl", "road_rr"};
  f.road_m = Mat::Random(n, 4) * 1e-3;
  f.comments = {"made by estimate_stream_test", "a line\nbreak"};
  f.run = RunIdentity{{"acc_fl", "acc_fr"}, n, 0x0123456789abcdefull};
  f.road = RoadIdentity{20001, 42};
  f.estimated = EstimatedTracks{false, true};
  return f;
}

size_t Entries(const std::string& dir) {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.exists() ? 1 : 0;
  return n;
}

TEST(EstimateStreamTest, RowByRowGivesTheWholeWritersBytes) {
  roadprof::testing::TempDir dir;
  for (const bool with_x : {true, false}) {
    const EstimateFile f = Example(with_x);
    const std::string whole = dir.File(with_x ? "whole_x.csv" : "whole.csv");
    const std::string rows = dir.File(with_x ? "rows_x.csv" : "rows.csv");
    WriteEstimateFile(whole, f);
    {
      EstimateFileStream s(rows, with_x, f.channels);
      for (long k = 0; k < f.t_s.size(); ++k) {
        const Eigen::RowVector4d z = f.road_m.row(k);
        s.Row(f.t_s[k], with_x ? f.x_m[k] : 0.0, z.data());
      }
      EXPECT_FALSE(std::filesystem::exists(rows));  // not before Commit
      s.Commit(f);
    }
    EXPECT_EQ(roadprof::testing::Slurp(rows), roadprof::testing::Slurp(whole));
    EXPECT_EQ(Entries(dir.path()), with_x ? 2u : 4u);  // no temporary left
  }
}

TEST(EstimateStreamTest, AFailureLeavesNothingAndKeepsAnOldFile) {
  roadprof::testing::TempDir dir;
  const std::string out = dir.Write("est.csv", "old\n");
  const double z[4] = {0, 0, std::numeric_limits<double>::quiet_NaN(), 0};
  const double ok[4] = {0, 0, 0, 0};
  {
    EstimateFileStream s(out, true, {"road_fl", "road_fr", "road_rl", "road_rr"});
    s.Row(0, 0, ok);
    EXPECT_EQ(Entries(dir.path()), 2u);  // the rows' temporary
    EXPECT_THROW(s.Row(0.005, 0.1, z), ComputationError);
  }
  EXPECT_EQ(roadprof::testing::Slurp(out), "old\n");
  EXPECT_EQ(Entries(dir.path()), 1u);
}

}  // namespace
}  // namespace roadprof::score
