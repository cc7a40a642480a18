#include "roadprof/road/iri.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "roadprof/common/error.h"
#include "roadprof/common/units.h"
#include "roadprof/io/csv.h"

namespace roadprof::road {
namespace {

TEST(IriTest, MatchesReferenceImplementationOnProfile1) {
  const Mat m = io::ReadNumericText(std::string(ROADPROF_DATA_DIR) + "/profile_1.txt", 2);
  const double dx = (m(m.rows() - 1, 0) - m(0, 0)) / static_cast<double>(m.rows() - 1);
  ASSERT_NEAR(dx, 0.25, 1e-9);
  IriOptions o;
  const auto segs = ComputeIri(m.col(1), m(0, 0), dx, o);
  // Sroubek & Sorel's implementation (README of data/).
  const double expected[] = {3.30, 2.44, 3.55, 4.09, 2.71};
  ASSERT_EQ(segs.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(segs[i].start_m, 478.0 + 100.0 * i, 1e-9);
    EXPECT_NEAR(segs[i].end_m, 578.0 + 100.0 * i, 1e-9);
    EXPECT_NEAR(segs[i].iri_m_per_km, expected[i], 0.02 * expected[i]) << "segment " << i;
  }
}

TEST(IriTest, SinusoidsFollowTheGoldenCarResponse) {
  // Long sinusoids at 0.01 m spacing (moving average of 25 samples = 0.25 m).
  const double dx = 0.01, amplitude = 0.002;
  for (double wavelength : {1.0, 2.4, 5.0, 15.4}) {
    const double length = 600.0;
    const Eigen::Index n = static_cast<Eigen::Index>(length / dx) + 1;
    Vec y(n);
    for (Eigen::Index i = 0; i < n; ++i)
      y[i] = amplitude * std::sin(2.0 * kPi * i * dx / wavelength);
    IriOptions o;
    o.segment_m = 100.0;
    o.start_m = 0.0;
    const auto segs = ComputeIri(y, 0.0, dx, o);
    ASSERT_GE(segs.size(), 5u);
    const double expected = SinusoidIri(amplitude, wavelength, o);
    // Skip the first segment (transient); later ones are steady state, up
    // to the partial cycle at each segment end (< 1 wavelength in 100 m).
    for (size_t s = 2; s < segs.size(); ++s)
      EXPECT_NEAR(segs[s].iri_m_per_km, expected, 0.01 * expected)
          << "wavelength " << wavelength << " segment " << s;
  }
  // The golden car peaks near 2.4 m (body-hop) and 15.4 m (body bounce):
  // its gain there exceeds that at 5 m.
  IriOptions o;
  const double g1 = SinusoidIri(1e-3, 2.4, o) * 2.4, g5 = SinusoidIri(1e-3, 5.0, o) * 5.0,
               g15 = SinusoidIri(1e-3, 15.4, o) * 15.4;
  EXPECT_GT(g1, g5);
  EXPECT_GT(g15, g5);
}

TEST(IriTest, AnalyticResponseMatchesScalarQuarterCarAlgebra) {
  // Independent of the state-space form: the quarter car's equations
  //   zs'' = -k2 (zs - zu) - c (zs' - zu')
  //   mu zu'' = k2 (zs - zu) + c (zs' - zu') - k1 (zu - y)
  // solved by hand for y = a exp(i w t); IRI = (2/pi) |i w (Zs - Zu)| / v.
  IriOptions o;
  o.moving_average_m = 0.0;
  const GoldenCar g;
  for (double wavelength : {1.0, 2.4, 5.0, 15.4, 40.0}) {
    const double w = 2.0 * kPi * g.speed_m_per_s / wavelength, a = 1e-3;
    const std::complex<double> iw(0.0, w);
    const std::complex<double> susp = g.k2 + g.c * iw;  // k2 + c s
    const std::complex<double> body = -w * w + susp;    // s^2 + k2 + c s
    const std::complex<double> zu = g.k1 * a / (-g.mu * w * w + g.k1 + susp - susp * susp / body);
    const std::complex<double> zs = susp * zu / body;
    const double expected = (2.0 / kPi) * std::abs(iw * (zs - zu)) / g.speed_m_per_s * 1000.0;
    EXPECT_NEAR(SinusoidIri(a, wavelength, o), expected, 1e-9 * expected) << wavelength;
  }
}

TEST(IriTest, FlatAndInclinedRoadsHaveZeroIri) {
  const Vec y = Vec::LinSpaced(2001, 0.0, 10.0);  // 5 % grade over 200 m
  const auto segs = ComputeIri(y, 0.0, 0.1, IriOptions{});
  ASSERT_EQ(segs.size(), 2u);
  for (const auto& s : segs) EXPECT_NEAR(s.iri_m_per_km, 0.0, 1e-9);
}

TEST(IriTest, SegmentBoundaryBetweenSamplesSplitsTheStep) {
  // Same sinusoid sampled so that boundaries fall on or between samples:
  // IRI must hardly change.
  auto make = [](double dx) {
    const Eigen::Index n = static_cast<Eigen::Index>(330.0 / dx) + 1;
    Vec y(n);
    for (Eigen::Index i = 0; i < n; ++i) y[i] = 0.003 * std::sin(2.0 * kPi * i * dx / 7.0);
    return y;
  };
  IriOptions o;
  o.start_m = 0.0;
  o.moving_average_m = 0.0;
  const auto a = ComputeIri(make(0.25), 0.0, 0.25, o);
  o.start_m = 0.1;  // boundaries at 0.1, 100.1, ...: between samples
  const auto b = ComputeIri(make(0.25), 0.0, 0.25, o);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_NEAR(b[0].start_m, 0.1, 1e-12);
  for (int s = 1; s < 3; ++s)
    EXPECT_NEAR(a[s].iri_m_per_km, b[s].iri_m_per_km, 0.02 * a[s].iri_m_per_km);
}

TEST(IriTest, RefusesProfilesWithoutAWholeSegment) {
  const Vec y = Vec::Zero(100);
  EXPECT_THROW(ComputeIri(y, 0.0, 0.25, IriOptions{}), InputError);
  IriOptions o;
  o.segment_m = -1;
  EXPECT_THROW(o.Validate(), InputError);
}

// IriStream, fed one height at a time, gives ComputeIri's segments bit for
// bit: profiles starting off the segment grid (the first cut between
// samples), with and without the moving average, segments of several
// lengths, the last segment ending at the profile's end or before.
TEST(IriTest, StreamEqualsComputeIriBitForBit) {
  struct Case {
    double x0, dx, segment, average;
    long n;
  };
  for (const Case& c : {Case{0.05, 0.1, 100, 0.25, 20001}, Case{37.33, 0.1, 50, 0.25, 9000},
                        Case{1e5 + 0.77, 0.1, 100, 0.25, 7003}, Case{3, 0.25, 20, 0, 1601},
                        Case{0, 0.1, 100, 0.25, 2001}}) {
    SCOPED_TRACE(c.x0);
    Vec y(c.n);
    for (long i = 0; i < c.n; ++i) {
      const double x = c.x0 + c.dx * static_cast<double>(i);
      y[i] = 0.01 * std::sin(0.7 * x) + 0.003 * std::sin(5.1 * x + 1) + 1e-4 * x;
    }
    IriOptions o;
    o.segment_m = c.segment;
    o.moving_average_m = c.average;
    o.start_m = std::ceil(c.x0 / c.segment) * c.segment;
    const std::vector<IriSegment> whole = ComputeIri(y, c.x0, c.dx, o);
    IriStream s(c.n, c.x0, c.dx, o);
    ASSERT_EQ(s.segments(), static_cast<long>(whole.size()));
    std::vector<IriSegment> got;
    for (long i = 0; i < c.n; ++i) {
      s.Push(y[i]);
      for (const IriSegment& g : s.Take()) got.push_back(g);
      // Sent once the car is past the end (within the moving average's window and a step).
      if (!got.empty()) {
        EXPECT_LE(got.back().end_m, c.x0 + c.dx * static_cast<double>(i) + 1e-9);
      }
    }
    s.Finish();
    ASSERT_EQ(got.size(), whole.size());
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].start_m, whole[k].start_m) << k;
      EXPECT_EQ(got[k].end_m, whole[k].end_m) << k;
      EXPECT_EQ(got[k].iri_m_per_km, whole[k].iri_m_per_km) << k;
      EXPECT_EQ(s.Layout(static_cast<long>(k)).start_m, whole[k].start_m);
    }
  }
  // The layout's refusals are ComputeIri's.
  IriOptions o;
  o.segment_m = 500;
  EXPECT_THROW(IriStream(101, 0, 0.1, o), InputError);
}

}  // namespace
}  // namespace roadprof::road
