#include "roadprof/signal/filter.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"

namespace roadprof::signal {
namespace {

// Runs the cascade over x[0..n) in place, starting from the states z (two
// per section, transposed direct form II), which are updated.
void RunCascade(const std::vector<Biquad>& sections, double* x, Eigen::Index n,
                std::vector<double>& z) {
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const Biquad& q = sections[s];
    double z1 = z[2 * s], z2 = z[2 * s + 1];
    for (Eigen::Index i = 0; i < n; ++i) {
      const double in = x[i];
      const double out = q.b0 * in + z1;
      z1 = q.b1 * in - q.a1 * out + z2;
      z2 = q.b2 * in - q.a2 * out;
      x[i] = out;
    }
    z[2 * s] = z1;
    z[2 * s + 1] = z2;
  }
}

// States of every section in steady state for a constant input u
// (sosfilt_zi scaled by u): y = g u with g the section's DC gain.
std::vector<double> SteadyState(const std::vector<Biquad>& sections, double u) {
  std::vector<double> z(2 * sections.size());
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const Biquad& q = sections[s];
    const double g = (q.b0 + q.b1 + q.b2) / (1.0 + q.a1 + q.a2);
    const double y = g * u;
    z[2 * s + 1] = q.b2 * u - q.a2 * y;
    z[2 * s] = q.b1 * u - q.a1 * y + z[2 * s + 1];
    u = y;  // input of the next section
  }
  return z;
}

}  // namespace

SosFilter ButterworthLowPass(int order, double cutoff_hz, double sample_rate_hz) {
  Require(order >= 1 && order <= 16, "order", "must be in [1, 16], got " + std::to_string(order));
  Require(sample_rate_hz > 0 && std::isfinite(sample_rate_hz), "sample_rate_hz", "must be > 0");
  Require(cutoff_hz > 0 && cutoff_hz < 0.5 * sample_rate_hz, "cutoff_hz",
          "must be in (0, sample_rate_hz / 2 = " + FormatNumber(0.5 * sample_rate_hz) + "), got " +
              FormatNumber(cutoff_hz));
  SosFilter f;
  f.sample_rate_hz = sample_rate_hz;
  const double k = 2.0 * sample_rate_hz;
  const double wc = k * std::tan(kPi * cutoff_hz / sample_rate_hz);  // pre-warped
  for (int i = 0; i < order / 2; ++i) {
    // Pole pair k and n-1-k: p = wc exp(i theta), theta in (pi/2, pi).
    const double theta = kPi * (2.0 * i + order + 1) / (2.0 * order);
    const double re = wc * std::cos(theta);  // < 0
    const double mag2 = wc * wc;
    const double a0 = k * k - 2.0 * re * k + mag2;
    Biquad q;
    q.b0 = mag2 / a0;
    q.b1 = 2.0 * mag2 / a0;
    q.b2 = mag2 / a0;
    q.a1 = 2.0 * (mag2 - k * k) / a0;
    q.a2 = (k * k + 2.0 * re * k + mag2) / a0;
    f.sections.push_back(q);
  }
  if (order % 2 == 1) {  // real pole at -wc
    const double a0 = k + wc;
    Biquad q;
    q.b0 = wc / a0;
    q.b1 = wc / a0;
    q.a1 = (wc - k) / a0;
    f.sections.push_back(q);
  }
  return f;
}

std::complex<double> SosResponse(const SosFilter& filter, double f_hz) {
  const std::complex<double> zi = std::polar(1.0, -2.0 * kPi * f_hz / filter.sample_rate_hz);
  std::complex<double> h = 1.0;
  for (const Biquad& q : filter.sections)
    h *= (q.b0 + zi * (q.b1 + zi * q.b2)) / (1.0 + zi * (q.a1 + zi * q.a2));
  return h;
}

Vec FilterCausal(const SosFilter& filter, const Vec& x) {
  Vec y = x;
  std::vector<double> z(2 * filter.sections.size(), 0.0);
  RunCascade(filter.sections, y.data(), y.size(), z);
  return y;
}

Vec FiltFilt(const SosFilter& filter, const Vec& x) {
  const Eigen::Index n = x.size();
  if (n < 2) return x;
  const Eigen::Index pad = std::min<Eigen::Index>(
      3 * (2 * static_cast<Eigen::Index>(filter.sections.size()) + 1), n - 1);
  // Odd reflection at both ends: 2 x0 - x[pad..1], x, 2 x[n-1] - x[n-2..n-1-pad].
  Vec e(n + 2 * pad);
  for (Eigen::Index i = 0; i < pad; ++i) {
    e[i] = 2.0 * x[0] - x[pad - i];
    e[n + pad + i] = 2.0 * x[n - 1] - x[n - 2 - i];
  }
  e.segment(pad, n) = x;
  std::vector<double> z = SteadyState(filter.sections, e[0]);
  RunCascade(filter.sections, e.data(), e.size(), z);
  e.reverseInPlace();
  z = SteadyState(filter.sections, e[0]);
  RunCascade(filter.sections, e.data(), e.size(), z);
  e.reverseInPlace();
  return e.segment(pad, n);
}

namespace {

// Zero-phase filtering of all columns at once. The recursion of one channel
// is a chain of dependent multiply-adds; running the channels side by side
// (rows of a row-major block) lets them overlap, several times faster than
// one channel after another. Same arithmetic as FiltFilt, column by column.
using RowMajor = FilterRows;

void RunCascadeRows(const std::vector<Biquad>& sections, RowMajor& e, bool backward) {
  const Eigen::Index n = e.rows(), c = e.cols();
  std::vector<double> z1(c), z2(c);
  const Eigen::Index first = backward ? n - 1 : 0;
  const Eigen::Index step = backward ? -1 : 1;
  double u_init[64];
  const bool small = c <= 64;
  std::vector<double> u_big(small ? 0 : c);
  double* u = small ? u_init : u_big.data();
  for (Eigen::Index k = 0; k < c; ++k) u[k] = e(first, k);
  for (const Biquad& q : sections) {
    // Steady state for the (section's) first input of each channel.
    const double g = (q.b0 + q.b1 + q.b2) / (1.0 + q.a1 + q.a2);
    for (Eigen::Index k = 0; k < c; ++k) {
      const double y = g * u[k];
      z2[k] = q.b2 * u[k] - q.a2 * y;
      z1[k] = q.b1 * u[k] - q.a1 * y + z2[k];
      u[k] = y;
    }
    for (Eigen::Index i = 0, r = first; i < n; ++i, r += step) {
      double* row = e.row(r).data();
      for (Eigen::Index k = 0; k < c; ++k) {
        const double in = row[k];
        const double out = q.b0 * in + z1[k];
        z1[k] = q.b1 * in - q.a1 * out + z2[k];
        z2[k] = q.b2 * in - q.a2 * out;
        row[k] = out;
      }
    }
  }
}

}  // namespace

Eigen::Index FiltFiltPadding(const SosFilter& filter, Eigen::Index n) {
  return std::min<Eigen::Index>(3 * (2 * static_cast<Eigen::Index>(filter.sections.size()) + 1),
                                n - 1);
}

void FiltFiltPaddedRows(const SosFilter& filter, FilterRows& e, Eigen::Index pad, Eigen::Index n) {
  Require(e.rows() == n + 2 * pad && pad <= n - 1, "rows",
          "the buffer must have n + 2 pad rows with pad < n");
  if (n < 2 || e.cols() == 0) return;
  for (Eigen::Index i = 0; i < pad; ++i) {
    e.row(i) = 2.0 * e.row(pad) - e.row(2 * pad - i);
    e.row(n + pad + i) = 2.0 * e.row(n + pad - 1) - e.row(n + pad - 2 - i);
  }
  RunCascadeRows(filter.sections, e, false);
  RunCascadeRows(filter.sections, e, true);
}

void FiltFiltColumns(const SosFilter& filter, Mat& columns) {
  const Eigen::Index n = columns.rows(), c = columns.cols();
  if (n < 2 || c == 0) return;
  const Eigen::Index pad = FiltFiltPadding(filter, n);
  RowMajor e(n + 2 * pad, c);
  e.middleRows(pad, n) = columns;
  FiltFiltPaddedRows(filter, e, pad, n);
  columns = e.middleRows(pad, n);
}

Vec Decimate(const Vec& x, int factor, int order, double cutoff_fraction) {
  Mat m = x;
  return DecimateColumns(m, factor, order, cutoff_fraction).col(0);
}

Mat DecimateColumns(const Mat& x, int factor, int order, double cutoff_fraction) {
  Require(factor >= 1, "factor", "must be >= 1, got " + std::to_string(factor));
  Require(cutoff_fraction > 0 && cutoff_fraction < 1, "cutoff_fraction",
          "must be in (0, 1), got " + FormatNumber(cutoff_fraction));
  if (factor == 1) return x;
  // Unit sample rate: the new Nyquist frequency is 0.5 / factor.
  const SosFilter f = ButterworthLowPass(order, cutoff_fraction * 0.5 / factor, 1.0);
  const Eigen::Index rows = (x.rows() + factor - 1) / factor;
  Mat y = x;
  FiltFiltColumns(f, y);
  Mat out(rows, x.cols());
  for (Eigen::Index i = 0; i < rows; ++i) out.row(i) = y.row(i * factor);
  return out;
}

}  // namespace roadprof::signal
