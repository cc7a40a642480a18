// The run file read in blocks (run_stream.h) against the whole reader
// (ReadRunCsv): the same columns at every block size, the same refusals
// from the middle of a long file.
#include "roadprof/vehicle/run_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

// A run of n rows at a changing speed, with a road, a track (a fix every
// `fix_every` rows) and random accelerations.
vehicle::Run MakeRun(long n, int fix_every) {
  vehicle::Run r;
  r.t_s.resize(n);
  r.x_m.resize(n);
  r.speed_m_per_s.resize(n);
  r.lat_deg.resize(n);
  r.lon_deg.resize(n);
  r.acc.resize(n, 7);
  r.road.resize(n, 4);
  Rng rng(7);
  const double dt = 0.005;
  double x = 12.5;
  for (long k = 0; k < n; ++k) {
    r.t_s[k] = 3.0 + dt * static_cast<double>(k);
    r.speed_m_per_s[k] = 19 + 11 * std::sin(1e-3 * static_cast<double>(k));
    if (k > 0) x += 0.5 * (r.speed_m_per_s[k] + r.speed_m_per_s[k - 1]) * dt;
    r.x_m[k] = x;
    const long fix = k - k % fix_every;
    r.lat_deg[k] = 45 + 1e-7 * static_cast<double>(fix);
    r.lon_deg[k] = 7 + 2e-7 * static_cast<double>(fix);
    for (int c = 0; c < 7; ++c) r.acc(k, c) = rng.Normal();
    for (int c = 0; c < 4; ++c) r.road(k, c) = 1e-3 * rng.Normal();
  }
  return r;
}

vehicle::Run ReadStreamed(const std::string& path, long block, TrackInfo* track = nullptr) {
  RunStream s(path);
  vehicle::Run all, b;
  std::vector<double> t, x, v, la, lo;
  std::vector<std::vector<double>> acc(7), road(4);
  long first = -1, expect = 0;
  while (s.Next(block, &b, &first)) {
    EXPECT_EQ(first, expect);
    EXPECT_LE(b.t_s.size(), block);
    expect += b.t_s.size();
    for (long k = 0; k < b.t_s.size(); ++k) {
      t.push_back(b.t_s[k]);
      x.push_back(b.x_m[k]);
      v.push_back(b.speed_m_per_s[k]);
      la.push_back(b.lat_deg[k]);
      lo.push_back(b.lon_deg[k]);
      for (int c = 0; c < 7; ++c) acc[c].push_back(b.acc(k, c));
      for (int c = 0; c < 4; ++c) road[c].push_back(b.road(k, c));
    }
  }
  EXPECT_EQ(expect, s.rows());
  auto vec = [](const std::vector<double>& d) {
    return Vec(Eigen::Map<const Vec>(d.data(), static_cast<Eigen::Index>(d.size())));
  };
  all.t_s = vec(t);
  all.x_m = vec(x);
  all.speed_m_per_s = vec(v);
  all.lat_deg = vec(la);
  all.lon_deg = vec(lo);
  all.acc.resize(expect, 7);
  all.road.resize(expect, 4);
  for (int c = 0; c < 7; ++c) all.acc.col(c) = vec(acc[c]);
  for (int c = 0; c < 4; ++c) all.road.col(c) = vec(road[c]);
  EXPECT_EQ(s.rate_hz(), ReadRunCsv(path).rate_hz());  // bit for bit
  if (track) *track = s.track();
  return all;
}

TEST(RunStreamTest, BlocksOfAnySizeGiveTheWholeReadersColumns) {
  roadprof::testing::TempDir dir;
  const std::string path = dir.File("run.csv");
  WriteRunCsv(path, MakeRun(5003, 1), {"made by run_stream_test", "second comment"});
  const vehicle::Run whole = ReadRunCsv(path);
  for (long block : {1L, 7L, 1000L, 4096L, 5003L, 100000L}) {
    SCOPED_TRACE(block);
    const vehicle::Run s = ReadStreamed(path, block);
    EXPECT_EQ(s.t_s, whole.t_s);
    EXPECT_EQ(s.x_m, whole.x_m);
    EXPECT_EQ(s.speed_m_per_s, whole.speed_m_per_s);
    EXPECT_EQ(s.acc, whole.acc);
    EXPECT_EQ(s.road, whole.road);
    // A fix at every row: the whole reader keeps the positions as they are.
    EXPECT_EQ(s.lat_deg, whole.lat_deg);
    EXPECT_EQ(s.lon_deg, whole.lon_deg);
  }
  RunStream s(path);
  EXPECT_EQ(s.comments(), (std::vector<std::string>{"made by run_stream_test", "second comment"}));
  EXPECT_EQ(s.rows(), 5003);
  EXPECT_TRUE(s.has_x() && s.has_speed() && s.has_track() && s.has_road());
}

TEST(RunStreamTest, HeldFixesGiveTheWholeReadersTrackInfo) {
  roadprof::testing::TempDir dir;
  const std::string path = dir.File("run.csv");
  WriteRunCsv(path, MakeRun(3001, 40), {});  // 5 Hz fixes at 200 Hz
  const vehicle::Run whole = ReadRunCsv(path);
  ASSERT_TRUE(whole.track.held);
  for (long block : {1L, 333L, 3001L}) {
    TrackInfo info;
    const vehicle::Run s = ReadStreamed(path, block, &info);
    EXPECT_TRUE(info.held);
    EXPECT_EQ(info.update_s, whole.track.update_s);
    EXPECT_EQ(info.Comment(), whole.track.Comment());
    EXPECT_EQ(s.t_s, whole.t_s);
  }
}

// The message the whole reader gives for `path`, and the stream's at a block
// size (empty if none refuses).
std::string WholeError(const std::string& path) {
  try {
    ReadRunCsv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string StreamError(const std::string& path, long block) {
  try {
    RunStream s(path);
    vehicle::Run b;
    while (s.Next(block, &b)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunStreamTest, BadInputInTheMiddleIsReportedWithItsLine) {
  roadprof::testing::TempDir dir;
  const std::string good = dir.File("good.csv");
  WriteRunCsv(good, MakeRun(6000, 1), {"a comment"});
  std::vector<std::string> lines;
  {
    std::ifstream in(good);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  // Line 3 is the header; data line L is lines[L - 1]. Column order:
  // t_s,x_m,speed_m_per_s,lat_deg,lon_deg,acc_*,road_*.
  auto cells = [](const std::string& l) {
    std::vector<std::string> c;
    size_t p = 0;
    while (true) {
      const size_t q = l.find(',', p);
      c.push_back(l.substr(p, q == std::string::npos ? q : q - p));
      if (q == std::string::npos) break;
      p = q + 1;
    }
    return c;
  };
  auto join = [](const std::vector<std::string>& c) {
    std::string s;
    for (size_t i = 0; i < c.size(); ++i) s += (i ? "," : "") + c[i];
    return s;
  };
  struct Case {
    const char* what;
    std::function<void(std::vector<std::string>&)> edit;
  };
  const std::vector<Case> cases = {
      {"bad number",
       [&](auto& l) {
         auto c = cells(l[3700]);
         c[6] = "1.2.3";
         l[3700] = join(c);
       }},
      {"missing cell",
       [&](auto& l) {
         auto c = cells(l[4100]);
         c.pop_back();
         l[4100] = join(c);
       }},
      {"negative speed",
       [&](auto& l) {
         auto c = cells(l[2500]);
         c[2] = "-1";
         l[2500] = join(c);
       }},
      {"speed too high",
       [&](auto& l) {
         auto c = cells(l[2500]);
         c[2] = "150";
         l[2500] = join(c);
       }},
      {"uneven t",
       [&](auto& l) {
         auto c = cells(l[4444]);
         c[0] = "1000";
         l[4444] = join(c);
       }},
      {"x back",
       [&](auto& l) {
         auto c = cells(l[5000]);
         c[1] = "0";
         l[5000] = join(c);
       }},
      {"latitude",
       [&](auto& l) {
         auto c = cells(l[3001]);
         c[3] = "91";
         l[3001] = join(c);
       }},
      {"jump",
       [&](auto& l) {
         auto c = cells(l[3001]);
         c[3] = "46";
         l[3001] = join(c);
       }},
      {"comment", [&](auto& l) { l[2999] = "# late comment"; }},
      {"binary", [&](auto& l) { l[2999] = std::string("1,\x01\x02", 4); }},
      {"truncated", [&](auto& l) { l.back() = l.back().substr(0, l.back().size() - 3) + "!"; }},
      {"no acc", [&](auto& l) { l[2] = "t_s,x_m,speed_m_per_s,lat_deg,lon_deg"; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::vector<std::string> l = lines;
    c.edit(l);
    const std::string path = dir.File("bad.csv");
    {
      std::ofstream out(path, std::ios::binary);
      for (size_t i = 0; i < l.size(); ++i)
        out << l[i] << (std::string(c.what) == "truncated" && i + 1 == l.size() ? "" : "\n");
    }
    const std::string whole = WholeError(path);
    ASSERT_FALSE(whole.empty());
    for (long block : {1L, 1000L, 7000L}) EXPECT_EQ(StreamError(path, block), whole) << block;
  }
}

TEST(RunStreamTest, JitteredTimeWithinToleranceIsAcceptedLikeTheWholeReader) {
  roadprof::testing::TempDir dir;
  vehicle::Run r = MakeRun(2000, 1);
  // Steps off the mean by 5e-7 of a step: past the fast acceptance, within
  // the median test's 1e-6.
  for (long k = 1; k < r.t_s.size(); k += 2) r.t_s[k] += 2.5e-9;
  const std::string path = dir.File("run.csv");
  WriteRunCsv(path, r, {});
  ASSERT_EQ(WholeError(path), "");
  const vehicle::Run s = ReadStreamed(path, 300);
  EXPECT_EQ(s.t_s, ReadRunCsv(path).t_s);
}

}  // namespace
}  // namespace roadprof::vehicle
