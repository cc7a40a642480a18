#include "roadprof/road/iri.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"

namespace roadprof::road {
namespace {

using Mat4 = Eigen::Matrix4d;
using Vec4 = Eigen::Vector4d;

Mat4 SystemMatrix(const GoldenCar& g) {
  Mat4 a;
  a << 0, 1, 0, 0, -g.k2, -g.c, g.k2, g.c, 0, 0, 0, 1, g.k2 / g.mu, g.c / g.mu,
      -(g.k1 + g.k2) / g.mu, -g.c / g.mu;
  return a;
}

Vec4 InputVector(const GoldenCar& g) { return Vec4(0, 0, 0, g.k1 / g.mu); }

// Exact zero-order-hold transition over dt: exp([[A B];[0 0]] dt) = [[S P];[0 1]].
struct Transition {
  Mat4 s;
  Vec4 p;
};

Transition Discretise(const GoldenCar& g, double dt) {
  Eigen::Matrix<double, 5, 5> m = Eigen::Matrix<double, 5, 5>::Zero();
  m.topLeftCorner<4, 4>() = SystemMatrix(g) * dt;
  m.topRightCorner<4, 1>() = InputVector(g) * dt;
  const Eigen::Matrix<double, 5, 5> e = m.exp();
  return {e.topLeftCorner<4, 4>(), e.topRightCorner<4, 1>()};
}

}  // namespace

void IriOptions::Validate() const {
  Require(std::isfinite(segment_m) && segment_m > 0.0, "segment", "must be positive");
  Require(std::isnan(start_m) || std::isfinite(start_m), "start", "must be finite");
  Require(std::isfinite(moving_average_m) && moving_average_m >= 0.0, "moving_average",
          "must be >= 0");
  Require(std::isfinite(init_length_m) && init_length_m > 0.0, "init_length", "must be positive");
  Require(car.speed_m_per_s > 0.0 && car.mu > 0.0 && car.k1 > 0.0 && car.k2 > 0.0 && car.c >= 0.0,
          "car", "golden-car parameters must be positive");
}

std::vector<IriSegment> ComputeIri(const Vec& y, double x0, double dx, const IriOptions& o) {
  o.Validate();
  Require(std::isfinite(dx) && dx > 0.0, "spacing", "must be positive");
  Require(y.size() >= 2, "profile", "need at least two samples");
  const Eigen::Index n = y.size();
  // Centred moving average over the samples within +-base/2 (2h + 1 samples,
  // as the reference implementation), the window shrunk symmetrically at the
  // profile ends so that the full length is kept and a straight line stays
  // straight. Prefix sums make it O(n).
  const Eigen::Index h =
      o.moving_average_m > 0.0
          ? static_cast<Eigen::Index>(std::floor(0.5 * o.moving_average_m / dx + 1e-9))
          : 0;
  Vec prefix(n + 1);
  prefix[0] = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + y[i];
  Vec avg(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index r = std::min({h, i, n - 1 - i});
    avg[i] = (prefix[i + r + 1] - prefix[i - r]) / static_cast<double>(2 * r + 1);
  }
  const Eigen::Index intervals = n - 1;
  Vec slope(intervals);
  for (Eigen::Index i = 0; i < intervals; ++i) slope[i] = (avg[i + 1] - avg[i]) / dx;
  // Positions are kept relative to the first sample and in units of samples
  // (u = (x - x0) / dx): with x0 = 1e7 m an absolute x has ulps of 2e-9 m,
  // and a loop that advances x by dx - and compares it with a tolerance of
  // 1e-9 dx - would never reach its target.
  const double length = static_cast<double>(intervals) * dx;
  const double x_end = x0 + length;
  const double start = std::isnan(o.start_m) ? x0 : o.start_m;
  const double start_rel = start - x0;
  if (start_rel < -1e-9 * dx || start_rel >= length)
    throw InputError({"", 0, "start"}, "start " + FormatNumber(start, 10) +
                                           " m lies outside the profile [" + FormatNumber(x0, 10) +
                                           ", " + FormatNumber(x_end, 10) + "] m");
  if (o.segment_m < dx)
    throw InputError({"", 0, "segment"}, "segment " + FormatNumber(o.segment_m) +
                                             " m is shorter than the sample spacing " +
                                             FormatNumber(dx) + " m");
  const double whole = std::floor((length - std::max(0.0, start_rel)) / o.segment_m + 1e-9);
  if (whole > kMaxIriSegments)
    throw InputError({"", 0, "segment"},
                     FormatNumber(whole) + " segments of " + FormatNumber(o.segment_m) +
                         " m: above roadprof's limit of " + FormatNumber(kMaxIriSegments) +
                         " (use longer segments)");
  const long segments = static_cast<long>(whole);
  if (segments < 1) {
    char buf[200];
    std::snprintf(
        buf, sizeof buf,
        "no whole %.6g m segment fits between the start %.10g m and the profile end %.10g m",
        o.segment_m, start, x_end);
    throw InputError({"", 0, "segment"}, buf);
  }

  // Averaged profile height at u samples from the first, linear between samples.
  auto averaged_height = [&](double u) {
    u = std::clamp(u, 0.0, static_cast<double>(intervals));
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(u), intervals - 1);
    return avg[i] + (u - static_cast<double>(i)) * (avg[i + 1] - avg[i]);
  };
  const double u_start = std::max(0.0, start_rel / dx);
  const double init_len = std::min(o.init_length_m, length - std::max(0.0, start_rel));
  const double s0 =
      (averaged_height(u_start + init_len / dx) - averaged_height(u_start)) / init_len;
  Vec4 z(s0, 0.0, s0, 0.0);

  const double v = o.car.speed_m_per_s;
  const Transition full = Discretise(o.car, dx / v);
  std::vector<IriSegment> out;
  out.reserve(static_cast<size_t>(segments));
  // The current interval i and the position u in it: every pass of the inner
  // loop either moves to the next interval or ends the segment, so the loop
  // ends whatever the rounding.
  Eigen::Index i =
      std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(u_start + 1e-9)), intervals - 1);
  double u = u_start;
  const double seg_u = o.segment_m / dx;
  for (long s = 0; s < segments; ++s) {
    const double seg_end =
        std::min(u_start + static_cast<double>(s + 1) * seg_u, static_cast<double>(intervals));
    double sum = 0.0;  // integral of |Z1 - Z3| over distance
    while (true) {
      const double interval_end = static_cast<double>(i + 1);
      const bool last = seg_end <= interval_end + 1e-9 || i + 1 >= intervals;
      const double next = last ? std::min(seg_end, interval_end) : interval_end;
      const double h_u = next - u;  // step, in samples
      if (h_u > 0.0) {
        if (std::abs(h_u - 1.0) <= 1e-9) {
          z = full.s * z + full.p * slope[i];
        } else {
          const Transition part = Discretise(o.car, h_u * dx / v);
          z = part.s * z + part.p * slope[i];
        }
        sum += std::abs(z[0] - z[2]) * h_u * dx;
      }
      if (next >= interval_end - 1e-9 && i + 1 < intervals) {
        ++i;
        u = static_cast<double>(i);
      } else {
        u = next;
      }
      if (last) break;
    }
    const double a = start + static_cast<double>(s) * o.segment_m;
    out.push_back({a, a + o.segment_m, sum / o.segment_m * 1000.0});
  }
  for (const IriSegment& seg : out)
    if (!std::isfinite(seg.iri_m_per_km))
      throw InputError({"", 0, "profile"},
                       "the IRI overflowed: the profile's heights are not plausible");
  return out;
}

double SinusoidIri(double amplitude_m, double wavelength_m, const IriOptions& o) {
  o.Validate();
  const double v = o.car.speed_m_per_s;
  const double omega = 2.0 * kPi * v / wavelength_m;
  const Mat4 a = SystemMatrix(o.car);
  const Vec4 b = InputVector(o.car);
  const Eigen::Matrix4cd m = std::complex<double>(0.0, omega) * Eigen::Matrix4cd::Identity() -
                             a.cast<std::complex<double>>();
  const Eigen::Vector4cd h = m.partialPivLu().solve(b.cast<std::complex<double>>());
  const double gain = std::abs(h[0] - h[2]);
  double sinc = 1.0;
  if (o.moving_average_m > 0.0) {
    const double arg = kPi * o.moving_average_m / wavelength_m;
    sinc = std::abs(std::sin(arg) / arg);
  }
  const double slope_amplitude = 2.0 * kPi * amplitude_m / wavelength_m;
  return (2.0 / kPi) * gain * sinc * slope_amplitude * 1000.0;
}

}  // namespace roadprof::road
