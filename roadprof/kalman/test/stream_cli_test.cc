// `roadprof estimate --method kalman` on a run longer than a window: read
// in blocks and written row by row (the rows' bytes against the whole-run
// path's: stream_smoother_test.cc).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "roadprof/kalman/test/changing_speed_run.h"
#include "roadprof/testing/cli.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {
namespace {

using testing::RunCli;
using testing::TempDir;

// 70000 rows at 200 Hz (more than the default window of 65536 samples), the
// speed 8-30 m/s, random accelerations (the comparison does not need a
// road), no road_* columns.
std::string WriteLongRun(const TempDir& dir) {
  const long n = 70000;
  vehicle::Run r = NoiseRunAtAChangingSpeed(n);
  r.road.resize(n, 0);
  const std::string path = dir.File("run.csv");
  vehicle::WriteRunCsv(path, r,
                       {"road identity: fnv1a64 0000000000000001 of left_m,right_m over 5 rows"});
  return path;
}

size_t Entries(const std::string& dir) {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.exists() ? 1 : 0;
  return n;
}

TEST(StreamCliTest, ALongRunIsStreamedWithTheWholePathsBytes) {
  TempDir dir;
  const std::string run = WriteLongRun(dir);
  const auto s =
      RunCli({"estimate", "--method", "kalman", "--data", run, "--out", dir.File("a.csv")});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NE(s.out.find("read in blocks"), std::string::npos) << s.out;
  // With --iri-out streamed too (the survey made as the rows leave; its
  // bytes against the whole run's: study/test/stream_survey_test.cc), the
  // same estimate.
  const auto w = RunCli({"estimate", "--method", "kalman", "--data", run, "--out",
                         dir.File("b.csv"), "--iri-out", dir.File("s.csv")});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_NE(w.out.find("read in blocks"), std::string::npos) << w.out;
  const std::string a = testing::Slurp(dir.File("a.csv"));
  EXPECT_EQ(a, testing::Slurp(dir.File("b.csv")));
  EXPECT_NE(a.find("road identity: fnv1a64 0000000000000001"), std::string::npos);
  // A constant --speed streams too.
  const auto c = RunCli({"estimate", "--method", "kalman", "--data", run, "--speed", "20", "--out",
                         dir.File("c.csv")});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("read in blocks"), std::string::npos) << c.out;
}

TEST(StreamCliTest, BadInputLateInALongRunLeavesNothing) {
  TempDir dir;
  const std::string run = WriteLongRun(dir);
  std::vector<std::string> lines;
  {
    std::ifstream in(run);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  // Data row 68000 (file line 68003 after a comment and the header): a
  // speed of 0 at its third cell.
  std::string& l = lines[68002];
  const size_t a = l.find(',', l.find(',') + 1) + 1, b = l.find(',', a);
  l = l.substr(0, a) + "0" + l.substr(b);
  {
    std::ofstream out(run);
    for (const auto& x : lines) out << x << "\n";
  }
  const std::string est = dir.Write("est.csv", "old\n");
  const size_t before = Entries(dir.path());
  const auto r = RunCli({"estimate", "--method", "kalman", "--data", run, "--out", est});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("run.csv:68003"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("must be > 0 m/s"), std::string::npos) << r.err;
  EXPECT_EQ(testing::Slurp(est), "old\n");
  EXPECT_EQ(Entries(dir.path()), before);
}

}  // namespace
}  // namespace roadprof::kalman
