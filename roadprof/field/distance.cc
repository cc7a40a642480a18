#include "roadprof/field/distance.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/signal/fft.h"

namespace roadprof::field {

namespace {

// GridInside's points: whole bins between the first and last positions.
double GridPoints(double first_x_m, double last_x_m, double spacing_m) {
  return std::floor((last_x_m - first_x_m) / spacing_m * (1 + 1e-12));
}

}  // namespace

DistanceGrid GridBetween(double first_x_m, double last_x_m, double spacing_m) {
  DistanceGrid g;
  g.spacing_m = spacing_m;
  if (!(spacing_m > 0) || !(last_x_m > first_x_m)) return g;
  g.x0_m = first_x_m + spacing_m / 2;
  g.size = static_cast<long>(GridPoints(first_x_m, last_x_m, spacing_m));
  return g;
}

DistanceGrid GridInside(const Vec& x_m, double spacing_m, const std::string& source) {
  DistanceGrid g;
  g.spacing_m = spacing_m;
  if (x_m.size() < 2 || !(spacing_m > 0)) return g;
  g.x0_m = x_m(0) + spacing_m / 2;
  const double span = x_m(x_m.size() - 1) - x_m(0);
  const double points = GridPoints(x_m(0), x_m(x_m.size() - 1), spacing_m);
  if (!(points <= kMaxGridPoints))
    throw InputError({source, 0, "x_m"}, "the run covers " + FormatNumber(span) + " m: at " +
                                             FormatNumber(spacing_m) + " m that is " +
                                             FormatNumber(points) +
                                             " grid points, above roadprof's limit of " +
                                             FormatNumber(kMaxGridPoints) + " (a road's samples)");
  g.size = static_cast<long>(points);
  return g;
}

namespace {

// Integral of the piecewise-linear column from x_m(0) to x, for x inside;
// k is a cursor (the interval searched from), advanced monotonically.
double IntegralTo(const Vec& x_m, const Vec& cum, const Eigen::Ref<const Vec>& s, double x,
                  long& k) {
  const long last = x_m.size() - 1;
  while (k + 1 < last && x_m(k + 1) <= x) ++k;
  const double h = x_m(k + 1) - x_m(k);
  const double u = std::clamp((x - x_m(k)) / h, 0.0, 1.0);
  return cum(k) + h * (s(k) * u + (s(k + 1) - s(k)) * u * u / 2);
}

}  // namespace

Mat ToDistance(const Vec& x_m, const Mat& columns, const DistanceGrid& grid) {
  const long n = x_m.size();
  ROADPROF_CHECK(columns.rows() == n, "one position per row");
  if (n < 2) throw InputError({"", 0, "x_m"}, "too few samples to resample");
  for (long k = 1; k < n; ++k)
    if (!(x_m(k) > x_m(k - 1)))
      throw InputError({"", 0, "x_m"}, "distance must increase (speed > 0) to resample in x");
  Mat out(grid.size, columns.cols());
  Vec cum(n);
  for (long c = 0; c < columns.cols(); ++c) {
    const auto s = columns.col(c);
    cum(0) = 0;
    for (long k = 1; k < n; ++k)
      cum(k) = cum(k - 1) + (x_m(k) - x_m(k - 1)) * (s(k) + s(k - 1)) / 2;
    long k = 0;
    double left = IntegralTo(x_m, cum, s, grid.At(0) - grid.spacing_m / 2, k);
    for (long j = 0; j < grid.size; ++j) {
      const double right = IntegralTo(x_m, cum, s, grid.At(j) + grid.spacing_m / 2, k);
      out(j, c) = (right - left) / grid.spacing_m;
      left = right;
    }
  }
  return out;
}

DistanceStream::DistanceStream(const DistanceGrid& grid, int columns, PointSink sink)
    : grid_(grid),
      c_(columns),
      sink_(std::move(sink)),
      sa_(columns),
      sb_(columns),
      cum_(columns, 0.0),
      left_(columns),
      out_(columns) {}

double DistanceStream::Edge(long q) const {
  return q == 0 ? grid_.At(0) - grid_.spacing_m / 2 : grid_.At(q - 1) + grid_.spacing_m / 2;
}

// IntegralTo at edge q on the rows' last interval, and the bin it closes.
void DistanceStream::Resolve(long q) {
  const double x = Edge(q), h = xb_ - xa_;
  const double u = std::clamp((x - xa_) / h, 0.0, 1.0);
  for (int c = 0; c < c_; ++c) {
    const double right = cum_[c] + h * (sa_[c] * u + (sb_[c] - sa_[c]) * u * u / 2);
    if (q > 0) out_[c] = (right - left_[c]) / grid_.spacing_m;
    left_[c] = right;
  }
  if (q > 0) sink_(q - 1, out_.data());
}

void DistanceStream::Push(double x, const double* v) {
  if (rows_ > 0 && !(x > xb_))
    throw InputError({"", 0, "x_m"}, "distance must increase (speed > 0) to resample in x");
  if (rows_ >= 2)  // the integral to the interval's start, as ToDistance's running sum
    for (int c = 0; c < c_; ++c) cum_[c] = cum_[c] + (xb_ - xa_) * (sb_[c] + sa_[c]) / 2;
  xa_ = xb_;
  sa_.swap(sb_);
  xb_ = x;
  std::copy(v, v + c_, sb_.begin());
  ++rows_;
  // Edges before this row lie on the interval that ends at it (ToDistance's
  // cursor stops at the first row past the edge).
  if (rows_ >= 2)
    while (next_ <= grid_.size && Edge(next_) < xb_) Resolve(next_++);
}

void DistanceStream::Finish() {
  if (rows_ < 2) throw InputError({"", 0, "x_m"}, "too few samples to resample");
  while (next_ <= grid_.size) Resolve(next_++);  // on the last interval, as ToDistance's
}

Mat ToRunPositions(const DistanceGrid& grid, const Mat& columns, const Vec& x_m) {
  Mat out(x_m.size(), columns.cols());
  const long last = grid.size - 1;
  for (long k = 0; k < x_m.size(); ++k) {
    const double u = (x_m(k) - grid.x0_m) / grid.spacing_m;
    if (u <= 0 || last < 1) {
      out.row(k) = columns.row(0);
    } else if (u >= static_cast<double>(last)) {
      out.row(k) = columns.row(last);
    } else {
      const long j = static_cast<long>(u);
      const double f = u - static_cast<double>(j);
      out.row(k) = (1 - f) * columns.row(j) + f * columns.row(j + 1);
    }
  }
  return out;
}

Mat BandIntegrate(const Mat& columns, double spacing_m, double n_min, double n_max, int power) {
  ROADPROF_CHECK(n_min > 0 && n_max > n_min && spacing_m > 0 && power >= 0 && power <= 2,
                 "BandIntegrate needs 0 < n_min < n_max and power 0, 1 or 2");
  const long n = columns.rows();
  const double padded = static_cast<double>(n) + 2 * std::ceil(1.0 / (n_min * spacing_m));
  if (!(padded <= kMaxBandDftLength))
    throw InputError({"", 0, "band_min_cycle_per_m"},
                     "a band from " + FormatNumber(n_min) + " cycle/m over " + std::to_string(n) +
                         " grid points needs a DFT of " + FormatNumber(padded) +
                         " points, above roadprof's limit of " + FormatNumber(kMaxBandDftLength));
  long m = static_cast<long>(padded);
  while (!signal::IsSmoothLength(m)) ++m;
  signal::DftPlan forward(m, false), inverse(m, true);
  // The operator's response per bin (real: zero phase; (i 2 pi n)^-2 = -1/(2 pi n)^2).
  std::vector<double> h(m, 0.0);
  // power 1: (i 2 pi n)^-1 = -i / (2 pi n), odd in n (its sign flips for
  // the negative-frequency bins; the Nyquist bin, its own mirror, is 0).
  std::vector<double> odd(power == 1 ? m : 0, 0.0);
  for (long k = 1; k < m; ++k) {
    const long kk = k <= m / 2 ? k : m - k;
    const double f = static_cast<double>(kk) / (static_cast<double>(m) * spacing_m);
    const double b = 1 / std::sqrt((1 + std::pow(n_min / f, 8)) * (1 + std::pow(f / n_max, 8)));
    const double w = 2 * M_PI * f;
    h[k] = power == 0 ? b : -b / (w * w);
    if (power == 1) odd[k] = 2 * k == m ? 0.0 : (k < m - k ? -b / w : b / w);
  }
  std::vector<signal::Complex> in(m), spec;
  std::vector<signal::Complex> back;
  Mat out(n, columns.cols());
  for (long c = 0; c < columns.cols(); ++c) {
    const double mean = columns.col(c).mean();
    std::fill(in.begin(), in.end(), signal::Complex(0, 0));
    for (long k = 0; k < n; ++k) in[k] = columns(k, c) - mean;
    forward.Execute(in, spec);
    if (power == 1)
      for (long k = 0; k < m; ++k) spec[k] *= signal::Complex(0, odd[k] / static_cast<double>(m));
    else
      for (long k = 0; k < m; ++k) spec[k] *= h[k] / static_cast<double>(m);
    inverse.Execute(spec, back);
    for (long k = 0; k < n; ++k) out(k, c) = back[k].real();
  }
  return out;
}

}  // namespace roadprof::field
