// IRI of unevenly spaced profiles (ComputeIriUneven) and overlapping segments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "roadprof/common/error.h"
#include "roadprof/common/units.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/iri.h"
#include "roadprof/road/measured.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"

namespace roadprof::road {
namespace {

using roadprof::testing::kProfile1;

// data/profile_1.txt interpolated (linearly) at n random positions: uniform
// over its length (mean spacing 0.25 m, gaps exponential-like), or its grid
// jittered by up to +-40 % of a step; the ends are kept.
void RandomProfile(uint64_t seed, bool jitter, Vec& x, Vec& y) {
  const Mat m = io::ReadNumericText(kProfile1, 2);
  const Vec px = m.col(0), py = m.col(1);
  const Eigen::Index n = px.size();
  std::mt19937_64 rng(seed);
  std::vector<double> pos;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i == 0 || i == n - 1) {
      pos.push_back(px[i]);
    } else if (jitter) {
      pos.push_back(px[i] + 0.25 * std::uniform_real_distribution<double>(-0.4, 0.4)(rng));
    } else {
      pos.push_back(std::uniform_real_distribution<double>(px[0], px[n - 1])(rng));
    }
  }
  std::sort(pos.begin(), pos.end());
  pos.erase(std::unique(pos.begin(), pos.end()), pos.end());
  x = Eigen::Map<const Vec>(pos.data(), static_cast<Eigen::Index>(pos.size()));
  y.resize(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) y[i] = HeightAt(py, px[0], 0.25, x[i]);
}

TEST(IriUnevenTest, RandomPositionsMatchTheRegularIriOfTheirProfile) {
  // The uneven profile's own regular-spacing IRI: its polyline sampled every
  // 1 cm, through the ASTM method (which converges to the exact one as the
  // spacing shrinks: worst 20 m difference 0.7 % at 5 cm, 0.4 % at 2 cm,
  // 0.15 % at 1 cm). Measured worst over seeds 1-5, both position kinds:
  // 0.15 %; the test asks for 1 %.
  IriOptions o;
  o.segment_m = 20;
  double worst = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    for (bool jitter : {false, true}) {
      Vec x, y;
      RandomProfile(seed, jitter, x, y);
      const double mean_spacing = (x[x.size() - 1] - x[0]) / static_cast<double>(x.size() - 1);
      EXPECT_NEAR(mean_spacing, 0.25, 0.001);
      const auto uneven = ComputeIriUneven(x, y, o);
      const double dx = 0.01;
      const Eigen::Index nf =
          static_cast<Eigen::Index>(std::floor((x[x.size() - 1] - x[0]) / dx + 1e-9)) + 1;
      const auto regular = ComputeIri(ResampleLinear(x, y, x[0], dx, nf), x[0], dx, o);
      ASSERT_EQ(uneven.size(), regular.size());
      ASSERT_EQ(uneven.size(), 27u);
      for (size_t i = 0; i < uneven.size(); ++i) {
        EXPECT_DOUBLE_EQ(uneven[i].start_m, regular[i].start_m);
        const double rel = uneven[i].iri_m_per_km / regular[i].iri_m_per_km - 1.0;
        worst = std::max(worst, std::abs(rel));
        EXPECT_LT(std::abs(rel), 0.01)
            << "seed " << seed << " jitter " << jitter << " segment " << uneven[i].start_m;
      }
    }
  }
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

TEST(IriUnevenTest, ExactMethodOnProfile1MatchesTheReferenceValues) {
  // DESIGN.md: 3.30, 2.44, 3.55, 4.09, 2.71 m/km by Sroubek and Sorel's
  // implementation, within 2 %. Measured: -1.6 % .. -0.7 % (the exact
  // method's continuous 250 mm average smooths a 0.25 m profile a little;
  // ASTM's discrete average is no average at 0.25 m).
  const Mat m = io::ReadNumericText(kProfile1, 2);
  const auto segs = ComputeIriUneven(m.col(0), m.col(1), IriOptions{});
  const double expected[] = {3.30, 2.44, 3.55, 4.09, 2.71};
  ASSERT_EQ(segs.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(segs[i].iri_m_per_km, expected[i], 0.02 * expected[i]);
  EXPECT_DOUBLE_EQ(segs[0].start_m, 478.0);
}

TEST(IriUnevenTest, OverlappingSegmentsAreSumsOfTheirHalves) {
  const Mat m = io::ReadNumericText(kProfile1, 2);
  IriOptions half;
  half.segment_m = 10;
  IriOptions over;
  over.segment_m = 20;
  over.step_m = 10;
  for (bool exact : {false, true}) {
    const auto h = exact ? ComputeIriUneven(m.col(0), m.col(1), half)
                         : ComputeIri(m.col(1), m(0, 0), 0.25, half);
    const auto o = exact ? ComputeIriUneven(m.col(0), m.col(1), over)
                         : ComputeIri(m.col(1), m(0, 0), 0.25, over);
    ASSERT_EQ(o.size(), h.size() - 1) << exact;
    for (size_t k = 0; k < o.size(); ++k) {
      EXPECT_DOUBLE_EQ(o[k].start_m, 478.0 + 10.0 * static_cast<double>(k));
      EXPECT_NEAR(o[k].iri_m_per_km, 0.5 * (h[k].iri_m_per_km + h[k + 1].iri_m_per_km), 1e-12)
          << exact << " " << k;
    }
  }
  // A step equal to the segment is the default.
  IriOptions same;
  same.step_m = 100;
  const auto a = ComputeIri(m.col(1), m(0, 0), 0.25, same);
  const auto b = ComputeIri(m.col(1), m(0, 0), 0.25, IriOptions{});
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].iri_m_per_km, b[k].iri_m_per_km);
}

TEST(IriUnevenTest, StraightLineSinusoidAndChainage) {
  std::mt19937_64 rng(3);
  std::vector<double> pos = {0.0};
  while (pos.back() < 400.0)
    pos.push_back(pos.back() + std::uniform_real_distribution<double>(0.02, 0.48)(rng));
  const Vec x = Eigen::Map<const Vec>(pos.data(), static_cast<Eigen::Index>(pos.size()));
  IriOptions o;
  o.segment_m = 50;
  // A straight grade has IRI 0.
  const auto flat = ComputeIriUneven(x, (0.03 * x.array() + 2.0).matrix(), o);
  for (const auto& s : flat) EXPECT_NEAR(s.iri_m_per_km, 0.0, 1e-9);
  // A 5 m sinusoid, sampled densely (0.005-0.045 m) so that its polyline is
  // the sinusoid to 1e-4: steady state (after the first 100 m) as the
  // frequency response says, within 1 %.
  pos = {0.0};
  while (pos.back() < 400.0)
    pos.push_back(pos.back() + std::uniform_real_distribution<double>(0.005, 0.045)(rng));
  const Vec xs = Eigen::Map<const Vec>(pos.data(), static_cast<Eigen::Index>(pos.size()));
  const double a = 0.002, lambda = 5.0;
  const Vec y = (2.0 * kPi / lambda * xs.array()).sin().matrix() * a;
  const auto segs = ComputeIriUneven(xs, y, o);
  const double want = SinusoidIri(a, lambda, o);
  for (size_t k = 2; k < segs.size(); ++k)
    EXPECT_NEAR(segs[k].iri_m_per_km, want, 0.01 * want) << k;
  // The same profile at chainage 1e7 m.
  const auto far = ComputeIriUneven((xs.array() + 1e7).matrix(), y, o);
  ASSERT_EQ(far.size(), segs.size());
  for (size_t k = 0; k < segs.size(); ++k) {
    EXPECT_DOUBLE_EQ(far[k].start_m, segs[k].start_m + 1e7);
    EXPECT_NEAR(far[k].iri_m_per_km, segs[k].iri_m_per_km, 1e-6 * segs[k].iri_m_per_km);
  }
}

// Long gaps: past the golden car's transient (about 290 m after a
// breakpoint) the method takes one exact step instead of 2 cm sub-steps.
// The same polyline with collinear samples added every 5 m (the transient
// never settles between them, so every step is a sub-step) must give the
// same IRI: the two ways of integrating agree.
TEST(IriUnevenTest, OneStepPastTheTransientMatchesTheSubSteps) {
  // Kinks every 1000 m, heights of some dm: slope changes of about 1e-3.
  const std::vector<double> kx = {0, 1000, 2000, 3000, 4000, 5000, 6000};
  const std::vector<double> kz = {0, 0.5, -0.2, 0.3, 0.3, -0.4, 0.1};
  Vec sparse_x(7), sparse_y(7);
  for (int i = 0; i < 7; ++i) {
    sparse_x[i] = kx[static_cast<size_t>(i)];
    sparse_y[i] = kz[static_cast<size_t>(i)];
  }
  const Eigen::Index n = 6000 / 5 + 1;
  Vec dense_x(n), dense_y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = 5.0 * static_cast<double>(i);
    const size_t k = std::min<size_t>(static_cast<size_t>(x / 1000), 5);
    dense_x[i] = x;
    dense_y[i] = kz[k] + (kz[k + 1] - kz[k]) * (x - kx[k]) / 1000;
  }
  for (double segment : {100.0, 1000.0, 6000.0}) {
    IriOptions o;
    o.segment_m = segment;
    const auto a = ComputeIriUneven(sparse_x, sparse_y, o);
    const auto b = ComputeIriUneven(dense_x, dense_y, o);
    ASSERT_EQ(a.size(), b.size());
    double largest = 0;
    for (const auto& s : b) largest = std::max(largest, s.iri_m_per_km);
    ASSERT_GT(largest, 1e-3);  // the kinks excite the car (0.0064 m/km at 1000 m)
    for (size_t k = 0; k < a.size(); ++k)
      EXPECT_NEAR(a[k].iri_m_per_km, b[k].iri_m_per_km, 1e-6 * largest + 1e-12)
          << "segment " << k << " of " << segment << " m";
  }
}

TEST(IriUnevenTest, RefusesBadProfiles) {
  IriOptions o;
  o.segment_m = 1;
  EXPECT_THROW(ComputeIriUneven(Vec::LinSpaced(3, 0, 2), Vec::Zero(2), o), InputError);
  Vec x(3);
  x << 0, 1, 1;
  EXPECT_THROW(ComputeIriUneven(x, Vec::Zero(3), o), InputError);
  o.start_m = 5;
  EXPECT_THROW(ComputeIriUneven(Vec::LinSpaced(3, 0, 2), Vec::Zero(3), o), InputError);
  o.start_m = NAN;
  o.segment_m = 3;
  EXPECT_THROW(ComputeIriUneven(Vec::LinSpaced(3, 0, 2), Vec::Zero(3), o), InputError);
  o.segment_m = 1;
  o.step_m = -1;
  EXPECT_THROW(ComputeIriUneven(Vec::LinSpaced(3, 0, 2), Vec::Zero(3), o), InputError);
}

TEST(IriUnevenTest, CliReadsUnevenProfiles) {
  using roadprof::testing::RunCli;
  roadprof::testing::TempDir dir;
  Vec x, y;
  RandomProfile(7, true, x, y);
  std::string text = "# jittered profile_1\n";
  char buf[80];
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g\n", x[i], y[i]);
    text += buf;
  }
  const std::string in = dir.Write("uneven.txt", text);
  const auto r =
      RunCli({"iri", "--in", in, "--segment", "20", "--step", "10", "--out", dir.File("i.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable t = io::ReadCsv(dir.File("i.csv"));
  EXPECT_EQ(t.rows(), 53);
  EXPECT_NE(t.comments[0].find("unevenly spaced: exact piecewise-linear"), std::string::npos);
  IriOptions o;
  o.segment_m = 20;
  o.step_m = 10;
  const auto want = ComputeIriUneven(x, y, o);
  for (int k = 0; k < t.rows(); ++k)
    EXPECT_NEAR(t.data(k, 2), want[static_cast<size_t>(k)].iri_m_per_km, 1e-12);
  const auto astm = RunCli({"iri", "--in", in, "--method", "astm"});
  EXPECT_EQ(astm.exit_code, 2);
  EXPECT_NE(astm.err.find("uneven spacing"), std::string::npos) << astm.err;
  const auto h = RunCli({"iri", "--help"});
  for (const char* s : {"--step", "--method TEXT=auto"})
    EXPECT_NE(h.out.find(s), std::string::npos) << s;
}

}  // namespace
}  // namespace roadprof::road
