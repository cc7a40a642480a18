#include "roadprof/signal/fft.h"

#include <cmath>
#include <unsupported/Eigen/FFT>

#include "roadprof/common/error.h"
#include "roadprof/common/units.h"

namespace roadprof::signal {

struct DftPlan::Impl {
  bool inverse = false;
  bool smooth = true;
  Eigen::FFT<double> fft;
  long m = 0;                        // Bluestein convolution length (power of two)
  std::vector<Complex> w;            // [n] chirp exp(sign i pi j^2 / n)
  std::vector<Complex> fb;           // [m] FFT of the conjugate chirp, wrapped
  std::vector<Complex> a, fa, conv;  // [m] work

  void Forward(const Complex* in, Complex* out, long len) {
    fft.fwd(out, in, static_cast<Eigen::Index>(len));
  }
  void Inverse(const Complex* in, Complex* out, long len) {
    fft.inv(out, in, static_cast<Eigen::Index>(len));
  }
};

DftPlan::DftPlan(long n, bool inverse) : n_(n), impl_(new Impl) {
  if (n < 1) {  // every caller sizes its transform from a validated length
    delete impl_;
    FailCheck("n >= 1", "a DFT length must be positive", __FILE__, __LINE__);
  }
  Impl& p = *impl_;
  p.inverse = inverse;
  p.fft.SetFlag(Eigen::FFT<double>::Unscaled);
  p.smooth = IsSmoothLength(n);
  if (p.smooth) return;
  // Bluestein: X[k] = w[k] sum_j (x[j] w[j]) conj(w[k - j]).
  p.m = 1;
  while (p.m < 2 * n - 1) p.m <<= 1;
  const double sign = inverse ? 1.0 : -1.0;
  p.w.resize(n);
  for (long j = 0; j < n; ++j) {
    const long q = (j * j) % (2 * n);  // j^2 mod 2n keeps the phase exact
    p.w[j] = std::polar(1.0, sign * kPi * static_cast<double>(q) / static_cast<double>(n));
  }
  std::vector<Complex> b(p.m, Complex(0.0, 0.0));
  b[0] = std::conj(p.w[0]);
  for (long j = 1; j < n; ++j) b[j] = b[p.m - j] = std::conj(p.w[j]);
  p.fb.resize(p.m);
  p.Forward(b.data(), p.fb.data(), p.m);
  p.a.assign(p.m, Complex(0.0, 0.0));
  p.fa.resize(p.m);
  p.conv.resize(p.m);
}

DftPlan::~DftPlan() { delete impl_; }

void DftPlan::Execute(const std::vector<Complex>& in, std::vector<Complex>& out) {
  ROADPROF_CHECK(static_cast<long>(in.size()) == n_, "the input must have the plan's length");
  out.resize(n_);
  Impl& p = *impl_;
  if (p.smooth) {
    if (p.inverse)
      p.Inverse(in.data(), out.data(), n_);
    else
      p.Forward(in.data(), out.data(), n_);
    return;
  }
  for (long j = 0; j < n_; ++j) p.a[j] = in[j] * p.w[j];
  for (long j = n_; j < p.m; ++j) p.a[j] = Complex(0.0, 0.0);
  p.Forward(p.a.data(), p.fa.data(), p.m);
  for (long k = 0; k < p.m; ++k) p.fa[k] *= p.fb[k];
  p.Inverse(p.fa.data(), p.conv.data(), p.m);
  const double scale = 1.0 / static_cast<double>(p.m);
  for (long k = 0; k < n_; ++k) out[k] = p.conv[k] * p.w[k] * scale;
}

bool IsSmoothLength(long n) {
  if (n < 1) return false;
  for (long p : {2L, 3L, 5L, 7L})
    while (n % p == 0) n /= p;
  return n == 1;
}

std::vector<Complex> Dft(const std::vector<Complex>& x, bool inverse) {
  if (x.empty()) return {};
  DftPlan plan(static_cast<long>(x.size()), inverse);
  std::vector<Complex> y;
  plan.Execute(x, y);
  return y;
}

}  // namespace roadprof::signal
