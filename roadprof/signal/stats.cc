#include "roadprof/signal/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "roadprof/common/error.h"

namespace roadprof::signal {
namespace {
// The callers (metrics.cc's ScoreProfile, the fits) check their inputs'
// sizes first: a mismatch here is a bug.
void RequireSameSize(const Vec& a, const Vec& b) {
  ROADPROF_CHECK(a.size() == b.size(), "signals differ in length: " + std::to_string(a.size()) +
                                           " and " + std::to_string(b.size()));
}
}  // namespace

double Mean(const Vec& a) { return a.size() ? a.mean() : std::numeric_limits<double>::quiet_NaN(); }

double Variance(const Vec& a) {
  if (a.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  return (a.array() - a.mean()).square().mean();
}

double Rms(const Vec& a) {
  if (a.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(a.squaredNorm() / static_cast<double>(a.size()));
}

double RmsError(const Vec& a, const Vec& b) {
  RequireSameSize(a, b);
  return Rms(a - b);
}

double RelativeRmsError(const Vec& estimate, const Vec& truth) {
  const double spread = std::sqrt(Variance(truth));
  if (!(spread > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return RmsError(estimate, truth) / spread;
}

double PearsonCorrelation(const Vec& a, const Vec& b) {
  RequireSameSize(a, b);
  ROADPROF_CHECK(a.size() >= 2, "a correlation needs at least two samples");
  const Eigen::ArrayXd da = a.array() - a.mean();
  const Eigen::ArrayXd db = b.array() - b.mean();
  const double saa = da.square().sum(), sbb = db.square().sum();
  if (!(saa > 0.0) || !(sbb > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (da * db).sum() / std::sqrt(saa * sbb);
}

LineFit FitLine(const Vec& x, const Vec& y) {
  RequireSameSize(x, y);
  ROADPROF_CHECK(x.size() >= 2, "a line needs at least two points");
  const double mx = x.mean(), my = y.mean();
  const Eigen::ArrayXd dx = x.array() - mx, dy = y.array() - my;
  const double sxx = dx.square().sum();
  ROADPROF_CHECK(sxx > 0.0, "a line needs two distinct abscissae");
  LineFit f;
  f.slope = (dx * dy).sum() / sxx;
  f.intercept = my - f.slope * mx;
  const Eigen::ArrayXd res = dy - f.slope * dx;
  const double syy = dy.square().sum();
  f.r_squared = syy > 0.0 ? 1.0 - res.square().sum() / syy : 1.0;
  f.rms_residual = std::sqrt(res.square().mean());
  return f;
}

Vec Slice(const Vec& a, Eigen::Index begin, Eigen::Index count) {
  begin = std::clamp<Eigen::Index>(begin, 0, a.size());
  count = std::clamp<Eigen::Index>(count, 0, a.size() - begin);
  return a.segment(begin, count);
}

}  // namespace roadprof::signal
