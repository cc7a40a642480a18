#include "roadprof/kalman/road_smoother.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/vehicle/model.h"
#include "roadprof/vehicle/run_speed.h"

namespace roadprof::kalman {
namespace {

constexpr int kN = 22;  // states
constexpr int kZ = 14;  // first road-height state
constexpr int kP = 18;  // first road-slope state
using MatN = Eigen::Matrix<double, kN, kN>;
using VecN = Eigen::Matrix<double, kN, 1>;

// The measurement dimension Y: 7 (the paper's channels, fixed size as
// before) or Eigen::Dynamic for a sensor set, with at most kMaxSensors rows
// so that every matrix stays on the stack (no allocation per sample).
template <int Y>
struct Dims {
  static constexpr int kMaxY = Y == Eigen::Dynamic ? vehicle::kMaxSensors : Y;
  using MatYN = Eigen::Matrix<double, Y, kN, 0, kMaxY, kN>;
  using MatY = Eigen::Matrix<double, Y, Y, 0, kMaxY, kMaxY>;
  using VecY = Eigen::Matrix<double, Y, 1, 0, kMaxY, 1>;
  using MatNY = Eigen::Matrix<double, kN, Y, 0, kN, kMaxY>;
  using CountY = Eigen::Matrix<long, Y, 1, 0, kMaxY, 1>;
  using OutY = Eigen::Matrix<double, Y, 7, 0, kMaxY, 7>;
};

// What the channels measure and how their noise is estimated: reading =
// out q'' + rate q' (rate nonzero only for gyros); matched[c]: the noise
// estimate matches channel c's variance; copy_from[c] >= 0: channel c takes
// that channel's variance instead (-1: kept).
template <int Y>
struct Channels {
  typename Dims<Y>::OutY out;
  Mat rate;                       // [m x 7] on q' (empty: no gyro)
  typename Dims<Y>::VecY r_diag;  // initial variances
  std::vector<bool> matched;
  std::vector<int> copy_from;
  int size() const { return static_cast<int>(out.rows()); }
};

// The discrete model at one speed.
template <int Y>
struct SpeedModel {
  MatN F, Q;
  typename Dims<Y>::MatYN H;
};

template <int Y>
class ModelCache {
 public:
  ModelCache(const vehicle::VehicleParams& vehicle, const RoadSmootherOptions& o,
             const Channels<Y>& ch, double dt)
      : lin_(vehicle), o_(o), ch_(ch), dt_(dt) {
    minv_ = lin_.M().inverse();
    const double n0 = 0.1;  // ISO 8608 reference, cycle/m
    b_ = 2 * M_PI * o.high_cutoff_cycle_per_m;
    a_ = 2 * M_PI * o.low_cutoff_cycle_per_m;
    q_x_ = 2 * M_PI * M_PI * n0 * n0 * b_ * b_ * o.gd_n0_m3;
  }

  const SpeedModel<Y>& At(double v) {
    const long key = std::lround(v / o_.speed_step_m_per_s);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    return cache_.emplace(key, Build(key * o_.speed_step_m_per_s)).first->second;
  }
  int size() const { return static_cast<int>(cache_.size()); }

 private:
  SpeedModel<Y> Build(double v) const {
    MatN A = MatN::Zero();
    A.block<7, 7>(0, 7).setIdentity();
    A.block<7, 7>(7, 0) = -minv_ * lin_.K();
    A.block<7, 7>(7, 7) = -minv_ * lin_.C();
    A.block<7, 4>(7, kZ) = minv_ * (lin_.Kr() - a_ * v * lin_.Cr());
    A.block<7, 4>(7, kP) = minv_ * (v * lin_.Cr());
    A.block<4, 4>(kZ, kZ) = -a_ * v * Eigen::Matrix4d::Identity();
    A.block<4, 4>(kZ, kP) = v * Eigen::Matrix4d::Identity();
    A.block<4, 4>(kP, kP) = -b_ * v * Eigen::Matrix4d::Identity();
    // Van Loan: exp([[-A, G Qc G^T], [0, A^T]] dt) = [[., F^-1 Q], [0, F^T]].
    // Dynamic size: Eigen unrolls a fixed-size matrix exponential at great
    // compile cost, and a speed's model is built once.
    Eigen::MatrixXd vl = Eigen::MatrixXd::Zero(2 * kN, 2 * kN);
    vl.topLeftCorner<kN, kN>() = -A * dt_;
    vl.block<4, 4>(kP, kN + kP) = v * q_x_ * dt_ * Eigen::Matrix4d::Identity();
    vl.bottomRightCorner<kN, kN>() = A.transpose() * dt_;
    const Eigen::MatrixXd e = vl.exp();
    SpeedModel<Y> m;
    m.F = e.bottomRightCorner<kN, kN>().transpose();
    m.Q = m.F * e.topRightCorner<kN, kN>();
    m.Q = 0.5 * (m.Q + m.Q.transpose()).eval();
    m.H = ch_.out * A.middleRows<7>(7);
    // A gyro reads a rate state directly.
    if (ch_.rate.size() > 0) m.H.middleCols(7, 7) += ch_.rate;
    return m;
  }

  vehicle::LinearModel lin_;
  Eigen::Matrix<double, 7, 7> minv_;
  RoadSmootherOptions o_;
  Channels<Y> ch_;
  double dt_, a_ = 0, b_ = 0, q_x_ = 0;
  std::map<long, SpeedModel<Y>> cache_;
};

MatN Symmetric(const MatN& p) { return 0.5 * (p + p.transpose()); }

// Converged: every element changed by at most 1e-7 of its scale
// sqrt(b_ii b_jj) (scale-free: the states span metres to rad/s).
bool Converged(const MatN& a, const MatN& b, double tolerance = 1e-7) {
  const VecN d = b.diagonal().cwiseAbs().cwiseSqrt();
  return ((a - b).cwiseAbs().array() <= tolerance * (d * d.transpose()).array()).all();
}

// Stationary covariance of the model at its first speed: the start needs a
// prior that knows how rough the road is and how the vehicle moves on it.
template <int Y>
MatN StationaryCovariance(const SpeedModel<Y>& m) {
  MatN p = MatN::Zero();
  // Doubling: P_{2k} = P_k + F^k P_k F^kT converges in log2(steps) rounds.
  MatN f = m.F;
  p = m.Q;
  for (int i = 0; i < 40; ++i) {
    p = Symmetric(p + f * p * f.transpose());
    f = (f * f).eval();
    if (f.cwiseAbs().maxCoeff() < 1e-14) break;
  }
  return p;
}

// Samples where a wheel seems airborne: bit w set where wheel w's
// acceleration is below the threshold, widened by airborne_margin_samples
// on each side.
std::vector<std::uint8_t> AirborneMask(const Mat& acc, const RoadSmootherOptions& o) {
  const long n = acc.rows();
  std::vector<std::uint8_t> mask(n, 0);
  const long m = o.airborne_margin_samples;
  for (int w = 0; w < 4; ++w)
    for (long k = 0; k < n; ++k)
      if (acc(k, w) < o.airborne_acc_m_per_s2)
        for (long j = std::max(0L, k - m); j <= std::min(n - 1, k + m); ++j) mask[j] |= 1 << w;
  return mask;
}

// The forward (filter) pass and the innovation statistics the noise
// estimate needs.
template <int Y>
struct Forward {
  using VecY = typename Dims<Y>::VecY;
  explicit Forward(int m) : nu2(VecY::Zero(m)), s_cc(VecY::Zero(m)), count(m) {}
  std::vector<VecN> xf;                     // [n] filtered means
  std::vector<int> p_index;                 // [n] filtered covariance of sample k: pf[p_index[k]]
  std::deque<MatN> pf;                      // distinct filtered covariances (no copies on growth)
  std::vector<const SpeedModel<Y>*> model;  // [n]
  Vec nis;                                  // [n]
  VecY nu2;                                 // sum over samples of e_c^2 (channel not inflated)
  VecY s_cc;                                // sum over the same samples of S_cc
  typename Dims<Y>::CountY count;           // samples in that sum
};

template <int Y>
bool SteadyPrediction(const SpeedModel<Y>& m, const typename Dims<Y>::VecY& r_diag, MatN* x);

// The forward pass keeps a filtered covariance for every sample until the
// filter settles (after each change of speed model or contact pattern); a
// run whose speed never settles would keep one per sample (7.2 KB each).
// At most 2^16 (472 MB) are kept: a run that needs more is refused.
constexpr size_t kMaxStoredCovariances = size_t{1} << 16;

template <int Y>
void StoreCovariance(const MatN& p, Forward<Y>& f) {
  if (f.pf.size() >= kMaxStoredCovariances)
    throw InputError({"", 0, "speed_m_per_s"},
                     "the speed changes too often for the smoother: more than " +
                         std::to_string(kMaxStoredCovariances) +
                         " samples without a settled filter (split the run, or smooth its speed)");
  f.pf.push_back(p);
}

// Forward pass. At a steady speed and contact pattern the covariance
// converges within a few hundred samples; from then on it is kept (not
// recomputed), which makes the pass matrix-vector work and stores one
// covariance for the stretch.
template <int Y>
void RunForward(ModelCache<Y>& models, const Mat& acc, const Vec& speed,
                const typename Dims<Y>::VecY& r_diag, const std::vector<std::uint8_t>& airborne,
                double factor, Forward<Y>& f) {
  using MatY = typename Dims<Y>::MatY;
  using VecY = typename Dims<Y>::VecY;
  const long n = acc.rows();
  const int kY = static_cast<int>(r_diag.size());
  f.xf.resize(n);
  f.p_index.resize(n);
  f.pf.clear();
  f.model.resize(n);
  f.nis.resize(n);
  f.nu2.setZero();
  f.s_cc.setZero();
  f.count.setZero();
  VecN x = VecN::Zero();
  MatN P = StationaryCovariance(models.At(speed(0)));
  const MatN I = MatN::Identity();
  typename Dims<Y>::MatNY K(kN, kY);
  MatY R = MatY::Zero(kY, kY);
  VecY s_diag = VecY::Zero(kY);
  Eigen::LLT<MatY> llt(kY);
  bool steady = false;
  long run = 0;  // samples on the same model
  const SpeedModel<Y>* steady_for = nullptr;
  bool have_steady = false;
  MatN steady_pp;
  for (long k = 0; k < n; ++k) {
    const SpeedModel<Y>& m = models.At(speed(k));
    f.model[k] = &m;
    const bool same = k > 0 && f.model[k - 1] == &m && airborne[k - 1] == airborne[k];
    steady = steady && same;
    if (k > 0) x = m.F * x;
    if (!steady) {
      R.diagonal() = r_diag;
      for (int w = 0; w < 4; ++w)
        if (airborne[k] & (1 << w)) R(w, w) *= factor * factor;
      MatN pp = P;
      if (k > 0) pp = Symmetric(m.F * P * m.F.transpose() + m.Q);
      run = same ? run + 1 : 0;
      bool jump = false;
      if constexpr (Y == Eigen::Dynamic) {
        // A sensor set may observe a state only weakly (a phone's roll
        // angle, through the roll rate alone): its covariance then nears the
        // steady state like 1/k and never meets the tolerance. After 256
        // samples (1.3 s at 200 Hz) on one model, the steady-state
        // prediction covariance (Riccati equation by doubling) is taken: the
        // steady-state filter from there on.
        if (run >= 256 && !airborne[k]) {
          if (steady_for != &m) {
            steady_for = &m;
            have_steady = SteadyPrediction(m, r_diag, &steady_pp);
          }
          if (have_steady) {
            pp = steady_pp;
            jump = true;
          }
        }
      }
      const MatY S = m.H * pp * m.H.transpose() + R;
      s_diag = S.diagonal();
      llt.compute(S);
      K = llt.solve(m.H * pp).transpose();  // P H^T S^-1 (S, P symmetric)
      const MatN ikh = I - K * m.H;
      const MatN pn = Symmetric(ikh * pp * ikh.transpose() + K * R * K.transpose());
      steady = same && (jump || Converged(pn, P));
      P = pn;
      if (!steady) StoreCovariance(P, f);
    }
    const VecY e = acc.row(k).transpose() - m.H * x;
    x += K * e;
    f.nis(k) = e.dot(llt.solve(e));
    for (int c = 0; c < kY; ++c)
      if (c >= 4 || !(airborne[k] & (1 << c))) {
        f.nu2(c) += e(c) * e(c);
        f.s_cc(c) += s_diag(c);
        ++f.count(c);
      }
    f.xf[k] = x;
    f.p_index[k] = static_cast<int>(f.pf.size()) - 1;
  }
}

// Front/rear tie: each track's front estimate and rear estimate of the same
// road point, matched in x, averaged with inverse-variance weights.
void TieFrontRear(const Vec& x_m, double wheelbase_m, RoadEstimate& r) {
  const long n = r.road_m.rows();
  auto interp = [&](const Vec& col, double x, double* out) {
    // Linear interpolation of col(x_m); false outside the run.
    if (x < x_m(0) || x > x_m(n - 1)) return false;
    const long i = std::upper_bound(x_m.data(), x_m.data() + n, x) - x_m.data();
    if (i >= n) {
      *out = col(n - 1);
      return true;
    }
    const long j = std::max(0L, i - 1);
    const double span = x_m(i) - x_m(j);
    const double t = span > 0 ? (x - x_m(j)) / span : 0.0;
    *out = col(j) + t * (col(i) - col(j));
    return true;
  };
  Mat tied = r.road_m, tied_std = r.road_std_m;
  for (int side = 0; side < 2; ++side) {
    const int f = side, rr = 2 + side;
    const Vec zf = r.road_m.col(f), zr = r.road_m.col(rr);
    const Vec vf = r.road_std_m.col(f).array().square(), vr = r.road_std_m.col(rr).array().square();
    // Road point under the front wheel at sample k, seen by the rear wheel
    // when the front axle is at x + wheelbase; and the other way round.
    for (long k = 0; k < n; ++k) {
      double z2, v2;
      if (interp(zr, x_m(k) + wheelbase_m, &z2) && interp(vr, x_m(k) + wheelbase_m, &v2)) {
        const double w1 = 1 / vf(k), w2 = 1 / v2;
        tied(k, f) = (w1 * zf(k) + w2 * z2) / (w1 + w2);
        tied_std(k, f) = std::sqrt(1 / (w1 + w2));
      }
      if (interp(zf, x_m(k) - wheelbase_m, &z2) && interp(vf, x_m(k) - wheelbase_m, &v2)) {
        const double w1 = 1 / vr(k), w2 = 1 / v2;
        tied(k, rr) = (w1 * zr(k) + w2 * z2) / (w1 + w2);
        tied_std(k, rr) = std::sqrt(1 / (w1 + w2));
      }
    }
  }
  r.road_m = tied;
  r.road_std_m = tied_std;
}

// The steady-state prediction covariance X = F X F^T - F X H^T (H X H^T +
// R)^-1 H X F^T + Q, i.e. X = F X (I + G X)^-1 F^T + Q with G = H^T R^-1 H,
// by the structured doubling algorithm (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin,
// Linear Algebra Appl. 396, 2005): A_0 = F^T, G_0 = G, X_0 = Q;
// W = I + G_k X_k, A_k+1 = A_k W^-1 A_k, G_k+1 = G_k + A_k W^-1 G_k A_k^T,
// X_k+1 = X_k + A_k^T X_k W^-1 A_k; quadratic convergence. False if it did
// not converge in 60 doublings.
template <int Y>
bool SteadyPrediction(const SpeedModel<Y>& m, const typename Dims<Y>::VecY& r_diag, MatN* x) {
  MatN a = m.F.transpose();
  MatN g = m.H.transpose() * r_diag.cwiseInverse().asDiagonal() * m.H;
  MatN h = m.Q;
  for (int i = 0; i < 60; ++i) {
    const Eigen::PartialPivLU<MatN> w(MatN::Identity() + g * h);
    const MatN wa = w.solve(a), wg = w.solve(g);
    const MatN h_next = Symmetric(h + a.transpose() * h * wa);
    g = Symmetric(g + a * wg * a.transpose());
    a = (a * wa).eval();
    const bool done = (h_next - h).cwiseAbs().maxCoeff() <= 1e-13 * h_next.cwiseAbs().maxCoeff();
    h = h_next;
    if (!h.allFinite()) return false;
    if (done) {
      *x = h;
      return true;
    }
  }
  return false;
}

// A pass of the steady-state (constant-gain) filter for the noise estimate's
// innovation statistics: one speed, no inflated channels. The first
// `skip` samples (start-up from x = 0) are left out of the statistics.
// False where the steady state was not found (then a full pass is used).
template <int Y>
bool SteadyStatistics(const SpeedModel<Y>& m, const Mat& acc, const typename Dims<Y>::VecY& r_diag,
                      long skip, Forward<Y>& f) {
  using MatY = typename Dims<Y>::MatY;
  using VecY = typename Dims<Y>::VecY;
  MatN xp;
  if (!SteadyPrediction(m, r_diag, &xp)) return false;
  MatY S = m.H * xp * m.H.transpose();
  S.diagonal() += r_diag;
  const Eigen::LLT<MatY> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const typename Dims<Y>::MatNY K = llt.solve(m.H * xp).transpose();
  f.nu2.setZero();
  f.s_cc.setZero();
  f.count.setZero();
  VecN x = VecN::Zero();
  for (long k = 0; k < acc.rows(); ++k) {
    if (k > 0) x = m.F * x;
    const VecY e = acc.row(k).transpose() - m.H * x;
    x += K * e;
    if (k < skip) continue;
    f.nu2 += e.cwiseAbs2();
    f.count.array() += 1;
  }
  f.s_cc = S.diagonal() * static_cast<double>(f.count(0));
  return true;
}

// The steady-state filter and smoother of one speed model, for the windowed
// path (header, "Long runs").
template <int Y>
struct SteadyBin {
  const SpeedModel<Y>* model = nullptr;
  typename Dims<Y>::MatNY K;      // filter gain
  typename Dims<Y>::MatY s_inv;   // innovation covariance S^-1 (NIS)
  typename Dims<Y>::VecY s_diag;  // S_cc (noise statistics)
  MatN J;                         // RTS gain P_f F^T P_p^-1
  MatN pf, pp, ps;                // steady filtered, predicted and smoothed covariances
  Eigen::Vector4d road_std;       // smoothed standard deviation of the road heights
  double decay_per_m = 0;         // -ln(spectral radius of J) per metre
};

// False if the Riccati or the Stein equation had no usable solution.
template <int Y>
bool BuildSteadyBin(const SpeedModel<Y>& m, const typename Dims<Y>::VecY& r_diag, double step_m,
                    SteadyBin<Y>* b) {
  using MatY = typename Dims<Y>::MatY;
  const int kY = static_cast<int>(r_diag.size());
  MatN pp;
  if (!SteadyPrediction(m, r_diag, &pp)) {
    // Doubling stalls at round-off on some noise estimates (a channel's
    // variance near its floor): the Riccati recursion itself, until it
    // settles as the whole-run filter's does (Converged).
    pp = m.Q;
    bool settled = false;
    for (int i = 0; i < 200000 && !settled; ++i) {
      MatY s = m.H * pp * m.H.transpose();
      s.diagonal() += r_diag;
      const typename Dims<Y>::MatNY k = Eigen::LLT<MatY>(s).solve(m.H * pp).transpose();
      const MatN ikh = MatN::Identity() - k * m.H;
      const MatN pf =
          Symmetric(ikh * pp * ikh.transpose() + k * r_diag.asDiagonal() * k.transpose());
      const MatN next = Symmetric(m.F * pf * m.F.transpose() + m.Q);
      settled = Converged(next, pp, 1e-10);
      pp = next;
    }
    if (!settled || !pp.allFinite()) return false;
  }
  MatY S = m.H * pp * m.H.transpose();
  S.diagonal() += r_diag;
  const Eigen::LLT<MatY> llt(S);
  if (llt.info() != Eigen::Success) return false;
  b->model = &m;
  b->K = llt.solve(m.H * pp).transpose();
  b->s_inv = llt.solve(MatY::Identity(kY, kY));
  b->s_diag = S.diagonal();
  const MatN ikh = MatN::Identity() - b->K * m.H;
  const MatN pf =
      Symmetric(ikh * pp * ikh.transpose() + b->K * r_diag.asDiagonal() * b->K.transpose());
  b->J = Eigen::LDLT<MatN>(pp).solve(m.F * pf).transpose();
  // P_s = sum_k J^k C J^kT by doubling (J is stable: rho < 1).
  MatN ps = Symmetric(pf - b->J * pp * b->J.transpose());
  MatN a = b->J;
  for (int i = 0; i < 60 && a.cwiseAbs().maxCoeff() > 1e-16; ++i) {
    ps = Symmetric(ps + a * ps * a.transpose());
    a = (a * a).eval();
  }
  if (!ps.allFinite()) return false;
  b->road_std = ps.diagonal().segment<4>(kZ).cwiseMax(0.0).cwiseSqrt();
  b->pf = pf;
  b->pp = pp;
  b->ps = ps;
  const double rho = Eigen::EigenSolver<MatN>(b->J, false).eigenvalues().cwiseAbs().maxCoeff();
  if (!(rho < 1)) return false;
  b->decay_per_m = -std::log(rho) / step_m;
  return true;
}

// The steady bins by speed key, built when first met (with the current
// noise variances; Clear() after they change).
template <int Y>
class SteadyCache {
 public:
  SteadyCache(ModelCache<Y>& models, double step_m_per_s, double dt)
      : models_(models), step_(step_m_per_s), dt_(dt) {}
  const SteadyBin<Y>& At(double v, const typename Dims<Y>::VecY& r_diag) {
    const long key = std::lround(v / step_);
    if (key == last_key_) return *last_;
    auto it = bins_.find(key);
    if (it == bins_.end()) {
      const double vb = static_cast<double>(key) * step_;
      SteadyBin<Y> b;
      if (!BuildSteadyBin(models_.At(v), r_diag, vb * dt_, &b))
        throw InputError({"", 0, "speed_m_per_s"},
                         "the smoother found no steady state at " + FormatNumber(vb) +
                             " m/s (the windowed path of a long run needs one)");
      it = bins_.emplace(key, b).first;
      min_decay_per_m_ = std::min(min_decay_per_m_, b.decay_per_m);
    }
    last_key_ = key;
    last_ = &it->second;
    return *last_;
  }
  void Clear() {
    bins_.clear();
    last_key_ = std::numeric_limits<long>::min();
    last_ = nullptr;
    min_decay_per_m_ = std::numeric_limits<double>::infinity();
  }
  double min_decay_per_m() const { return min_decay_per_m_; }

 private:
  ModelCache<Y>& models_;
  double step_, dt_;
  std::map<long, SteadyBin<Y>> bins_;
  long last_key_ = std::numeric_limits<long>::min();
  const SteadyBin<Y>* last_ = nullptr;
  double min_decay_per_m_ = std::numeric_limits<double>::infinity();
};

// A forward-only steady-gain pass for the noise estimate's statistics (the
// first `skip` samples left out, as in SteadyStatistics).
template <int Y>
void WindowedStatistics(SteadyCache<Y>& bins, const Mat& acc, const Vec& speed,
                        const typename Dims<Y>::VecY& r_diag, long skip, Forward<Y>& f) {
  using VecY = typename Dims<Y>::VecY;
  f.nu2.setZero();
  f.s_cc.setZero();
  f.count.setZero();
  VecN x = VecN::Zero();
  for (long k = 0; k < acc.rows(); ++k) {
    const SteadyBin<Y>& b = bins.At(speed(k), r_diag);
    if (k > 0) x = b.model->F * x;
    const VecY e = acc.row(k).transpose() - b.model->H * x;
    x += b.K * e;
    if (k < skip) continue;
    f.nu2 += e.cwiseAbs2();
    f.s_cc += b.s_diag;
    f.count.array() += 1;
  }
}

// The filter once over the run with steady gains per bin, and the RTS pass
// over overlapping windows (header, "Long runs"), into out.road_m,
// out.road_std_m and out.nis.
template <int Y>
void SmoothWindowed(SteadyCache<Y>& bins, const Mat& acc, const Vec& speed,
                    const typename Dims<Y>::VecY& r_diag, double dt, const RoadSmootherOptions& o,
                    RoadEstimate& out) {
  using VecY = typename Dims<Y>::VecY;
  const long n = acc.rows();
  out.road_m.resize(n, 4);
  out.road_std_m.resize(n, 4);
  out.nis.resize(n);
  struct Record {
    VecN xf;                  // filtered mean
    const SteadyBin<Y>* bin;  // its speed's steady filter and smoother
    double pos_m;             // distance driven (from the speeds)
  };
  std::vector<Record> buf;  // samples start .. k
  const long w = o.window_samples;
  buf.reserve(static_cast<size_t>(w) + 4096);
  const double log_tol = std::log(1 / o.window_tolerance);
  long start = 0, windows = 0;
  double overlap_m = 0;
  // RTS back from the newest record; writes the first `count` records. At
  // the run's end (`last`) the smoothed covariance starts from the filtered
  // one and is carried back until it meets the bins' steady one (the
  // front/rear tie weighs by it: the last samples are known less well).
  auto backward = [&](long count, bool last) {
    const long m = static_cast<long>(buf.size());
    VecN xs = buf[m - 1].xf;
    MatN ps = buf[m - 1].bin->pf;
    bool carry = last;
    auto record = [&](long i) {
      out.road_m.row(start + i) = xs.segment<4>(kZ).transpose();
      if (carry)
        out.road_std_m.row(start + i) =
            ps.diagonal().segment<4>(kZ).cwiseMax(0.0).cwiseSqrt().transpose();
      else
        out.road_std_m.row(start + i) = buf[i].bin->road_std.transpose();
    };
    if (m - 1 < count) record(m - 1);
    for (long i = m - 2; i >= 0; --i) {
      const SteadyBin<Y>& next = *buf[i + 1].bin;
      xs = buf[i].xf + next.J * (xs - next.model->F * buf[i].xf);
      if (carry) {
        const SteadyBin<Y>& b = *buf[i].bin;
        ps = Symmetric(b.pf + next.J * (ps - next.pp) * next.J.transpose());
        carry = !Converged(ps, b.ps, 1e-6);
      }
      if (i < count) record(i);
    }
    ++windows;
  };
  VecN x = VecN::Zero();
  double pos = 0;
  for (long k = 0; k < n; ++k) {
    const SteadyBin<Y>& b = bins.At(speed(k), r_diag);
    if (k > 0) x = b.model->F * x;
    const VecY e = acc.row(k).transpose() - b.model->H * x;
    x += b.K * e;
    out.nis(k) = e.dot(b.s_inv * e);
    pos += speed(k) * dt;
    buf.push_back({x, &b, pos});
    if (static_cast<long>(buf.size()) > w) {
      // All bins of the window and its overlap so far are built: the
      // slowest decay among them sets the overlap.
      overlap_m = std::max(overlap_m, log_tol / bins.min_decay_per_m());
      if (buf.back().pos_m - buf[w - 1].pos_m >= overlap_m) {
        backward(w, false);
        buf.erase(buf.begin(), buf.begin() + w);
        start += w;
        if (o.progress) o.progress(static_cast<double>(start) / static_cast<double>(n));
      }
    }
  }
  backward(static_cast<long>(buf.size()), true);
  out.summary.windows = windows;
  out.summary.overlap_m = std::max(overlap_m, log_tol / bins.min_decay_per_m());
}

// The seven channels of the paper: the model's output matrix, the noise
// of the options, bounce, pitch and roll matched, the wheels taking the
// bounce channel's variance.
Channels<7> PaperChannels(const vehicle::VehicleParams& vehicle, const RoadSmootherOptions& o) {
  Channels<7> ch;
  ch.out = vehicle::LinearModel(vehicle).Out();
  const double ra = o.noise_rms_m_per_s2;
  const double rr = o.noise_rms_rad_per_s2 < 0 ? ra : o.noise_rms_rad_per_s2;
  for (int c = 0; c < 7; ++c) ch.r_diag(c) = (c < 5 ? ra * ra : rr * rr);
  ch.matched = {false, false, false, false, true, true, true};
  ch.copy_from = {4, 4, 4, 4, -1, -1, -1};
  return ch;
}

// A sensor set: each reading's row on q'' (the sensor map on the seven
// outputs, times the output matrix) and, for a gyro, on q'; the variance
// the sensor's own noise plus the model-error floor of its kind, in
// quadrature. The noise estimate matches the body sensors; an axle
// accelerometer takes the first body accelerometer's variance (white noise
// on it cannot be told from the road's short waves) or, with none, keeps
// its own.
Channels<Eigen::Dynamic> SensorChannels(const vehicle::VehicleParams& vehicle,
                                        const vehicle::SensorSet& sensors,
                                        const RoadSmootherOptions& o) {
  const int m = static_cast<int>(sensors.sensors.size());
  Require(m >= 1 && m <= vehicle::kMaxSensors, "sensors",
          "needs 1 to " + std::to_string(vehicle::kMaxSensors) + " sensors");
  const vehicle::SensorMap map = vehicle::MapSensors(sensors, vehicle);
  Channels<Eigen::Dynamic> ch;
  ch.out = map.acc * vehicle::LinearModel(vehicle).Out();
  bool gyro = false;
  ch.r_diag.resize(m);
  ch.matched.assign(m, false);
  ch.copy_from.assign(m, -1);
  int first_body = -1;
  for (int c = 0; c < m; ++c) {
    const vehicle::SensorSpec& s = sensors.sensors[c];
    const double ra = o.noise_rms_m_per_s2;
    const double floor = s.kind == vehicle::SensorKind::kGyro ? o.noise_rms_rad_per_s
                         : s.kind == vehicle::SensorKind::kAngularAccelerometer
                             ? (o.noise_rms_rad_per_s2 < 0 ? ra : o.noise_rms_rad_per_s2)
                             : ra;
    ch.r_diag(c) = floor * floor + s.noise_rms * s.noise_rms;
    gyro = gyro || s.kind == vehicle::SensorKind::kGyro;
    ch.matched[c] = s.mount == vehicle::SensorMount::kBody;
    if (first_body < 0 && ch.matched[c] && s.kind == vehicle::SensorKind::kAccelerometer)
      first_body = c;
  }
  for (int c = 0; c < m; ++c)
    if (!ch.matched[c]) ch.copy_from[c] = first_body;
  if (gyro) {
    ch.rate = Mat::Zero(m, 7);
    ch.rate.col(vehicle::kBodyPitch) = map.rate.col(0);
    ch.rate.col(vehicle::kBodyRoll) = map.rate.col(1);
  }
  return ch;
}

}  // namespace

void RoadSmootherOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  RequireIn(gd_n0_m3, kGdN0Range, "gd_n0");
  RequireIn(low_cutoff_cycle_per_m, kWavenumberRange, "low_cutoff");
  RequireIn(high_cutoff_cycle_per_m, kWavenumberRange, "high_cutoff");
  Require(high_cutoff_cycle_per_m > 2 * low_cutoff_cycle_per_m, "high_cutoff",
          "must be above twice the low cut-off");
  RequireIn(noise_rms_m_per_s2, kNoiseRmsRange, "noise_rms");
  Require(noise_rms_m_per_s2 > 0, "noise_rms",
          "must be > 0 m/s^2 (a floor > 0 stands for model error)");
  Require(positive(noise_rms_rad_per_s) && noise_rms_rad_per_s < 1e3, "noise_rms_rad_per_s",
          "must be in (0, 1000) rad/s");
  Require(std::isfinite(noise_rms_rad_per_s2) && noise_rms_rad_per_s2 != 0 &&
              noise_rms_rad_per_s2 < 1e3,
          "noise_rms_rad_per_s2", "must be positive (or negative: same as the linear value)");
  Require(positive(speed_step_m_per_s) && speed_step_m_per_s <= 1, "speed_step_m_per_s",
          "must be in (0, 1] m/s");
  Require(noise_iterations >= 1 && noise_iterations <= 1000, "noise_iterations",
          "must be in 1..1000");
  Require(positive(noise_tolerance) && noise_tolerance < 1, "noise_tolerance", "must be in (0, 1)");
  Require(std::isfinite(airborne_acc_m_per_s2) && airborne_acc_m_per_s2 < 0,
          "airborne_acc_m_per_s2", "must be negative (m/s^2)");
  Require(std::isfinite(airborne_noise_factor) && airborne_noise_factor >= 1 &&
              airborne_noise_factor <= 1e6,
          "airborne_noise_factor", "must be in 1..1e6");
  Require(airborne_margin_samples >= 0 && airborne_margin_samples <= 1000,
          "airborne_margin_samples", "must be in 0..1000");
  Require(window_samples >= 1024 && window_samples <= (1L << 24), "window_samples",
          "must be in 1024..16777216");
  Require(std::isfinite(window_tolerance) && window_tolerance >= 1e-15 && window_tolerance <= 0.1,
          "window_tolerance", "must be in 1e-15..0.1");
}

std::string RoadSmootherSummary::BriefReport() const {
  std::string s = "kalman: " + std::to_string(samples) + " samples, mean NIS " +
                  FormatNumber(mean_nis) + " (" + std::to_string(noise_rms.size()) +
                  " if consistent), " + std::to_string(speed_models) + " speed model(s)";
  if (noise_iterations > 0) {
    s += ", noise RMS estimated in " + std::to_string(noise_iterations) + " updates:";
    for (long c = 0; c < noise_rms.size(); ++c) s += " " + FormatNumber(noise_rms(c));
  }
  if (windows > 0)
    s += ", " + std::to_string(windows) + " window(s) with steady gains per speed, overlap " +
         FormatNumber(overlap_m, 3) + " m";
  if (airborne_share > 0)
    s += ", wheel noise inflated (flagged airborne) " + FormatNumber(100 * airborne_share) +
         " % of the time";
  return s;
}

DiscreteModel Discretise(const vehicle::VehicleParams& vehicle, const RoadSmootherOptions& options,
                         double speed_m_per_s, double dt_s) {
  options.Validate();
  ModelCache<7> cache(vehicle, options, PaperChannels(vehicle, options), dt_s);
  const SpeedModel<7>& m = cache.At(speed_m_per_s);
  return {m.F, m.Q, m.H};
}

DiscreteModel Discretise(const vehicle::VehicleParams& vehicle, const vehicle::SensorSet& sensors,
                         const RoadSmootherOptions& options, double speed_m_per_s, double dt_s) {
  options.Validate();
  ModelCache<Eigen::Dynamic> cache(vehicle, options, SensorChannels(vehicle, sensors, options),
                                   dt_s);
  const SpeedModel<Eigen::Dynamic>& m = cache.At(speed_m_per_s);
  return {m.F, m.Q, m.H};
}

namespace {

void RequireEstimateInputs(const Mat& acc, int channels, const Vec& speed_m_per_s, const Vec& x_m,
                           double rate_hz, const RoadSmootherOptions& o) {
  const long n = acc.rows();
  Require(acc.cols() == channels, "acc",
          channels == 7 ? "needs the seven acceleration channels" : "needs one column per sensor");
  Require(n >= 2, "acc", "needs at least two samples");
  Require(speed_m_per_s.size() == n, "speed_m_per_s", "needs one speed per sample");
  Require(std::isfinite(rate_hz) && rate_hz > 0, "rate_hz", "must be positive");
  for (long k = 0; k < n; ++k)
    Require(std::isfinite(speed_m_per_s(k)) && speed_m_per_s(k) >= 0.5 && speed_m_per_s(k) <= 100,
            "speed_m_per_s", "must be within 0.5..100 m/s at every sample");
  Require(!o.tie_front_rear || x_m.size() == n, "x_m", "needed for the front/rear tie");
  // The prior's slope state decays as exp(-b v dt) per sample; its Van Loan
  // discretisation holds exp(+b v dt) terms that cancel. Measured on the
  // jeep at 20 m/s, 200 Hz: Q stays positive semidefinite to round-off
  // (min/max eigenvalue >= -1e-12) up to b v dt = 30 and is indefinite
  // (min/max -1) from 50 on, where the estimate turns NaN. The limit 20
  // keeps a margin; the default 4 cycle/m at 100 m/s and 200 Hz is 12.6.
  constexpr double kMaxPoleStep = 20;
  const double v_max = speed_m_per_s.maxCoeff();
  const double limit = kMaxPoleStep * rate_hz / (2 * M_PI * v_max);
  Require(o.high_cutoff_cycle_per_m <= limit, "high_cutoff",
          "must be at most " + FormatNumber(limit, 3) + " cycle/m for this run (20 rate / (2 pi " +
              "top speed), at " + FormatNumber(rate_hz) + " Hz and " + FormatNumber(v_max) +
              " m/s): a higher corner is far past what the samples resolve, and the prior's "
              "discretised model overflows");
}

// True if every sample falls in the speed model of the first one.
bool OneSpeedModel(const Vec& speed_m_per_s, double speed_step_m_per_s) {
  for (long k = 1; k < speed_m_per_s.size(); ++k)
    if (std::lround(speed_m_per_s(k) / speed_step_m_per_s) !=
        std::lround(speed_m_per_s(0) / speed_step_m_per_s))
      return false;
  return true;
}

// Covariance matching on the last pass's innovations: R_cc + mean(e_c^2) -
// mean(S_cc), kept above 1e-6 of the innovations' mean square, on the
// matched channels; the others take their copy_from channel's value.
// Returns the largest relative change of an rms.
template <int Y>
double MatchNoise(const Forward<Y>& f, const Channels<Y>& ch, typename Dims<Y>::VecY& r_diag) {
  double change = 0;
  for (int c = 0; c < ch.size(); ++c) {
    if (!ch.matched[c] || f.count(c) == 0) continue;
    const double nu2 = f.nu2(c) / f.count(c);
    const double r = std::max(r_diag(c) + nu2 - f.s_cc(c) / f.count(c), 1e-6 * nu2);
    change = std::max(change, std::abs(std::sqrt(r / r_diag(c)) - 1));
    r_diag(c) = r;
  }
  for (int c = 0; c < ch.size(); ++c)
    if (ch.copy_from[c] >= 0) r_diag(c) = r_diag(ch.copy_from[c]);
  return change;
}

// Backward pass (RTS) over the n filtered states of f into out.road_m and
// out.road_std_m. The gain J depends only on the filtered covariance and
// the model, so it is reused while both stay the same; the smoothed
// covariance is recomputed until it converges likewise.
template <int Y>
void SmoothBackward(const Forward<Y>& f, long n, RoadEstimate& out) {
  out.road_m.resize(n, 4);
  out.road_std_m.resize(n, 4);
  VecN xs = f.xf[n - 1];
  MatN ps = f.pf[f.p_index[n - 1]];
  auto record = [&](long k) {
    out.road_m.row(k) = xs.segment<4>(kZ).transpose();
    out.road_std_m.row(k) = ps.diagonal().segment<4>(kZ).cwiseMax(0.0).cwiseSqrt().transpose();
  };
  record(n - 1);
  MatN J, pp;
  int j_index = -1;
  const SpeedModel<Y>* j_model = nullptr;
  bool ps_steady = false;
  for (long k = n - 2; k >= 0; --k) {
    const SpeedModel<Y>& m = *f.model[k + 1];
    const bool same = f.p_index[k] == j_index && &m == j_model;
    if (!same) {
      const MatN& p = f.pf[f.p_index[k]];
      pp = Symmetric(m.F * p * m.F.transpose() + m.Q);
      J = Eigen::LDLT<MatN>(pp).solve(m.F * p).transpose();  // P_k F^T P_{k+1|k}^-1
      j_index = f.p_index[k];
      j_model = &m;
      ps_steady = false;
    }
    xs = f.xf[k] + J * (xs - m.F * f.xf[k]);
    if (!ps_steady) {
      const MatN pn = Symmetric(f.pf[f.p_index[k]] + J * (ps - pp) * J.transpose());
      ps_steady = same && Converged(pn, ps);
      ps = pn;
    }
    record(k);
  }
}

// The whole-run filter passes (time-varying filter, noise estimate), into f.
template <int Y>
void WholeRun(ModelCache<Y>& models, const Mat& acc, const Vec& speed_m_per_s,
              typename Dims<Y>::VecY& r_diag, const std::vector<std::uint8_t>& airborne,
              const RoadSmootherOptions& o, const Channels<Y>& ch, Forward<Y>& f, int& iterations) {
  const long n = acc.rows();
  // Passes of the noise estimate before the last need only the innovation
  // statistics: with one speed and no inflated channels the steady-state
  // filter gives them at matrix-vector cost (its start-up, the first tenth
  // of the run, left out).
  const bool steady_ok = o.estimate_noise && !o.airborne_inflation &&
                         OneSpeedModel(speed_m_per_s, o.speed_step_m_per_s);
  auto pass = [&](bool last) {
    if (last || !steady_ok ||
        !SteadyStatistics(models.At(speed_m_per_s(0)), acc, r_diag, n / 10, f))
      RunForward(models, acc, speed_m_per_s, r_diag, airborne, o.airborne_noise_factor, f);
  };
  pass(!o.estimate_noise);
  iterations = 0;
  if (o.estimate_noise) {
    // Innovation-based adaptive estimation by covariance matching (header):
    // update R from the last pass's innovations, then pass again.
    for (iterations = 1; iterations <= o.noise_iterations; ++iterations) {
      const bool last =
          MatchNoise(f, ch, r_diag) < o.noise_tolerance || iterations == o.noise_iterations;
      pass(last);
      if (last) break;
    }
    iterations = std::min(iterations, o.noise_iterations);
  }
}

// The whole estimate for the channels `ch`.
template <int Y>
RoadEstimate Estimate(const vehicle::VehicleParams& vehicle, const Channels<Y>& ch, const Mat& acc,
                      const Vec& speed_m_per_s, const Vec& x_m, double rate_hz,
                      const RoadSmootherOptions& o) {
  RequireEstimateInputs(acc, ch.size(), speed_m_per_s, x_m, rate_hz, o);
  const long n = acc.rows();
  ModelCache<Y> models(vehicle, o, ch, 1.0 / rate_hz);
  typename Dims<Y>::VecY r_diag = ch.r_diag;
  // Flagged airborne samples (all clear unless airborne_inflation).
  const std::vector<std::uint8_t> airborne =
      o.airborne_inflation ? AirborneMask(acc, o) : std::vector<std::uint8_t>(n, 0);

  Forward<Y> f(ch.size());
  RoadEstimate out;
  int iterations = 0;
  if (o.force_windowed || n > o.window_samples) {
    // A long run (header, "Long runs"): steady gains per speed bin, windows.
    Require(!o.airborne_inflation, "airborne_inflation",
            "needs a run of at most window_samples (" + std::to_string(o.window_samples) +
                ") samples: its flagged channels have no steady state");
    SteadyCache<Y> bins(models, o.speed_step_m_per_s, 1.0 / rate_hz);
    if (o.estimate_noise) {
      WindowedStatistics(bins, acc, speed_m_per_s, r_diag, n / 10, f);
      for (iterations = 1; iterations <= o.noise_iterations; ++iterations) {
        const bool last =
            MatchNoise(f, ch, r_diag) < o.noise_tolerance || iterations == o.noise_iterations;
        bins.Clear();
        if (last) break;
        WindowedStatistics(bins, acc, speed_m_per_s, r_diag, n / 10, f);
      }
      iterations = std::min(iterations, o.noise_iterations);
    }
    SmoothWindowed(bins, acc, speed_m_per_s, r_diag, 1.0 / rate_hz, o, out);
  } else {
    WholeRun(models, acc, speed_m_per_s, r_diag, airborne, o, ch, f, iterations);
    out.nis = f.nis;
    SmoothBackward(f, n, out);
  }
  out.summary.samples = n;
  out.summary.mean_nis = out.nis.mean();
  out.summary.speed_models = models.size();
  out.summary.noise_rms = r_diag.cwiseSqrt();
  out.summary.noise_iterations = iterations;
  long wheel_samples = 0;
  for (std::uint8_t b : airborne) wheel_samples += std::popcount(b);
  out.summary.airborne_share = static_cast<double>(wheel_samples) / (4.0 * static_cast<double>(n));
  out.summary.airborne_inflated = o.airborne_inflation;
  if (o.tie_front_rear) TieFrontRear(x_m, vehicle.wheelbase_m, out);
  return out;
}

}  // namespace

RoadEstimate EstimateRoad(const vehicle::VehicleParams& vehicle, const Mat& acc,
                          const Vec& speed_m_per_s, const Vec& x_m, double rate_hz,
                          const RoadSmootherOptions& o) {
  o.Validate();
  return Estimate<7>(vehicle, PaperChannels(vehicle, o), acc, speed_m_per_s, x_m, rate_hz, o);
}

RoadEstimate EstimateRoad(const vehicle::VehicleParams& vehicle, const vehicle::SensorSet& sensors,
                          const Mat& acc, const Vec& speed_m_per_s, const Vec& x_m, double rate_hz,
                          const RoadSmootherOptions& o) {
  o.Validate();
  Require(!o.airborne_inflation, "airborne_inflation",
          "needs the seven channels of the paper (its flag reads the wheel channels)");
  RoadEstimate e = Estimate<Eigen::Dynamic>(vehicle, SensorChannels(vehicle, sensors, o), acc,
                                            speed_m_per_s, x_m, rate_hz, o);
  if (!sensors.SeparatesLeftRight()) {
    // Nothing tells the tracks apart: the estimate of their mean is what is
    // estimated, written under both wheels of each axle.
    for (int axle = 0; axle < 2; ++axle) {
      const Vec mean = 0.5 * (e.road_m.col(2 * axle) + e.road_m.col(2 * axle + 1));
      e.road_m.col(2 * axle) = mean;
      e.road_m.col(2 * axle + 1) = mean;
    }
  }
  return e;
}

std::string WhatIsEstimated(const vehicle::SensorSet& sensors) {
  std::string s = sensors.SeparatesLeftRight()
                      ? "left and right tracks"
                      : "the mean of the left and right tracks (no roll sensor and no two "
                        "accelerometers across the vehicle: the tracks cannot be told apart), "
                        "written under both wheels";
  s += sensors.HasWheelChannels()
           ? "; front and rear from their own axles' channels, then tied (the rear rolls over the "
             "front's track a wheelbase later)"
           : "; front and rear through the body's bounce and pitch only, the rear tied to the "
             "front's track a wheelbase later";
  return s;
}

// The front/rear tie of TieFrontRear, in order over rows that arrive
// smoothed: row k leaves once a row more than a wheelbase ahead has come
// (or at the end), and the rows more than a wheelbase behind the next one
// are dropped. Each look-up finds the rows TieFrontRear's upper_bound over
// the whole run finds, so the arithmetic is the same.
struct StreamTie {
  struct Row {
    double t, x;
    std::array<double, 4> z, var;
  };
  double wheelbase_m = 0;
  bool tie = true;
  std::deque<Row> rows;  // rows[0] is run row `first`
  long first = 0;        // run index of rows[0]
  long next = 0;         // next run row to leave
  double x_first = 0;
  StreamSmoother::RowSink sink;

  void Add(const Row& r) {
    if (rows.empty() && next == 0) x_first = r.x;
    rows.push_back(r);
    Drain(false);
  }
  // Linear interpolation of column c of z (var: true) at x, as TieFrontRear's.
  bool Interp(bool var, int c, double x, bool at_end, double* out) const {
    const double x_last = rows.back().x;
    if (x < x_first || (at_end && x > x_last)) return false;
    const auto it = std::upper_bound(rows.begin(), rows.end(), x,
                                     [](double v, const Row& r) { return v < r.x; });
    const long i = it - rows.begin();
    const long n = static_cast<long>(rows.size());
    auto col = [&](long k) { return var ? rows[k].var[c] : rows[k].z[c]; };
    if (i >= n) {
      *out = col(n - 1);
      return true;
    }
    const long j = std::max(0L, i - 1);
    const double span = rows[i].x - rows[j].x;
    const double t = span > 0 ? (x - rows[j].x) / span : 0.0;
    *out = col(j) + t * (col(i) - col(j));
    return true;
  }
  void Drain(bool at_end) {
    while (next - first < static_cast<long>(rows.size())) {
      const Row& r = rows[next - first];
      if (tie && !at_end && !(rows.back().x > r.x + wheelbase_m)) return;
      std::array<double, 4> out = r.z;
      if (tie)
        for (int side = 0; side < 2; ++side) {
          const int f = side, rr = 2 + side;
          double z2, v2;
          if (Interp(false, rr, r.x + wheelbase_m, at_end, &z2) &&
              Interp(true, rr, r.x + wheelbase_m, at_end, &v2)) {
            const double w1 = 1 / r.var[f], w2 = 1 / v2;
            out[f] = (w1 * r.z[f] + w2 * z2) / (w1 + w2);
          }
          if (Interp(false, f, r.x - wheelbase_m, at_end, &z2) &&
              Interp(true, f, r.x - wheelbase_m, at_end, &v2)) {
            const double w1 = 1 / r.var[rr], w2 = 1 / v2;
            out[rr] = (w1 * r.z[rr] + w2 * z2) / (w1 + w2);
          }
        }
      sink(next, r.t, r.x, out.data());
      ++next;
      // Rows no later look-up can reach (behind x - wheelbase of the next row).
      if (next - first < static_cast<long>(rows.size())) {
        const double behind = rows[next - first].x - wheelbase_m;
        while (rows.size() >= 2 && first < next && rows[1].x <= behind) {
          rows.pop_front();
          ++first;
        }
      } else if (!tie) {
        rows.clear();
        first = next;
      }
    }
  }
};

struct StreamSmoother::Impl {
  struct Record {
    VecN xf;
    const SteadyBin<7>* bin;
    double pos_m, t_s, x_m;
  };
  Impl(const vehicle::VehicleParams& vehicle, double rate, const RoadSmootherOptions& opt,
       RowSink s)
      : o(opt),
        ch(PaperChannels(vehicle, opt)),
        rate_hz(rate),
        models(vehicle, opt, ch, 1.0 / rate),
        bins(models, opt.speed_step_m_per_s, 1.0 / rate) {
    r_diag = ch.r_diag;
    tie.wheelbase_m = vehicle.wheelbase_m;
    tie.tie = opt.tie_front_rear;
    tie.sink = std::move(s);
    buf.reserve(static_cast<size_t>(o.window_samples) + 4096);
    log_tol = std::log(1 / o.window_tolerance);
    road.resize(o.window_samples + 1, 4);
    road_std.resize(o.window_samples + 1, 4);
  }
  // SmoothWindowed's backward pass over buf, its first `count` rows to the tie.
  void Backward(long count, bool last) {
    const long m = static_cast<long>(buf.size());
    if (road.rows() < count) {
      road.resize(count, 4);
      road_std.resize(count, 4);
    }
    VecN xs = buf[m - 1].xf;
    MatN ps = buf[m - 1].bin->pf;
    bool carry = last;
    auto record = [&](long i) {
      road.row(i) = xs.segment<4>(kZ).transpose();
      if (carry)
        road_std.row(i) = ps.diagonal().segment<4>(kZ).cwiseMax(0.0).cwiseSqrt().transpose();
      else
        road_std.row(i) = buf[i].bin->road_std.transpose();
    };
    if (m - 1 < count) record(m - 1);
    for (long i = m - 2; i >= 0; --i) {
      const SteadyBin<7>& next = *buf[i + 1].bin;
      xs = buf[i].xf + next.J * (xs - next.model->F * buf[i].xf);
      if (carry) {
        const SteadyBin<7>& b = *buf[i].bin;
        ps = Symmetric(b.pf + next.J * (ps - next.pp) * next.J.transpose());
        carry = !Converged(ps, b.ps, 1e-6);
      }
      if (i < count) record(i);
    }
    ++windows;
    for (long i = 0; i < count; ++i) {
      StreamTie::Row r{buf[i].t_s, buf[i].x_m, {}, {}};
      for (int c = 0; c < 4; ++c) {
        r.z[c] = road(i, c);
        r.var[c] = road_std(i, c) * road_std(i, c);
      }
      tie.Add(r);
    }
  }

  RoadSmootherOptions o;
  Channels<7> ch;
  double rate_hz;
  ModelCache<7> models;
  SteadyCache<7> bins;
  Dims<7>::VecY r_diag;
  StreamTie tie;
  std::vector<Record> buf;
  Mat road, road_std;
  double log_tol = 0, overlap_m = 0, pos = 0, nis_sum = 0, v_max = 0;
  long k = 0, windows = 0;
  VecN x = VecN::Zero();
};

StreamSmoother::StreamSmoother(const vehicle::VehicleParams& vehicle, double rate_hz,
                               const RoadSmootherOptions& o, RowSink sink) {
  o.Validate();
  Require(!o.estimate_noise, "estimate_noise",
          "needs the run whole (a pass over it per update of the noise)");
  Require(!o.airborne_inflation, "airborne_inflation",
          "needs the run whole: its flagged channels have no steady state");
  Require(std::isfinite(rate_hz) && rate_hz > 0, "rate_hz", "must be positive");
  impl_ = std::make_unique<Impl>(vehicle, rate_hz, o, std::move(sink));
}

StreamSmoother::~StreamSmoother() = default;

void StreamSmoother::Push(const Vec& t_s, const Mat& acc, const Vec& speed, const Vec& x_m) {
  Impl& s = *impl_;
  const RoadSmootherOptions& o = s.o;
  const long n = acc.rows();
  Require(acc.cols() == 7, "acc", "needs the seven acceleration channels");
  Require(speed.size() == n && t_s.size() == n, "speed_m_per_s", "needs one speed per sample");
  Require(!o.tie_front_rear || x_m.size() == n, "x_m", "needed for the front/rear tie");
  for (long i = 0; i < n; ++i)
    Require(std::isfinite(speed(i)) && speed(i) >= 0.5 && speed(i) <= 100, "speed_m_per_s",
            "must be within 0.5..100 m/s at every sample");
  if (n > 0) s.v_max = std::max(s.v_max, speed.maxCoeff());
  // RequireEstimateInputs's limit on the prior's corner, at the top speed so far.
  constexpr double kMaxPoleStep = 20;
  const double limit = kMaxPoleStep * s.rate_hz / (2 * M_PI * s.v_max);
  Require(n == 0 || o.high_cutoff_cycle_per_m <= limit, "high_cutoff",
          "must be at most " + FormatNumber(limit, 3) + " cycle/m for this run (20 rate / (2 pi " +
              "top speed), at " + FormatNumber(s.rate_hz) + " Hz and " + FormatNumber(s.v_max) +
              " m/s): a higher corner is far past what the samples resolve, and the prior's "
              "discretised model overflows");
  const double dt = 1.0 / s.rate_hz;
  const long w = o.window_samples;
  for (long i = 0; i < n; ++i, ++s.k) {
    const SteadyBin<7>& b = s.bins.At(speed(i), s.r_diag);
    if (s.k > 0) s.x = b.model->F * s.x;
    const Dims<7>::VecY e = acc.row(i).transpose() - b.model->H * s.x;
    s.x += b.K * e;
    s.nis_sum += e.dot(b.s_inv * e);
    s.pos += speed(i) * dt;
    s.buf.push_back({s.x, &b, s.pos, t_s(i), x_m.size() == n ? x_m(i) : 0.0});
    if (static_cast<long>(s.buf.size()) > w) {
      s.overlap_m = std::max(s.overlap_m, s.log_tol / s.bins.min_decay_per_m());
      if (s.buf.back().pos_m - s.buf[w - 1].pos_m >= s.overlap_m) {
        s.Backward(w, false);
        s.buf.erase(s.buf.begin(), s.buf.begin() + w);
      }
    }
  }
}

RoadSmootherSummary StreamSmoother::Finish() {
  Impl& s = *impl_;
  Require(s.k >= 2, "acc", "needs at least two samples");
  s.Backward(static_cast<long>(s.buf.size()), true);
  s.buf.clear();
  s.tie.Drain(true);
  RoadSmootherSummary r;
  r.samples = s.k;
  r.mean_nis = s.nis_sum / static_cast<double>(s.k);
  r.speed_models = s.models.size();
  r.noise_rms = s.r_diag.cwiseSqrt();
  r.windows = s.windows;
  r.overlap_m = std::max(s.overlap_m, s.log_tol / s.bins.min_decay_per_m());
  return r;
}

RoadEstimate EstimateRoadOfRun(const vehicle::VehicleParams& vehicle,
                               const vehicle::SensorSet* sensors, const vehicle::Run& run,
                               double speed_m_per_s, const std::string& source,
                               RoadSmootherOptions options) {
  const Vec v = speed_m_per_s > 0 ? Vec::Constant(run.t_s.size(), speed_m_per_s)
                                  : vehicle::RunSpeed(run, source);
  options.tie_front_rear = options.tie_front_rear && run.x_m.size() == run.t_s.size();
  return sensors ? EstimateRoad(vehicle, *sensors, run.acc, v, run.x_m, run.rate_hz(), options)
                 : EstimateRoad(vehicle, run.acc, v, run.x_m, run.rate_hz(), options);
}

}  // namespace roadprof::kalman
