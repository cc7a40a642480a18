#include "roadprof/road/iri.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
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
  Require(std::isnan(step_m) || (std::isfinite(step_m) && step_m > 0.0), "step",
          "must be positive (or unset: consecutive segments)");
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
  const bool overlap = !std::isnan(o.step_m) && o.step_m != o.segment_m;
  const double avail = length - std::max(0.0, start_rel);
  const double whole = !overlap ? std::floor(avail / o.segment_m + 1e-9)
                       : avail >= o.segment_m * (1 - 1e-9)
                           ? std::floor((avail - o.segment_m) / o.step_m + 1e-9) + 1
                           : 0.0;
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
  // The simulation is cut into pieces at every segment boundary; a segment's
  // integral is the sum of its pieces. Consecutive segments are one piece
  // each; overlapping ones (step < segment) share pieces.
  std::vector<double> cuts;  // piece boundaries, u from the first sample
  if (!overlap) {
    for (long s = 0; s <= segments; ++s)
      cuts.push_back(s == 0 ? u_start
                            : std::min(u_start + static_cast<double>(s) * seg_u,
                                       static_cast<double>(intervals)));
  } else {
    const double step_u = o.step_m / dx;
    for (long s = 0; s < segments; ++s) {
      cuts.push_back(u_start + static_cast<double>(s) * step_u);
      cuts.push_back(std::min(u_start + static_cast<double>(s) * step_u + seg_u,
                              static_cast<double>(intervals)));
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  }
  std::vector<double> piece_sum;
  piece_sum.reserve(cuts.size());
  for (size_t s = 0; s + 1 < cuts.size(); ++s) {
    const double seg_end = cuts[s + 1];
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
    piece_sum.push_back(sum);
  }
  for (long s = 0; s < segments; ++s) {
    double sum = 0.0;
    double a = start + static_cast<double>(s) * o.segment_m;
    if (!overlap) {
      sum = piece_sum[static_cast<size_t>(s)];
    } else {
      const double step_u = o.step_m / dx;
      const double ua = u_start + static_cast<double>(s) * step_u;
      const double ub = std::min(ua + seg_u, static_cast<double>(intervals));
      const size_t ia =
          static_cast<size_t>(std::lower_bound(cuts.begin(), cuts.end(), ua) - cuts.begin());
      const size_t ib =
          static_cast<size_t>(std::lower_bound(cuts.begin(), cuts.end(), ub) - cuts.begin());
      for (size_t j = ia; j < ib; ++j) sum += piece_sum[j];
      a = start + static_cast<double>(s) * o.step_m;
    }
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

namespace roadprof::road {
namespace {

// The golden car in modal coordinates: A = V diag(lambda) V^-1, Z = V q,
// q' = lambda q + c s(t) with c = V^-1 B, and Z1 - Z3 = Re(g . q).
struct Modes {
  Eigen::Vector4cd lambda, c, g;
  Eigen::Matrix4cd v, v_inv;
};

Modes Decompose(const GoldenCar& car) {
  const Eigen::EigenSolver<Mat4> es(SystemMatrix(car));
  Modes m;
  m.lambda = es.eigenvalues();
  m.v = es.eigenvectors();
  m.v_inv = m.v.inverse();
  m.c = m.v_inv * InputVector(car).cast<std::complex<double>>();
  m.g = (m.v.row(0) - m.v.row(2)).transpose();
  return m;
}

// One step of time tau with the input linear from s0 to s1:
//   q <- e^{lambda tau} q + c (phi1 s0 + phi2 (s1 - s0)),
//   phi1 = int_0^tau e^{lambda (tau - r)} dr       = tau sum z^k / (k+1)!,
//   phi2 = int_0^tau e^{lambda (tau - r)} r/tau dr = tau sum z^k / (k+2)!,
// z = lambda tau; the closed forms (e^z - 1)/lambda and ((e^z - 1)/z - 1)/lambda
// lose digits for small |z|, where the series is used.
struct StepFactors {
  Eigen::Vector4cd e, phi1, phi2;
};

StepFactors Factors(const Modes& m, double tau) {
  StepFactors f;
  for (int k = 0; k < 4; ++k) {
    const std::complex<double> z = m.lambda[k] * tau;
    f.e[k] = std::exp(z);
    if (std::abs(z) < 0.5) {
      std::complex<double> t1 = 1.0, t2 = 0.5, s1 = 0.0, s2 = 0.0;  // z^j/(j+1)!, z^j/(j+2)!
      for (int j = 0; j < 20; ++j) {
        s1 += t1;
        s2 += t2;
        t1 *= z / static_cast<double>(j + 2);
        t2 *= z / static_cast<double>(j + 3);
      }
      f.phi1[k] = tau * s1;
      f.phi2[k] = tau * s2;
    } else {
      f.phi1[k] = (f.e[k] - 1.0) / m.lambda[k];
      f.phi2[k] = ((f.e[k] - 1.0) / z - 1.0) / m.lambda[k];
    }
  }
  return f;
}

// Integral of |d| over a step of length h where d goes linearly from a to b
// (exact for a linear d, including a zero crossing).
double AbsIntegral(double a, double b, double h) {
  if ((a >= 0.0) == (b >= 0.0)) return 0.5 * std::abs(a + b) * h;
  return 0.5 * (a * a + b * b) / std::abs(a - b) * h;
}

// The piecewise-linear profile through (x, y), extended linearly beyond its
// ends (so that the moving average near the ends keeps a straight line
// straight), with its running integral.
class Polyline {
 public:
  Polyline(const Vec& x, const Vec& y) : x_(x), y_(y), area_(x.size()) {
    area_[0] = 0.0;
    for (Eigen::Index i = 1; i < x.size(); ++i)
      area_[i] = area_[i - 1] + 0.5 * (y[i] + y[i - 1]) * (x[i] - x[i - 1]);
  }
  // Index of the segment [x_i, x_{i+1}] used at position p (the end
  // segments extend to infinity).
  Eigen::Index Segment(double p) const {
    const auto* begin = x_.data();
    const auto* it = std::upper_bound(begin, begin + x_.size(), p);
    return std::clamp<Eigen::Index>(static_cast<Eigen::Index>(it - begin) - 1, 0, x_.size() - 2);
  }
  double HeightOn(Eigen::Index i, double p) const {
    return y_[i] + (y_[i + 1] - y_[i]) * (p - x_[i]) / (x_[i + 1] - x_[i]);
  }
  double Height(double p) const { return HeightOn(Segment(p), p); }
  // Integral of the height from x_0 to p (the end segments are linear out
  // to any p, so one trapezoid from the segment's start is exact).
  double Area(double p) const {
    const Eigen::Index i = Segment(p);
    return area_[i] + 0.5 * (y_[i] + HeightOn(i, p)) * (p - x_[i]);
  }

 private:
  const Vec& x_;
  const Vec& y_;
  Vec area_;
};

}  // namespace

std::vector<IriSegment> ComputeIriUneven(const Vec& x_in, const Vec& y, const IriOptions& o) {
  o.Validate();
  const Eigen::Index n = x_in.size();
  Require(n >= 2 && y.size() == n, "profile", "need at least two samples (x and height)");
  for (Eigen::Index i = 0; i < n; ++i)
    Require(std::isfinite(x_in[i]) && std::isfinite(y[i]), "profile", "must be finite");
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(x_in[i] > x_in[i - 1]))
      throw InputError({"", 0, "profile"}, "x must increase: " + FormatNumber(x_in[i], 10) +
                                               " after " + FormatNumber(x_in[i - 1], 10));
  // Positions relative to the first sample (chainages of 1e7 m keep their digits).
  const double x0 = x_in[0];
  const Vec x = x_in.array() - x0;
  const double length = x[n - 1];
  const double start = std::isnan(o.start_m) ? x0 : o.start_m;
  const double a0 = start - x0;
  if (a0 < -1e-9 * length || a0 >= length)
    throw InputError({"", 0, "start"}, "start " + FormatNumber(start, 10) +
                                           " m lies outside the profile [" + FormatNumber(x0, 10) +
                                           ", " + FormatNumber(x0 + length, 10) + "] m");
  const double seg = o.segment_m;
  const double step = std::isnan(o.step_m) ? seg : o.step_m;
  const double avail = length - std::max(0.0, a0);
  const double whole = avail >= seg * (1 - 1e-12) ? std::floor((avail - seg) / step + 1e-9) + 1 : 0;
  if (whole > kMaxIriSegments)
    throw InputError({"", 0, "segment"},
                     FormatNumber(whole) + " segments: above roadprof's limit of " +
                         FormatNumber(kMaxIriSegments) + " (use longer segments or steps)");
  if (whole < 1)
    throw InputError({"", 0, "segment"}, "no whole " + FormatNumber(seg) +
                                             " m segment fits between the start " +
                                             FormatNumber(start, 10) + " m and the profile end " +
                                             FormatNumber(x0 + length, 10) + " m");
  const long segments = static_cast<long>(whole);
  const double begin = std::max(0.0, a0);
  const double finish = std::min(length, begin + static_cast<double>(segments - 1) * step + seg);

  const Polyline poly(x, y);
  const double w = 0.5 * o.moving_average_m;
  // The averaged profile's height and slope: the mean of the polyline over
  // [p - w, p + w], and (Y(p + w) - Y(p - w)) / 2w; no averaging for w = 0.
  auto avg_height = [&](double p) {
    return w > 0.0 ? (poly.Area(p + w) - poly.Area(p - w)) / (2.0 * w) : poly.Height(p);
  };

  // Breakpoints: where the averaged slope changes its law (the samples
  // shifted by +-w, or the samples themselves without averaging), and the
  // segment boundaries, where the integral is read.
  std::vector<double> pts;
  pts.reserve(static_cast<size_t>(2 * n + 2 * segments + 2));
  for (Eigen::Index i = 0; i < n; ++i)
    for (double d : {-w, w})
      if (x[i] + d > begin && x[i] + d < finish) pts.push_back(x[i] + d);
  std::vector<double> bounds;
  for (long k = 0; k < segments; ++k) {
    bounds.push_back(begin + static_cast<double>(k) * step);
    bounds.push_back(std::min(finish, begin + static_cast<double>(k) * step + seg));
  }
  pts.insert(pts.end(), bounds.begin(), bounds.end());
  pts.push_back(begin);
  pts.push_back(finish);
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());

  // Slope of the averaged profile at the ends of the piece [p, q] (linear
  // inside it: each shifted polyline is evaluated on the segment its
  // midpoint lies on, which is right at the breakpoints too).
  auto piece_slopes = [&](double p, double q, double& s0, double& s1) {
    const double mid = 0.5 * (p + q);
    if (w > 0.0) {
      const Eigen::Index hi = poly.Segment(mid + w), lo = poly.Segment(mid - w);
      s0 = (poly.HeightOn(hi, p + w) - poly.HeightOn(lo, p - w)) / (2.0 * w);
      s1 = (poly.HeightOn(hi, q + w) - poly.HeightOn(lo, q - w)) / (2.0 * w);
    } else {
      const Eigen::Index i = poly.Segment(mid);
      s0 = s1 = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    }
  };

  const Modes m = Decompose(o.car);
  const double v = o.car.speed_m_per_s;
  const double init_len = std::min(o.init_length_m, length - begin);
  const double s_init = (avg_height(begin + init_len) - avg_height(begin)) / init_len;
  Eigen::Vector4cd q = m.v_inv * Vec4(s_init, 0.0, s_init, 0.0).cast<std::complex<double>>();
  // Quadrature of |Z1 - Z3|: sub-steps of at most 2 cm (about 1/100 of the
  // wheel-hop wavelength at 80 km/h), d linear within each, so that the
  // integral is exact to ~1e-4 relative whatever the sample spacing.
  constexpr double kMaxSubStep_m = 0.02;
  std::vector<double> cum(pts.size(), 0.0);  // integral of |Z1 - Z3| dx from begin
  // (g^T q, not g.dot(q): dot() conjugates its first argument.)
  double d = (m.g.transpose() * q).real()(0);
  double total = 0.0;
  constexpr size_t kCache = 4;
  std::array<double, kCache> cache_h;
  cache_h.fill(-1.0);
  std::array<StepFactors, kCache> cache_f;
  size_t next_slot = 0;
  for (size_t j = 0; j + 1 < pts.size(); ++j) {
    const double p = pts[j], e = pts[j + 1];
    const double h = e - p;
    double s0, s1;
    piece_slopes(p, e, s0, s1);
    const int sub = std::max(1, static_cast<int>(std::ceil(h / kMaxSubStep_m - 1e-9)));
    const double hs = h / sub;
    // Evenly spaced stretches repeat a few piece lengths: a small cache of
    // the last ones saves the exponentials.
    size_t slot = 0;
    while (slot < kCache && cache_h[slot] != hs) ++slot;
    if (slot == kCache) {
      slot = next_slot;
      next_slot = (next_slot + 1) % kCache;
      cache_h[slot] = hs;
      cache_f[slot] = Factors(m, hs / v);
    }
    const StepFactors& f = cache_f[slot];
    for (int k = 0; k < sub; ++k) {
      const double ua = s0 + (s1 - s0) * static_cast<double>(k) / sub;
      const double ub = s0 + (s1 - s0) * static_cast<double>(k + 1) / sub;
      q = f.e.cwiseProduct(q) + m.c.cwiseProduct(f.phi1 * ua + f.phi2 * (ub - ua));
      const double dn = (m.g.transpose() * q).real()(0);
      total += AbsIntegral(d, dn, hs);
      d = dn;
    }
    cum[j + 1] = total;
  }
  std::vector<IriSegment> out;
  out.reserve(static_cast<size_t>(segments));
  auto cum_at = [&](double p) {
    const auto it = std::lower_bound(pts.begin(), pts.end(), p);
    return cum[static_cast<size_t>(it - pts.begin())];
  };
  for (long k = 0; k < segments; ++k) {
    const double a = bounds[static_cast<size_t>(2 * k)], b = bounds[static_cast<size_t>(2 * k + 1)];
    const double iri = (cum_at(b) - cum_at(a)) / seg * 1000.0;
    if (!std::isfinite(iri))
      throw InputError({"", 0, "profile"},
                       "the IRI overflowed: the profile's heights are not plausible");
    out.push_back({x0 + a, x0 + a + seg, iri});
  }
  return out;
}

}  // namespace roadprof::road
