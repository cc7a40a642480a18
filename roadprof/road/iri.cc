#include "roadprof/road/iri.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/profile.h"
#include "roadprof/road/track_file.h"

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

// Dynamic-size matrices for the exponential: Eigen unrolls its fixed-size
// instantiation at great compile cost, and this is set-up, not a hot loop.
Transition Discretise(const GoldenCar& g, double dt) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(5, 5);
  m.topLeftCorner<4, 4>() = SystemMatrix(g) * dt;
  m.topRightCorner<4, 1>() = InputVector(g) * dt;
  const Eigen::MatrixXd e = m.exp();
  return {e.topLeftCorner<4, 4>(), e.topRightCorner<4, 1>()};
}

// The golden car driven over h_u of a sample interval (in samples) at a
// constant slope: the one-spacing transition (full_s, full_p) when h_u is 1,
// an exact one of the part otherwise. Returns the step's share of the
// integral of |Z1 - Z3| over distance.
double StepCar(const Mat4& full_s, const Vec4& full_p, const GoldenCar& car, double dx, double h_u,
               double slope, Vec4* z) {
  if (std::abs(h_u - 1.0) <= 1e-9) {
    *z = full_s * *z + full_p * slope;
  } else {
    const Transition part = Discretise(car, h_u * dx / car.speed_m_per_s);
    *z = part.s * *z + part.p * slope;
  }
  return std::abs((*z)[0] - (*z)[2]) * h_u * dx;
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

namespace {

// The averaged profile of ComputeIri and its slopes, on the samples.
struct AveragedProfile {
  Vec height;  // [n] moving average of the heights
  Vec slope;   // [n - 1] slope of the average on each sample interval
};

// Centred moving average over the samples within +-base/2 (2h + 1 samples,
// as the reference implementation), the window shrunk symmetrically at the
// profile ends so that the full length is kept and a straight line stays
// straight. Prefix sums make it O(n).
AveragedProfile MovingAverage(const Vec& y, double dx, double base_m) {
  const Eigen::Index n = y.size();
  const Eigen::Index h =
      base_m > 0.0 ? static_cast<Eigen::Index>(std::floor(0.5 * base_m / dx + 1e-9)) : 0;
  Vec prefix(n + 1);
  prefix[0] = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + y[i];
  AveragedProfile a;
  a.height.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index r = std::min({h, i, n - 1 - i});
    a.height[i] = (prefix[i + r + 1] - prefix[i - r]) / static_cast<double>(2 * r + 1);
  }
  a.slope.resize(n - 1);
  for (Eigen::Index i = 0; i + 1 < n; ++i) a.slope[i] = (a.height[i + 1] - a.height[i]) / dx;
  return a;
}

// Where ComputeIri's segments lie. Positions are kept relative to the first
// sample and in units of samples (u = (x - x0) / dx): with x0 = 1e7 m an
// absolute x has ulps of 2e-9 m, and a loop that advances x by dx - and
// compares it with a tolerance of 1e-9 dx - would never reach its target.
struct EvenSegments {
  Eigen::Index intervals = 0;  // sample intervals in the profile
  double length = 0.0;         // m
  double start = 0.0;          // m, absolute: where the first segment starts
  double offset_m = 0.0;       // from the first sample: where the simulation starts
  double u_start = 0.0;        // u of the first segment's start
  double seg_u = 0.0;          // segment length in samples
  double step_u = 0.0;         // segment step in samples (overlapping segments)
  bool overlap = false;        // the segments step by step_m != segment_m
  long count = 0;
};

// The segments that fit the profile; InputError for a start outside it, a
// segment shorter than the spacing, none or too many.
EvenSegments LayOutEvenSegments(Eigen::Index n, double x0, double dx, const IriOptions& o) {
  EvenSegments s;
  s.intervals = n - 1;
  s.length = static_cast<double>(s.intervals) * dx;
  const double x_end = x0 + s.length;
  s.start = std::isnan(o.start_m) ? x0 : o.start_m;
  const double start_rel = s.start - x0;
  if (start_rel < -1e-9 * dx || start_rel >= s.length)
    throw InputError({"", 0, "start"}, "start " + FormatNumber(s.start, 10) +
                                           " m lies outside the profile [" + FormatNumber(x0, 10) +
                                           ", " + FormatNumber(x_end, 10) + "] m");
  if (o.segment_m < dx)
    throw InputError({"", 0, "segment"}, "segment " + FormatNumber(o.segment_m) +
                                             " m is shorter than the sample spacing " +
                                             FormatNumber(dx) + " m");
  s.overlap = !std::isnan(o.step_m) && o.step_m != o.segment_m;
  const double avail = s.length - std::max(0.0, start_rel);
  const double whole = !s.overlap ? std::floor(avail / o.segment_m + 1e-9)
                       : avail >= o.segment_m * (1 - 1e-9)
                           ? std::floor((avail - o.segment_m) / o.step_m + 1e-9) + 1
                           : 0.0;
  if (whole > kMaxIriSegments)
    throw InputError({"", 0, "segment"},
                     FormatNumber(whole) + " segments of " + FormatNumber(o.segment_m) +
                         " m: above roadprof's limit of " + FormatNumber(kMaxIriSegments) +
                         " (use longer segments)");
  s.count = static_cast<long>(whole);
  if (s.count < 1) {
    char buf[200];
    std::snprintf(
        buf, sizeof buf,
        "no whole %.6g m segment fits between the start %.10g m and the profile end %.10g m",
        o.segment_m, s.start, x_end);
    throw InputError({"", 0, "segment"}, buf);
  }
  s.offset_m = std::max(0.0, start_rel);
  s.u_start = std::max(0.0, start_rel / dx);
  s.seg_u = o.segment_m / dx;
  if (s.overlap) s.step_u = o.step_m / dx;
  return s;
}

// The golden car's start state: at rest on the averaged slope over the
// first init_length_m.
Vec4 InitialState(const AveragedProfile& a, const EvenSegments& s, double dx, const IriOptions& o) {
  // Averaged profile height at u samples from the first, linear between samples.
  auto averaged_height = [&](double u) {
    u = std::clamp(u, 0.0, static_cast<double>(s.intervals));
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(u), s.intervals - 1);
    return a.height[i] + (u - static_cast<double>(i)) * (a.height[i + 1] - a.height[i]);
  };
  const double init_len = std::min(o.init_length_m, s.length - s.offset_m);
  const double s0 =
      (averaged_height(s.u_start + init_len / dx) - averaged_height(s.u_start)) / init_len;
  return Vec4(s0, 0.0, s0, 0.0);
}

// The simulation is cut into pieces at every segment boundary; a segment's
// integral is the sum of its pieces. Consecutive segments are one piece
// each; overlapping ones (step < segment) share pieces. Returns the piece
// boundaries, u from the first sample, increasing.
std::vector<double> PieceBoundaries(const EvenSegments& s) {
  const double end = static_cast<double>(s.intervals);
  std::vector<double> cuts;
  if (!s.overlap) {
    for (long k = 0; k <= s.count; ++k)
      cuts.push_back(k == 0 ? s.u_start
                            : std::min(s.u_start + static_cast<double>(k) * s.seg_u, end));
    return cuts;
  }
  for (long k = 0; k < s.count; ++k) {
    cuts.push_back(s.u_start + static_cast<double>(k) * s.step_u);
    cuts.push_back(std::min(s.u_start + static_cast<double>(k) * s.step_u + s.seg_u, end));
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  return cuts;
}

// Runs the golden car over the averaged slopes from the first cut to the
// last; returns the integral of |Z1 - Z3| over distance on each piece.
std::vector<double> SimulatePieces(const Vec& slope, const std::vector<double>& cuts, Vec4 z,
                                   double dx, const GoldenCar& car) {
  const Eigen::Index intervals = slope.size();
  const double v = car.speed_m_per_s;
  const Transition full = Discretise(car, dx / v);
  // The current interval i and the position u in it: every pass of the inner
  // loop either moves to the next interval or ends the piece, so the loop
  // ends whatever the rounding.
  double u = cuts.front();
  Eigen::Index i =
      std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(u + 1e-9)), intervals - 1);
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
      if (h_u > 0.0) sum += StepCar(full.s, full.p, car, dx, h_u, slope[i], &z);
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
  return piece_sum;
}

// Each segment's IRI from the integrals over its pieces.
std::vector<IriSegment> SumSegments(const EvenSegments& s, const std::vector<double>& cuts,
                                    const std::vector<double>& piece_sum, const IriOptions& o) {
  std::vector<IriSegment> out;
  out.reserve(static_cast<size_t>(s.count));
  for (long k = 0; k < s.count; ++k) {
    double sum = 0.0;
    double a = s.start + static_cast<double>(k) * o.segment_m;
    if (!s.overlap) {
      sum = piece_sum[static_cast<size_t>(k)];
    } else {
      const double ua = s.u_start + static_cast<double>(k) * s.step_u;
      const double ub = std::min(ua + s.seg_u, static_cast<double>(s.intervals));
      const size_t ia =
          static_cast<size_t>(std::lower_bound(cuts.begin(), cuts.end(), ua) - cuts.begin());
      const size_t ib =
          static_cast<size_t>(std::lower_bound(cuts.begin(), cuts.end(), ub) - cuts.begin());
      for (size_t j = ia; j < ib; ++j) sum += piece_sum[j];
      a = s.start + static_cast<double>(k) * o.step_m;
    }
    out.push_back({a, a + o.segment_m, sum / o.segment_m * 1000.0});
  }
  return out;
}

void RequireFiniteIri(double iri_m_per_km) {
  if (!std::isfinite(iri_m_per_km))
    throw InputError({"", 0, "profile"},
                     "the IRI overflowed: the profile's heights are not plausible");
}

}  // namespace

std::vector<IriSegment> ComputeIri(const Vec& y, double x0, double dx, const IriOptions& o) {
  o.Validate();
  Require(std::isfinite(dx) && dx > 0.0, "spacing", "must be positive");
  Require(y.size() >= 2, "profile", "need at least two samples");
  const AveragedProfile averaged = MovingAverage(y, dx, o.moving_average_m);
  const EvenSegments segments = LayOutEvenSegments(y.size(), x0, dx, o);
  const Vec4 z0 = InitialState(averaged, segments, dx, o);
  const std::vector<double> cuts = PieceBoundaries(segments);
  const std::vector<double> piece_sum = SimulatePieces(averaged.slope, cuts, z0, dx, o.car);
  std::vector<IriSegment> out = SumSegments(segments, cuts, piece_sum, o);
  for (const IriSegment& seg : out) RequireFiniteIri(seg.iri_m_per_km);
  return out;
}

IriStream::IriStream(long samples, double x0_m, double spacing_m, const IriOptions& o)
    : n_(samples), x0_(x0_m), dx_(spacing_m), o_(o) {
  // ComputeIri's checks and layout, in its order.
  o.Validate();
  Require(std::isfinite(spacing_m) && spacing_m > 0.0, "spacing", "must be positive");
  Require(samples >= 2, "profile", "need at least two samples");
  ROADPROF_CHECK(std::isnan(o.step_m) || o.step_m == o.segment_m,
                 "IriStream takes consecutive segments only");
  const EvenSegments s = LayOutEvenSegments(samples, x0_m, spacing_m, o);
  count_ = s.count;
  intervals_ = s.intervals;
  length_ = s.length;
  start_ = s.start;
  offset_m_ = s.offset_m;
  u_start_ = s.u_start;
  seg_u_ = s.seg_u;
  h_ = o.moving_average_m > 0.0
           ? static_cast<long>(std::floor(0.5 * o.moving_average_m / spacing_m + 1e-9))
           : 0;
  const Transition full = Discretise(o.car, spacing_m / o.car.speed_m_per_s);
  full_s_ = full.s;
  full_p_ = full.p;
  prefix_.push_back(0.0);
  u_ = Cut(0);
  i_ = std::min<long>(static_cast<long>(std::floor(u_ + 1e-9)), intervals_ - 1);
}

double IriStream::Cut(long k) const {
  return k == 0 ? u_start_
                : std::min(u_start_ + static_cast<double>(k) * seg_u_,
                           static_cast<double>(intervals_));
}

IriSegment IriStream::Layout(long k) const {
  const double a = start_ + static_cast<double>(k) * o_.segment_m;
  return {a, a + o_.segment_m, 0.0};
}

void IriStream::Push(double y) {
  ROADPROF_CHECK(pushed_ < n_, "more heights than the profile's samples");
  prefix_.push_back(prefix_.back() + y);
  ++pushed_;
  // MovingAverage's heights whose window is complete.
  while (heights_ < n_) {
    const long i = heights_;
    const long r = std::min({h_, i, n_ - 1 - i});
    if (i + r + 1 > pushed_) break;
    height_.push_back((prefix_[static_cast<size_t>(i + r + 1 - prefix_base_)] -
                       prefix_[static_cast<size_t>(i - r - prefix_base_)]) /
                      static_cast<double>(2 * r + 1));
    ++heights_;
  }
  while (prefix_base_ < heights_ - h_) {
    prefix_.pop_front();
    ++prefix_base_;
  }
  Run();
}

// InitialState and SimulatePieces, resumed as the heights come.
void IriStream::Run() {
  auto height = [this](long i) { return height_[static_cast<size_t>(i - height_base_)]; };
  if (!started_) {
    auto index = [this](double u) {
      u = std::clamp(u, 0.0, static_cast<double>(intervals_));
      return std::min<long>(static_cast<long>(u), intervals_ - 1);
    };
    const double init_len = std::min(o_.init_length_m, length_ - offset_m_);
    if (heights_ <= index(u_start_ + init_len / dx_) + 1) return;
    auto averaged_height = [&](double u) {
      u = std::clamp(u, 0.0, static_cast<double>(intervals_));
      const long i = std::min<long>(static_cast<long>(u), intervals_ - 1);
      return height(i) + (u - static_cast<double>(i)) * (height(i + 1) - height(i));
    };
    const double s0 =
        (averaged_height(u_start_ + init_len / dx_) - averaged_height(u_start_)) / init_len;
    z_ = Vec4(s0, 0.0, s0, 0.0);
    started_ = true;
  }
  while (piece_ < count_ && i_ + 1 < heights_) {
    const double seg_end = Cut(piece_ + 1);
    const double interval_end = static_cast<double>(i_ + 1);
    const bool last = seg_end <= interval_end + 1e-9 || i_ + 1 >= intervals_;
    const double next = last ? std::min(seg_end, interval_end) : interval_end;
    const double h_u = next - u_;
    if (h_u > 0.0) {
      const double slope = (height(i_ + 1) - height(i_)) / dx_;
      sum_ += StepCar(full_s_, full_p_, o_.car, dx_, h_u, slope, &z_);
    }
    if (next >= interval_end - 1e-9 && i_ + 1 < intervals_) {
      ++i_;
      u_ = static_cast<double>(i_);
    } else {
      u_ = next;
    }
    if (last) {
      IriSegment seg = Layout(piece_);
      seg.iri_m_per_km = sum_ / o_.segment_m * 1000.0;
      RequireFiniteIri(seg.iri_m_per_km);
      done_.push_back(seg);
      sum_ = 0.0;
      ++piece_;
    }
  }
  while (height_base_ < i_) {
    height_.pop_front();
    ++height_base_;
  }
}

std::vector<IriSegment> IriStream::Take() {
  std::vector<IriSegment> out;
  out.swap(done_);
  return out;
}

void IriStream::Finish() const {
  ROADPROF_CHECK(pushed_ == n_ && piece_ == count_, "IriStream finished before its last height");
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
  const Eigen::EigenSolver<Eigen::MatrixXd> es(
      Eigen::MatrixXd(SystemMatrix(car)));  // dynamic: compile time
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

// The profile averaged over a base of 2w: height and slope, the mean of the
// polyline over [p - w, p + w] and (Y(p + w) - Y(p - w)) / 2w; no averaging
// for w = 0.
struct AveragedPolyline {
  const Vec& x;
  const Vec& y;
  const Polyline& poly;
  double w;

  double Height(double p) const {
    return w > 0.0 ? (poly.Area(p + w) - poly.Area(p - w)) / (2.0 * w) : poly.Height(p);
  }
  // Slope at the ends of the piece [p, q] (linear inside it: each shifted
  // polyline is evaluated on the segment its midpoint lies on, which is
  // right at the breakpoints too).
  void PieceSlopes(double p, double q, double& s0, double& s1) const {
    const double mid = 0.5 * (p + q);
    if (w > 0.0) {
      const Eigen::Index hi = poly.Segment(mid + w), lo = poly.Segment(mid - w);
      s0 = (poly.HeightOn(hi, p + w) - poly.HeightOn(lo, p - w)) / (2.0 * w);
      s1 = (poly.HeightOn(hi, q + w) - poly.HeightOn(lo, q - w)) / (2.0 * w);
    } else {
      const Eigen::Index i = poly.Segment(mid);
      s0 = s1 = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    }
  }
};

void RequireIncreasingProfile(const Vec& x, const Vec& y) {
  const Eigen::Index n = x.size();
  Require(n >= 2 && y.size() == n, "profile", "need at least two samples (x and height)");
  for (Eigen::Index i = 0; i < n; ++i)
    Require(std::isfinite(x[i]) && std::isfinite(y[i]), "profile", "must be finite");
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(x[i] > x[i - 1]))
      throw InputError({"", 0, "profile"}, "x must increase: " + FormatNumber(x[i], 10) +
                                               " after " + FormatNumber(x[i - 1], 10));
}

// Where ComputeIriUneven's segments lie, in m from the first sample.
struct UnevenSegments {
  double begin = 0.0;   // the first segment's start
  double finish = 0.0;  // the last segment's end (or the profile's)
  double step = 0.0;    // from one segment's start to the next
  long count = 0;
  std::vector<double> bounds;  // [2 count] start and end of each segment
};

// The segments that fit the profile of `length` m from x0; InputError for
// a start outside it, none or too many.
UnevenSegments LayOutUnevenSegments(double x0, double length, const IriOptions& o) {
  const double start = std::isnan(o.start_m) ? x0 : o.start_m;
  const double a0 = start - x0;
  if (a0 < -1e-9 * length || a0 >= length)
    throw InputError({"", 0, "start"}, "start " + FormatNumber(start, 10) +
                                           " m lies outside the profile [" + FormatNumber(x0, 10) +
                                           ", " + FormatNumber(x0 + length, 10) + "] m");
  const double seg = o.segment_m;
  UnevenSegments s;
  s.step = std::isnan(o.step_m) ? seg : o.step_m;
  const double avail = length - std::max(0.0, a0);
  const double whole =
      avail >= seg * (1 - 1e-12) ? std::floor((avail - seg) / s.step + 1e-9) + 1 : 0;
  if (whole > kMaxIriSegments)
    throw InputError({"", 0, "segment"},
                     FormatNumber(whole) + " segments: above roadprof's limit of " +
                         FormatNumber(kMaxIriSegments) + " (use longer segments or steps)");
  if (whole < 1)
    throw InputError({"", 0, "segment"}, "no whole " + FormatNumber(seg) +
                                             " m segment fits between the start " +
                                             FormatNumber(start, 10) + " m and the profile end " +
                                             FormatNumber(x0 + length, 10) + " m");
  s.count = static_cast<long>(whole);
  s.begin = std::max(0.0, a0);
  s.finish = std::min(length, s.begin + static_cast<double>(s.count - 1) * s.step + seg);
  for (long k = 0; k < s.count; ++k) {
    s.bounds.push_back(s.begin + static_cast<double>(k) * s.step);
    s.bounds.push_back(std::min(s.finish, s.begin + static_cast<double>(k) * s.step + seg));
  }
  return s;
}

// Breakpoints, increasing: where the averaged slope changes its law (the
// samples shifted by +-w, or the samples themselves without averaging), and
// the segment boundaries, where the integral is read. `law` lists the
// first kind, increasing (the slope is linear between two of them, so the
// car's transient starts only there).
struct BreakpointList {
  std::vector<double> pts;
  std::vector<double> law;
};

BreakpointList Breakpoints(const Vec& x, double w, const UnevenSegments& s) {
  BreakpointList b;
  std::vector<double>& pts = b.pts;
  pts.reserve(static_cast<size_t>(2 * x.size() + 2 * s.count + 2));
  for (Eigen::Index i = 0; i < x.size(); ++i)
    for (double d : {-w, w})
      if (x[i] + d > s.begin && x[i] + d < s.finish) pts.push_back(x[i] + d);
  b.law = pts;
  b.law.push_back(s.begin);  // where the simulation starts
  std::sort(b.law.begin(), b.law.end());
  pts.insert(pts.end(), s.bounds.begin(), s.bounds.end());
  pts.push_back(s.begin);
  pts.push_back(s.finish);
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  return b;
}

// The distance after which the golden car's transient has decayed to 1e-17
// of its start (e^{Re(lambda) t} for the slowest mode, t = distance / v):
// from there on, on a linear slope, Z1 - Z3 is the steady response, itself
// linear in distance (the particular solution -c s / lambda - c s' /
// lambda^2 of q' = lambda q + c s), so one exact step and the exact
// integral of a linear |d| replace the 2 cm sub-steps. About 290 m at 80
// km/h. This bounds the work by the samples and segments, not by the
// profile's length over 2 cm.
double SettleDistance(const Modes& m, double speed_m_per_s) {
  double slowest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) slowest = std::min(slowest, -m.lambda[k].real());
  return speed_m_per_s * std::log(1e17) / slowest;
}

// The step factors of the last few sub-step lengths: evenly spaced
// stretches repeat a few piece lengths, and the cache saves the
// exponentials.
class FactorCache {
 public:
  FactorCache(const Modes& m, double speed_m_per_s) : m_(m), v_(speed_m_per_s) { h_.fill(-1.0); }
  const StepFactors& For(double h) {
    size_t slot = 0;
    while (slot < kSize && h_[slot] != h) ++slot;
    if (slot == kSize) {
      slot = next_;
      next_ = (next_ + 1) % kSize;
      h_[slot] = h;
      f_[slot] = Factors(m_, h / v_);
    }
    return f_[slot];
  }

 private:
  static constexpr size_t kSize = 4;
  const Modes& m_;
  double v_;
  std::array<double, kSize> h_;
  std::array<StepFactors, kSize> f_;
  size_t next_ = 0;
};

// Runs the golden car (in modal coordinates) over the averaged profile from
// pts.front() to pts.back(); returns the integral of |Z1 - Z3| dx from the
// first breakpoint to each.
std::vector<double> IntegrateModes(const AveragedPolyline& a, const BreakpointList& breaks,
                                   double length, const IriOptions& o) {
  const std::vector<double>& pts = breaks.pts;
  const Modes m = Decompose(o.car);
  const double settle_m = SettleDistance(m, o.car.speed_m_per_s);
  size_t next_law = 0;  // breaks.law[next_law] is the first law change after the piece's start
  double law_start = pts.front();
  const double begin = pts.front();
  const double init_len = std::min(o.init_length_m, length - begin);
  const double s_init = (a.Height(begin + init_len) - a.Height(begin)) / init_len;
  Eigen::Vector4cd q = m.v_inv * Vec4(s_init, 0.0, s_init, 0.0).cast<std::complex<double>>();
  // Quadrature of |Z1 - Z3|: sub-steps of at most 2 cm (about 1/100 of the
  // wheel-hop wavelength at 80 km/h), d linear within each, so that the
  // integral is exact to ~1e-4 relative whatever the sample spacing.
  constexpr double kMaxSubStep_m = 0.02;
  std::vector<double> cum(pts.size(), 0.0);
  // (g^T q, not g.dot(q): dot() conjugates its first argument.)
  double d = (m.g.transpose() * q).real()(0);
  double total = 0.0;
  FactorCache cache(m, o.car.speed_m_per_s);
  for (size_t j = 0; j + 1 < pts.size(); ++j) {
    const double p = pts[j], e = pts[j + 1];
    while (next_law < breaks.law.size() && breaks.law[next_law] <= p)
      law_start = breaks.law[next_law++];
    const double h = e - p;
    double s0, s1;
    a.PieceSlopes(p, e, s0, s1);
    // The part of the piece within settle_m of the last law change is
    // sub-stepped; the rest (settled, SettleDistance) is one exact step.
    const double settled_at = law_start + settle_m;
    const double pe = std::clamp(settled_at, p, e);
    const double se = pe == e ? s1 : s0 + (s1 - s0) * (pe - p) / h;
    if (pe > p) {
      const double hp = pe - p;
      const int sub = std::max(1, static_cast<int>(std::ceil(hp / kMaxSubStep_m - 1e-9)));
      const double hs = hp / sub;
      const StepFactors& f = cache.For(hs);
      for (int k = 0; k < sub; ++k) {
        const double ua = s0 + (se - s0) * static_cast<double>(k) / sub;
        const double ub = s0 + (se - s0) * static_cast<double>(k + 1) / sub;
        q = f.e.cwiseProduct(q) + m.c.cwiseProduct(f.phi1 * ua + f.phi2 * (ub - ua));
        const double dn = (m.g.transpose() * q).real()(0);
        total += AbsIntegral(d, dn, hs);
        d = dn;
      }
    }
    if (pe < e) {
      const StepFactors f = Factors(m, (e - pe) / o.car.speed_m_per_s);
      q = f.e.cwiseProduct(q) + m.c.cwiseProduct(f.phi1 * se + f.phi2 * (s1 - se));
      const double dn = (m.g.transpose() * q).real()(0);
      total += AbsIntegral(d, dn, e - pe);
      d = dn;
    }
    cum[j + 1] = total;
  }
  return cum;
}

}  // namespace

std::vector<IriSegment> ComputeIriUneven(const Vec& x_in, const Vec& y, const IriOptions& o) {
  o.Validate();
  RequireIncreasingProfile(x_in, y);
  // Positions relative to the first sample (chainages of 1e7 m keep their digits).
  const double x0 = x_in[0];
  const Vec x = x_in.array() - x0;
  const double length = x[x.size() - 1];
  const UnevenSegments segments = LayOutUnevenSegments(x0, length, o);
  const Polyline poly(x, y);
  const AveragedPolyline averaged{x, y, poly, 0.5 * o.moving_average_m};
  const BreakpointList breaks = Breakpoints(x, averaged.w, segments);
  const std::vector<double>& pts = breaks.pts;
  const std::vector<double> cum = IntegrateModes(averaged, breaks, length, o);
  auto cum_at = [&](double p) {
    const auto it = std::lower_bound(pts.begin(), pts.end(), p);
    return cum[static_cast<size_t>(it - pts.begin())];
  };
  std::vector<IriSegment> out;
  out.reserve(static_cast<size_t>(segments.count));
  for (long k = 0; k < segments.count; ++k) {
    const double a = segments.bounds[static_cast<size_t>(2 * k)];
    const double b = segments.bounds[static_cast<size_t>(2 * k + 1)];
    const double iri = (cum_at(b) - cum_at(a)) / o.segment_m * 1000.0;
    RequireFiniteIri(iri);
    out.push_back({x0 + a, x0 + a + o.segment_m, iri});
  }
  return out;
}

IriMethod ParseIriMethod(std::string_view text, std::string_view field) {
  if (text == "auto") return IriMethod::kAuto;
  if (text == "astm") return IriMethod::kAstm;
  if (text == "exact") return IriMethod::kExact;
  throw InputError({"", 0, std::string(field)},
                   "expected auto, astm or exact, got " + QuoteForMessage(text));
}

std::vector<IriSegment> ComputeIriEvenly(const Vec& height_m, double x0_m, double spacing_m,
                                         IriMethod method, const IriOptions& options) {
  if (method != IriMethod::kExact) return ComputeIri(height_m, x0_m, spacing_m, options);
  const Eigen::Index n = height_m.size();
  const Vec x = (Vec::LinSpaced(n, 0.0, static_cast<double>(n - 1)) * spacing_m).array() + x0_m;
  return ComputeIriUneven(x, height_m, options);
}

std::vector<IriSegment> IriOfSamples(const Vec& x_m, const Vec& height_m, IriMethod method,
                                     const IriOptions& options, const std::string& source) {
  Require(x_m.size() == height_m.size(), "z_m", "needs one height per position of x_m");
  Track t;
  try {
    t = MakeTrack(x_m, height_m, source, "x_m", "z_m");
  } catch (const InputError& first) {
    // Not evenly spaced (or not a track at all): the exact method's samples,
    // if they are within the road's limits; else the first error stands.
    if (method == IriMethod::kAstm || x_m.size() < 2) throw;
    try {
      io::RequireIncreasing(x_m, source, "x_m");
      RequireRoadPositions(x_m, source, {}, "x_m");
      for (Eigen::Index i = 0; i < height_m.size(); ++i)
        Require(std::abs(height_m[i]) <= kMaxRoadHeight_m, "z_m",
                "value " + FormatNumber(height_m[i]) + " is outside +-" +
                    FormatNumber(kMaxRoadHeight_m) + " (a road height in m)");
    } catch (const InputError&) {
      throw first;
    }
    options.Validate();
    return ComputeIriUneven(x_m, height_m, options);
  }
  options.Validate();
  return ComputeIriEvenly(t.values, t.x0, t.spacing, method, options);
}

}  // namespace roadprof::road
