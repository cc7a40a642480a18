#include "roadprof/calibrate/calibrate.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/parallel.h"
#include "roadprof/train/problem.h"
#include "roadprof/vehicle/speed_profile.h"
#include "roadprof/vehicle/variant.h"

namespace roadprof::calibrate {
namespace {

using vehicle::VehicleParams;

std::string Num(double v, int digits = 4) { return FormatNumber(v, digits); }

double Pearson(const Vec& a, const Vec& b) {
  const double ma = a.mean(), mb = b.mean();
  const double sab = ((a.array() - ma) * (b.array() - mb)).sum();
  const double saa = (a.array() - ma).square().sum(), sbb = (b.array() - mb).square().sum();
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

double StdDev(const Vec& a) {
  return a.size() > 1 ? std::sqrt((a.array() - a.mean()).square().sum() / (a.size() - 1)) : 0.0;
}

// Linear interpolation of y(x) at q (x increasing), held beyond the ends.
double Interp(const Vec& x, const Vec& y, double q) {
  const Eigen::Index n = x.size();
  if (q <= x[0]) return y[0];
  if (q >= x[n - 1]) return y[n - 1];
  const Eigen::Index i = std::upper_bound(x.data(), x.data() + n, q) - x.data() - 1;
  const double f = (q - x[i]) / (x[i + 1] - x[i]);
  return y[i] + f * (y[i + 1] - y[i]);
}

// The contact length is optimised as its square (see the header).
bool Squared(const ParameterSpec& p) { return p.kind == ParameterKind::kContactLength; }
double ToInternal(const ParameterSpec& p, double v) { return Squared(p) ? v * v : v; }
double FromInternal(const ParameterSpec& p, double u) {
  return Squared(p) ? std::sqrt(std::max(u, 0.0)) : u;
}
double InternalScale(const ParameterSpec& p) { return Squared(p) ? p.scale * p.scale : p.scale; }

// Every sensor's correction at `values` (the start's where not free).
std::vector<SensorCorrection> Corrections(const vehicle::SensorSet& set,
                                          const std::vector<ParameterSpec>& specs,
                                          const Vec& values) {
  std::vector<SensorCorrection> c(set.sensors.size());
  for (size_t i = 0; i < c.size(); ++i) {
    c[i].column = set.sensors[i].column;
    c[i].delay_s = set.sensors[i].delay_s;
    c[i].bias = set.sensors[i].bias;
  }
  for (size_t k = 0; k < specs.size(); ++k) {
    const ParameterSpec& p = specs[k];
    if (p.vehicle()) continue;
    SensorCorrection& s = c[static_cast<size_t>(p.sensor)];
    if (p.kind == ParameterKind::kDelay) s.delay_s = values[static_cast<Eigen::Index>(k)];
    if (p.kind == ParameterKind::kGain) s.gain = values[static_cast<Eigen::Index>(k)];
    if (p.kind == ParameterKind::kBias) s.bias = values[static_cast<Eigen::Index>(k)];
  }
  return c;
}

// y = gain * raw(t - delay) + bias per column (linear interpolation, held
// beyond the ends; a negative delay is an early time stamp).
void ApplySensors(const Mat& raw, const std::vector<SensorCorrection>& c, double rate_hz,
                  Mat* out) {
  const Eigen::Index n = raw.rows();
  out->resize(n, raw.cols());
  for (Eigen::Index j = 0; j < raw.cols(); ++j) {
    const SensorCorrection& s = c[static_cast<size_t>(j)];
    const double d = s.delay_s * rate_hz;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double q = std::clamp(static_cast<double>(i) - d, 0.0, static_cast<double>(n - 1));
      const Eigen::Index i0 = std::min(static_cast<Eigen::Index>(q), n - 2);
      const double f = q - static_cast<double>(i0);
      (*out)(i, j) = s.gain * (raw(i0, j) + f * (raw(i0 + 1, j) - raw(i0, j))) + s.bias;
    }
  }
}

// A speed profile from the run's x and speed, x shifted by `shift`, with a
// knot at `from` if it starts before the run (held speed).
vehicle::SpeedProfile ProfileOf(const vehicle::Run& run, double shift, double from) {
  std::vector<double> x, v;
  if (from < run.x_m[0] + shift) {
    x.push_back(from);
    v.push_back(run.speed_m_per_s[0]);
  }
  for (Eigen::Index i = 0; i < run.x_m.size(); ++i) {
    const double xi = run.x_m[i] + shift;
    if (!x.empty() && xi <= x.back()) continue;
    x.push_back(xi);
    v.push_back(run.speed_m_per_s[i]);
  }
  vehicle::SpeedProfile p;
  p.x_m = Eigen::Map<Vec>(x.data(), static_cast<Eigen::Index>(x.size()));
  p.speed_m_per_s = Eigen::Map<Vec>(v.data(), static_cast<Eigen::Index>(v.size()));
  return p;
}

// Finite-difference steps, fractions of a parameter's scale. The nonlinear
// jeep's simulated accelerations are not smooth in its parameters below
// changes of about 1 % (thousands of force-law events a run, each located
// to 1e-4 of a step): central differences over 0.1 % of a factor changed
// by 100 % with the step, over 3 % by 10-15 % (damper factor, class C at
// 15 m/s), which LM tolerates. The sensor corrections need no simulation
// and are smooth.
constexpr double kVehicleStep = 0.3;
constexpr double kSensorStep = 1e-3;

// The output-error problem on the fitted rows.
class OutputErrorProblem : public train::LeastSquaresProblem {
 public:
  // `run` is the measured run from row `first` (x there xa); its rows are
  // simulated with the front axle at run x + offset.
  OutputErrorProblem(const VehicleParams& start, const vehicle::SensorSet& set,
                     std::vector<ParameterSpec> specs, const road::RoadProfile& road,
                     const vehicle::Run& run, Eigen::Index first, double rate_hz, Mat measured,
                     Eigen::Index fit_begin, Eigen::Index fit_end, Vec scale, int threads)
      : start_(start),
        set_(set),
        specs_(std::move(specs)),
        road_(road),
        run_(run),
        first_(first),
        measured_(std::move(measured)),
        fit_begin_(fit_begin),
        fit_end_(fit_end),
        scale_(std::move(scale)),
        threads_(threads) {
    sim_.rate_hz = rate_hz;
    sim_.duration_s = static_cast<double>(measured_.rows() - 1) / rate_hz;
    constant_speed_ = run.speed_m_per_s.maxCoeff() - run.speed_m_per_s.minCoeff() <=
                      1e-9 * run.speed_m_per_s.maxCoeff();
    if (constant_speed_) sim_.speed_m_per_s = run.speed_m_per_s[0];
    bare_ = set_;
    for (auto& s : bare_.sensors) s.noise_rms = s.bias = s.delay_s = 0;
  }

  int num_parameters() const override { return static_cast<int>(specs_.size()); }
  int num_residuals() const override {
    return static_cast<int>((fit_end_ - fit_begin_) * measured_.cols());
  }
  long simulations() const { return simulations_; }
  const std::vector<ParameterSpec>& specs() const { return specs_; }

  // Physical values from internal ones.
  Vec Values(const Vec& u) const {
    Vec v(u.size());
    for (Eigen::Index k = 0; k < u.size(); ++k)
      v[k] = FromInternal(specs_[static_cast<size_t>(k)], u[k]);
    return v;
  }

  // The sensors' kinematic readings of the vehicle at internal `u` [rows x m].
  Mat Raw(const Vec& u) {
    const Vec values = Values(u);
    const VehicleParams p = ApplyParameters(start_, specs_, values);
    double offset = 0;
    for (size_t k = 0; k < specs_.size(); ++k)
      if (specs_[k].kind == ParameterKind::kOffset) offset = values[static_cast<Eigen::Index>(k)];
    vehicle::SimulationOptions sim = sim_;
    sim.start_m = run_.x_m[first_] + offset;
    if (!constant_speed_) sim.speed_profile = ProfileOf(run_, offset, *sim.start_m);
    const vehicle::Run run = vehicle::Simulate(p, road_, sim);
    ++simulations_;
    const Mat raw = vehicle::SensorReadings(bare_, p, run, 0);
    ROADPROF_CHECK(raw.rows() >= measured_.rows(), "simulated run shorter than the measured one");
    return raw.topRows(measured_.rows());
  }

  // The simulated readings (sensor corrections applied) from raw ones.
  Mat Readings(const Mat& raw, const Vec& u) const {
    Mat out;
    ApplySensors(raw, Corrections(set_, specs_, Values(u)), sim_.rate_hz, &out);
    return out;
  }

  void ResidualsOf(const Mat& readings, Vec* r) const {
    const Eigen::Index n = fit_end_ - fit_begin_;
    r->resize(n * measured_.cols());
    for (Eigen::Index c = 0; c < measured_.cols(); ++c)
      r->segment(c * n, n) =
          (readings.col(c).segment(fit_begin_, n) - measured_.col(c).segment(fit_begin_, n)) /
          scale_[c];
  }

  double Residuals(const Vec& u, Vec* r) override {
    ResidualsOf(Readings(Raw(u), u), r);
    return r->squaredNorm();
  }

  // Central differences (one-sided at a bound or where a side gives no valid
  // vehicle); the vehicle columns' simulations run in parallel, the sensor
  // columns reuse the centre's simulation.
  void Jacobian(const Vec& u, Mat* J) override {
    const Eigen::Index p = u.size();
    const Mat centre_raw = Raw(u);
    Vec r0;
    ResidualsOf(Readings(centre_raw, u), &r0);
    J->resize(r0.size(), p);
    std::vector<Vec> up(static_cast<size_t>(p)), lo(static_cast<size_t>(p));
    std::vector<double> hu(static_cast<size_t>(p), 0), hl(static_cast<size_t>(p), 0);
    std::vector<std::function<void()>> tasks;
    for (Eigen::Index k = 0; k < p; ++k) {
      const ParameterSpec& s = specs_[static_cast<size_t>(k)];
      const double h = (s.vehicle() ? kVehicleStep : kSensorStep) * InternalScale(s);
      const double ulo = ToInternal(s, s.lower), uhi = ToInternal(s, s.upper);
      hu[static_cast<size_t>(k)] = std::min(u[k] + h, uhi) - u[k];
      hl[static_cast<size_t>(k)] = u[k] - std::max(u[k] - h, ulo);
      for (int side : {+1, -1}) {
        const double step = side > 0 ? hu[static_cast<size_t>(k)] : -hl[static_cast<size_t>(k)];
        if (step == 0) continue;
        Vec* slot = side > 0 ? &up[static_cast<size_t>(k)] : &lo[static_cast<size_t>(k)];
        auto run = [this, &u, &centre_raw, k, step, slot, s] {
          Vec w = u;
          w[k] += step;
          try {
            ResidualsOf(Readings(s.vehicle() ? Raw(w) : centre_raw, w), slot);
          } catch (const InputError&) {
            slot->resize(0);  // no valid vehicle on this side
          }
        };
        if (s.vehicle())
          tasks.push_back(run);
        else
          run();
      }
    }
    RunParallel(tasks, threads_);
    for (Eigen::Index k = 0; k < p; ++k) {
      const size_t i = static_cast<size_t>(k);
      const bool has_up = up[i].size() > 0, has_lo = lo[i].size() > 0;
      if (has_up && has_lo)
        J->col(k) = (up[i] - lo[i]) / (hu[i] + hl[i]);
      else if (has_up)
        J->col(k) = (up[i] - r0) / hu[i];
      else if (has_lo)
        J->col(k) = (r0 - lo[i]) / hl[i];
      else
        J->col(k).setZero();
    }
  }

 private:
  const VehicleParams& start_;
  const vehicle::SensorSet& set_;
  vehicle::SensorSet bare_;  // noise, bias and delay zero: the kinematics alone
  std::vector<ParameterSpec> specs_;
  const road::RoadProfile& road_;
  const vehicle::Run& run_;
  Eigen::Index first_;
  bool constant_speed_ = true;
  vehicle::SimulationOptions sim_;
  Mat measured_;  // [rows x m]
  Eigen::Index fit_begin_, fit_end_;
  Vec scale_;  // [m]
  int threads_;
  std::atomic<long> simulations_{0};
};

struct FlatResult {
  std::vector<int> keep;                          // indices into specs
  std::vector<std::pair<int, std::string>> held;  // index, why
};

// Flat directions of the column-normalised, scale-weighted J^T J (header).
FlatResult FindFlat(const Mat& J, const std::vector<ParameterSpec>& specs, double condition_limit) {
  FlatResult out;
  std::vector<int> keep;
  Vec norm(J.cols());
  for (Eigen::Index k = 0; k < J.cols(); ++k)
    norm[k] = J.col(k).norm() * InternalScale(specs[static_cast<size_t>(k)]);
  const double max_norm = norm.maxCoeff();
  for (Eigen::Index k = 0; k < J.cols(); ++k) {
    if (!(norm[k] > 1e-6 * max_norm) || !std::isfinite(norm[k]))
      out.held.push_back({static_cast<int>(k), "no effect on the accelerations (column " +
                                                   Num(norm[k] / max_norm, 2) +
                                                   " of the largest)"});
    else
      keep.push_back(static_cast<int>(k));
  }
  for (;;) {
    if (keep.empty()) break;
    const Eigen::Index q = static_cast<Eigen::Index>(keep.size());
    Mat Jn(J.rows(), q);
    for (Eigen::Index i = 0; i < q; ++i) Jn.col(i) = J.col(keep[i]) / J.col(keep[i]).norm();
    const Mat A = Jn.transpose() * Jn;
    Eigen::SelfAdjointEigenSolver<Mat> eig(A);
    const Vec& lambda = eig.eigenvalues();  // ascending
    if (lambda[0] >= lambda[q - 1] / condition_limit) break;
    const Vec v = eig.eigenvectors().col(0);
    Eigen::Index worst = 0;
    v.cwiseAbs().maxCoeff(&worst);
    std::string with;
    for (Eigen::Index i = 0; i < q; ++i)
      if (i != worst && std::abs(v[i]) > 0.1)
        with += (with.empty() ? "" : ", ") + specs[static_cast<size_t>(keep[i])].name + " " +
                Num(v[i] / v[worst], 2);
    out.held.push_back({keep[worst], "flat direction (eigenvalue " +
                                         Num(lambda[0] / lambda[q - 1], 2) +
                                         " of the largest, limit " + Num(1 / condition_limit, 2) +
                                         ")" + (with.empty() ? "" : " with " + with)});
    keep.erase(keep.begin() + worst);
  }
  out.keep = keep;
  return out;
}

// Integrated autocorrelation time of residual columns (header), weighted
// by their variance.
double AutocorrelationTime(const Vec& r, Eigen::Index n, Eigen::Index channels) {
  double num = 0, den = 0;
  const Eigen::Index max_lag = std::min<Eigen::Index>(n / 4, 2000);
  for (Eigen::Index c = 0; c < channels; ++c) {
    const Vec e = r.segment(c * n, n).array() - r.segment(c * n, n).mean();
    const double v0 = e.squaredNorm();
    if (!(v0 > 0)) continue;
    double tau = 1;
    for (Eigen::Index k = 1; k < max_lag; ++k) {
      const double rho = e.head(n - k).dot(e.tail(n - k)) / v0;
      if (rho <= 0) break;
      tau += 2 * rho;
    }
    num += tau * v0;
    den += v0;
  }
  return den > 0 ? std::max(1.0, num / den) : 1.0;
}

}  // namespace

std::vector<ParameterSpec> AllParameters(const VehicleParams& start,
                                         const vehicle::SensorSet& sensors) {
  using K = ParameterKind;
  const std::string f = "x start";
  std::vector<ParameterSpec> p = {
      {"sprung_mass", K::kSprungMass, -1, 1, 0.6, 1.6, 0.1, f, "sprung mass (axle loads follow)"},
      {"cg_x", K::kCgX, -1, 0, -0.4, 0.4, 0.05, "m", "sprung CG moved forward"},
      {"pitch_inertia", K::kPitchInertia, -1, 1, 0.5, 2, 0.1, f, "body pitch inertia"},
      {"roll_inertia", K::kRollInertia, -1, 1, 0.5, 2, 0.1, f, "body roll inertia"},
      {"unsprung_front", K::kUnsprungFront, -1, 1, 0.5, 2, 0.1, f, "front axle mass"},
      {"unsprung_rear", K::kUnsprungRear, -1, 1, 0.5, 2, 0.1, f, "rear axle mass"},
      {"spring_front", K::kSpringFront, -1, 1, 0.5, 2, 0.1, f, "front spring forces"},
      {"spring_rear", K::kSpringRear, -1, 1, 0.5, 2, 0.1, f, "rear spring forces"},
      {"damper_front", K::kDamperFront, -1, 1, 0.3, 3, 0.1, f, "front damper forces"},
      {"damper_rear", K::kDamperRear, -1, 1, 0.3, 3, 0.1, f, "rear damper forces"},
      {"tyre_stiffness", K::kTyreStiffness, -1, 1, 0.5, 2, 0.1, f, "tyre vertical stiffness"},
      {"tyre_damping", K::kTyreDamping, -1, 1, 0.1, 10, 0.3, f, "tyre vertical damping"},
      {"contact_length", K::kContactLength, -1, start.tyre.contact_length_m, 0, 0.4, 0.1, "m",
       "tyre contact (enveloping) length"},
  };
  const char* kinds[] = {"delay", "gain", "bias"};
  for (int k = 0; k < 3; ++k)
    for (size_t i = 0; i < sensors.sensors.size(); ++i) {
      const vehicle::SensorSpec& s = sensors.sensors[i];
      const std::string unit = s.kind == vehicle::SensorKind::kGyro                   ? "rad/s"
                               : s.kind == vehicle::SensorKind::kAngularAccelerometer ? "rad/s^2"
                                                                                      : "m/s^2";
      ParameterSpec q;
      q.name = std::string(kinds[k]) + "." + s.column;
      q.sensor = static_cast<int>(i);
      if (k == 0) {
        q.kind = K::kDelay;
        q.start = s.delay_s;
        q.lower = -0.05;
        q.upper = 0.1;
        q.scale = 0.005;
        q.unit = "s";
        q.help = "time stamp late by";
      } else if (k == 1) {
        q.kind = K::kGain;
        q.start = 1;
        q.lower = 0.5;
        q.upper = 2;
        q.scale = 0.05;
        q.unit = f;
        q.help = "sensor gain";
      } else {
        q.kind = K::kBias;
        q.start = s.bias;
        q.lower = -10;
        q.upper = 10;
        q.scale = 0.1;
        q.unit = unit;
        q.help = "sensor bias";
      }
      p.push_back(q);
    }
  return p;
}

std::vector<ParameterSpec> ParseFree(std::string_view list, const VehicleParams& start,
                                     const vehicle::SensorSet& sensors, std::string_view field) {
  const std::vector<ParameterSpec> all = AllParameters(start, sensors);
  std::set<std::string> wanted;
  std::string names;
  for (const auto& p : all)
    if (p.vehicle()) names += (names.empty() ? "" : ", ") + p.name;
  names += "; per sensor delay.COLUMN, gain.COLUMN, bias.COLUMN (or delay, gain, bias for all)";
  auto add = [&](const std::string& name) {
    if (!wanted.insert(name).second)
      throw InputError({"", 0, std::string(field)}, "names " + QuoteForMessage(name) + " twice");
  };
  std::string text(list);
  for (size_t b = 0; b <= text.size();) {
    size_t e = text.find(',', b);
    if (e == std::string::npos) e = text.size();
    std::string name = text.substr(b, e - b);
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    b = e + 1;
    if (name == "default") {
      std::string d(kDefaultFree);
      for (size_t i = 0; i <= d.size();) {
        size_t j = d.find(',', i);
        if (j == std::string::npos) j = d.size();
        add(d.substr(i, j - i));
        i = j + 1;
      }
      continue;
    }
    if (name == "delay" || name == "gain" || name == "bias") {
      for (const auto& s : sensors.sensors) add(name + "." + s.column);
      continue;
    }
    const bool known =
        std::any_of(all.begin(), all.end(), [&](const ParameterSpec& p) { return p.name == name; });
    if (!known)
      throw InputError({"", 0, std::string(field)},
                       "unknown parameter " + QuoteForMessage(name) + "; known: " + names);
    add(name);
  }
  std::vector<ParameterSpec> out;
  for (const auto& p : all)
    if (wanted.count(p.name)) out.push_back(p);
  return out;
}

VehicleParams ApplyParameters(const VehicleParams& start, const std::vector<ParameterSpec>& specs,
                              const Vec& values) {
  ROADPROF_CHECK(values.size() == static_cast<Eigen::Index>(specs.size()), "one value per spec");
  using K = ParameterKind;
  double mass = 1, cg = 0, pitch = 1, roll = 1, uf = 1, ur = 1, sf = 1, sr = 1, df = 1, dr = 1,
         kt = 1, ct = 1, contact = start.tyre.contact_length_m;
  for (size_t k = 0; k < specs.size(); ++k) {
    const double v = values[static_cast<Eigen::Index>(k)];
    switch (specs[k].kind) {
      case K::kSprungMass:
        mass = v;
        break;
      case K::kCgX:
        cg = v;
        break;
      case K::kPitchInertia:
        pitch = v;
        break;
      case K::kRollInertia:
        roll = v;
        break;
      case K::kUnsprungFront:
        uf = v;
        break;
      case K::kUnsprungRear:
        ur = v;
        break;
      case K::kSpringFront:
        sf = v;
        break;
      case K::kSpringRear:
        sr = v;
        break;
      case K::kDamperFront:
        df = v;
        break;
      case K::kDamperRear:
        dr = v;
        break;
      case K::kTyreStiffness:
        kt = v;
        break;
      case K::kTyreDamping:
        ct = v;
        break;
      case K::kContactLength:
        contact = v;
        break;
      default:
        break;
    }
  }
  const vehicle::VehicleStatics s0 = vehicle::Statics(start);
  VehicleParams q = start;
  const double L = start.wheelbase_m, ms = mass * s0.sprung_mass_kg;
  const double a = s0.sprung_cg_to_front_axle_m - cg;  // new CG to front axle
  q.front.unsprung_mass_kg *= uf;
  q.rear.unsprung_mass_kg *= ur;
  q.front.load_mass_kg = q.front.unsprung_mass_kg + ms * (L - a) / L;
  q.rear.load_mass_kg = q.rear.unsprung_mass_kg + ms * a / L;
  q.pitch_inertia_kg_m2 *= pitch;
  q.roll_inertia_kg_m2 *= roll;
  for (double& f : q.front.spring.force_N) f *= sf;
  for (double& f : q.rear.spring.force_N) f *= sr;
  for (double& f : q.front.damper.force_N) f *= df;
  for (double& f : q.rear.damper.force_N) f *= dr;
  q.tyre.stiffness_N_per_m *= kt;
  q.tyre.damping_N_s_per_m *= ct;
  q.tyre.contact_length_m = contact;
  if (!(a > 0 && a < L)) throw InputError({"", 0, "cg_x"}, "puts the sprung CG off the wheelbase");
  // The stops stay at their deflections from the free length.
  vehicle::MoveStopTravelsToNewStatics(start, &q);
  Require(q.front.bump_travel_m > 0 && q.rear.bump_travel_m > 0, "sprung_mass",
          "sits the body on its bump stops");
  Require(q.front.rebound_travel_m > 0 && q.rear.rebound_travel_m > 0, "sprung_mass",
          "lifts the body onto its rebound stops");
  q.Validate();
  return q;
}

void CalibrationOptions::Validate() const {
  RequireIn(max_offset_m, Range{0, 50, false, false, "m"}, "max_offset");
  RequireIn(skip_start_s, Range{0, 60, false, false, "s"}, "skip_start");
  RequireIn(skip_end_s, Range{0, 60, false, false, "s"}, "skip_end");
  RequireIn(min_length_m, Range{10, 1e6, false, false, "m"}, "min_length");
  RequireIn(min_correlation, Range{0, 1, false, true, ""}, "min_correlation");
  Require(max_iterations >= 1 && max_iterations <= 1000, "max_iterations", "must be in [1, 1000]");
  RequireIn(condition_limit, Range{10, 1e15, false, false, ""}, "condition_limit");
  Require(threads >= 1 && threads <= 256, "threads", "must be in [1, 256]");
}

std::string CalibrationSummary::BriefReport(bool with_time) const {
  int held = 0;
  for (const auto& p : parameters) held += !p.identified;
  return "calibrated " + std::to_string(identified.size()) + " parameter(s) (" +
         std::to_string(held) + " held), cost " + Num(cost_before) + " -> " + Num(cost_after) +
         ", x offset " + Num(x_offset_m) + " m, " + std::to_string(iterations) + " iterations, " +
         std::to_string(simulations) + " simulations" +
         (with_time ? ", " + Num(time_s, 3) + " s" : std::string()) + " (" + termination + ")";
}

CalibrationSummary Calibrate(const VehicleParams& start, const vehicle::SensorSet& sensors,
                             const vehicle::Run& run, const road::RoadProfile& reference,
                             const CalibrationOptions& options, const CalibrationSources& sources,
                             const ProgressFunction& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  options.Validate();
  start.Validate();
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  const std::vector<ParameterSpec> all_free = ParseFree(options.free, start, sensors, "free");
  Require(!all_free.empty(), "free", "names no parameter");
  const Eigen::Index n = run.t_s.size(), m = run.acc.cols();
  ROADPROF_CHECK(m == static_cast<Eigen::Index>(sensors.sensors.size()), "one column per sensor");
  if (run.x_m.size() != n || run.speed_m_per_s.size() != n || n < 2)
    throw InputError({sources.run, 0, "x_m"},
                     "calibration needs the run's x_m (or speed_m_per_s to integrate)");
  const double rate = (n - 1) / (run.t_s[n - 1] - run.t_s[0]);

  // The rows whose front and rear axles, at any offset searched and with
  // the longest contact patch, are on the reference.
  const double M = options.max_offset_m, half_patch = 0.2;
  const double lo_x = reference.x0_m + start.wheelbase_m + M + half_patch + 0.01;
  const double hi_x = reference.end_m() - M - half_patch - 0.01;
  Eigen::Index ia = 0, ib = n - 1;
  while (ia < n && run.x_m[ia] < lo_x) ++ia;
  while (ib >= 0 && run.x_m[ib] > hi_x) --ib;
  const std::string ranges = "the run's x_m covers [" + Num(run.x_m[0], 6) + ", " +
                             Num(run.x_m[n - 1], 6) + "] m, the reference [" +
                             Num(reference.x0_m, 6) + ", " + Num(reference.end_m(), 6) +
                             "] m (the front axle needs [" + Num(lo_x, 6) + ", " + Num(hi_x, 6) +
                             "] m: wheelbase, +-" + Num(M) + " m offset searched, contact patch)";
  if (ia >= ib)
    throw InputError({sources.run, 0, "x_m"}, "does not overlap the reference: " + ranges);
  // Fitted rows: after skip_start_s, before skip_end_s.
  const Eigen::Index fit_begin = static_cast<Eigen::Index>(std::ceil(options.skip_start_s * rate));
  const Eigen::Index rows = ib - ia + 1;
  const Eigen::Index fit_end =
      rows - static_cast<Eigen::Index>(std::ceil(options.skip_end_s * rate));
  const double fitted_m =
      fit_end - fit_begin > 1 ? run.x_m[ia + fit_end - 1] - run.x_m[ia + fit_begin] : 0.0;
  if (fitted_m < options.min_length_m)
    throw InputError({sources.run, 0, "x_m"},
                     "too short to calibrate: " + Num(fitted_m) + " m fitted after dropping " +
                         Num(options.skip_start_s) + " s at the start and " +
                         Num(options.skip_end_s) + " s at the end, at least " +
                         Num(options.min_length_m) + " m needed; " + ranges);
  const Mat measured = run.acc.middleRows(ia, rows);
  Vec scale(m);
  for (Eigen::Index c = 0; c < m; ++c) {
    scale[c] = StdDev(measured.col(c).segment(fit_begin, fit_end - fit_begin));
    if (!(scale[c] > 0))
      throw InputError({sources.run, 0, sensors.sensors[static_cast<size_t>(c)].column},
                       "is constant over the fitted rows: nothing to fit");
  }
  const bool constant_speed = run.speed_m_per_s.maxCoeff() - run.speed_m_per_s.minCoeff() <=
                              1e-9 * run.speed_m_per_s.maxCoeff();
  const Vec start_values = [&] {
    Vec v(static_cast<Eigen::Index>(all_free.size()));
    for (size_t k = 0; k < all_free.size(); ++k)
      v[static_cast<Eigen::Index>(k)] = all_free[k].start;
    return v;
  }();

  // 1. The offset: the start vehicle over the reference, M m either side.
  vehicle::SensorSet bare = sensors;
  for (auto& s : bare.sensors) s.noise_rms = s.bias = s.delay_s = 0;
  const double xa = run.x_m[ia], xb = run.x_m[ib];
  vehicle::SimulationOptions wide;
  wide.rate_hz = rate;
  wide.start_m = xa - M;
  if (constant_speed) {
    wide.speed_m_per_s = run.speed_m_per_s[0];
    wide.duration_s = (xb - xa + 2 * M) / wide.speed_m_per_s;
  } else {
    wide.speed_profile = ProfileOf(run, 0, xa - M);
    wide.duration_s = vehicle::DriveKinematics(xa - M, *wide.speed_profile).TimeAt(xb + M);
  }
  say("aligning the run with the reference (offsets within +-" + Num(M) + " m)");
  const vehicle::Run wide_run = vehicle::Simulate(start, reference, wide);
  Mat wide_y;
  ApplySensors(vehicle::SensorReadings(bare, start, wide_run, 0),
               Corrections(sensors, all_free, start_values), rate, &wide_y);
  const double dx = 0.02;
  const double g0 = run.x_m[ia + fit_begin], g1 = run.x_m[ia + fit_end - 1];
  const Eigen::Index K = static_cast<Eigen::Index>(std::floor((g1 - g0) / dx)) + 1;
  const Eigen::Index J = static_cast<Eigen::Index>(std::floor(M / dx));
  Vec lag_r = Vec::Zero(2 * J + 1);
  const Vec run_x = run.x_m.segment(ia, rows);
  for (Eigen::Index c = 0; c < m; ++c) {
    Vec meas(K), sim(K + 2 * J);
    for (Eigen::Index k = 0; k < K; ++k) meas[k] = Interp(run_x, measured.col(c), g0 + k * dx);
    for (Eigen::Index k = 0; k < K + 2 * J; ++k)
      sim[k] = Interp(wide_run.x_m, wide_y.col(c), g0 + (k - J) * dx);
    for (Eigen::Index j = 0; j <= 2 * J; ++j) lag_r[j] += Pearson(meas, sim.segment(j, K)) / m;
  }
  Eigen::Index best = 0;
  lag_r.maxCoeff(&best);
  double offset = (best - J) * dx;
  if (best > 0 && best < 2 * J) {
    const double a = lag_r[best - 1], b = lag_r[best], c = lag_r[best + 1];
    const double den = a - 2 * b + c;
    if (den < 0) offset += 0.5 * dx * (a - c) / den;
  }
  const double offset_r = lag_r[best];
  say("x offset " + Num(offset) + " m (reference x = run x + offset), mean r " + Num(offset_r, 3));
  if (offset_r < options.min_correlation)
    throw InputError({sources.run, 0, "acc"},
                     "does not show the reference road: the start vehicle's simulated channels "
                     "correlate with the run's at mean r " +
                         Num(offset_r, 3) + " at best (offset " + Num(offset) +
                         " m), below --min-correlation " + Num(options.min_correlation) +
                         " (a road too smooth for the sensors' noise, another road, or an "
                         "offset beyond --max-offset)");

  // 2. The problem at that offset, the offset free within a metre of it.
  std::vector<ParameterSpec> free_specs = all_free;
  {
    ParameterSpec q;
    q.name = "x_offset";
    q.kind = ParameterKind::kOffset;
    q.start = offset;
    q.lower = std::max(-M, offset - 0.5);
    q.upper = std::min(M, offset + 0.5);
    q.scale = 0.01;
    q.unit = "m";
    q.help = "reference x - run x";
    free_specs.push_back(q);
  }

  CalibrationSummary out;
  out.x_offset_m = offset;
  out.offset_correlation = offset_r;
  out.fitted_length_m = fitted_m;
  out.fitted_duration_s = (fit_end - fit_begin - 1) / rate;
  out.speed_min_m_per_s = run.speed_m_per_s.segment(ia, rows).minCoeff();
  out.speed_max_m_per_s = run.speed_m_per_s.segment(ia, rows).maxCoeff();

  Vec u_all(static_cast<Eigen::Index>(free_specs.size()));
  for (Eigen::Index k = 0; k < u_all.size(); ++k)
    u_all[k] =
        ToInternal(free_specs[static_cast<size_t>(k)], free_specs[static_cast<size_t>(k)].start);
  OutputErrorProblem full(start, sensors, free_specs, reference, run, ia, rate, measured, fit_begin,
                          fit_end, scale, options.threads);
  say("Jacobian at the start (" + std::to_string(all_free.size()) + " parameters)");
  Mat J0;
  full.Jacobian(u_all, &J0);
  const FlatResult flat = FindFlat(J0, free_specs, options.condition_limit);
  out.parameters.resize(free_specs.size());
  for (size_t k = 0; k < free_specs.size(); ++k) {
    out.parameters[k].spec = free_specs[k];
    out.parameters[k].value = free_specs[k].start;
  }
  for (const auto& [k, why] : flat.held) out.parameters[static_cast<size_t>(k)].note = why;
  if (flat.keep.empty())
    throw InputError({sources.run, 0, "acc"}, "the drive identifies none of the free parameters (" +
                                                  out.parameters[0].note +
                                                  "): too smooth or too short");

  std::vector<ParameterSpec> specs;
  for (int k : flat.keep) specs.push_back(free_specs[static_cast<size_t>(k)]);
  OutputErrorProblem problem(start, sensors, specs, reference, run, ia, rate, measured, fit_begin,
                             fit_end, scale, options.threads);
  const Eigen::Index p = static_cast<Eigen::Index>(specs.size());
  Vec u(p), ulo(p), uhi(p), us(p);
  for (Eigen::Index k = 0; k < p; ++k) {
    const ParameterSpec& s = specs[static_cast<size_t>(k)];
    u[k] = ToInternal(s, s.start);
    ulo[k] = ToInternal(s, s.lower);
    uhi[k] = ToInternal(s, s.upper);
    us[k] = InternalScale(s);
  }
  Vec r;
  double cost = problem.Residuals(u, &r);
  const double N = static_cast<double>(r.size());
  out.residuals = static_cast<long>(r.size());
  out.cost_before = cost / N;
  const Mat before = problem.Readings(problem.Raw(u), u);

  // 3. Levenberg-Marquardt with bounds (header).
  double lambda = 1e-3;
  out.termination = "iteration limit";
  Mat Jm;
  for (int it = 1; it <= options.max_iterations; ++it) {
    problem.Jacobian(u, &Jm);
    const Mat A = Jm.transpose() * Jm;
    const Vec g = Jm.transpose() * r;
    std::vector<Eigen::Index> act;
    for (Eigen::Index k = 0; k < p; ++k) {
      const bool at_lo = u[k] <= ulo[k] + 1e-12 * us[k] && g[k] > 0;
      const bool at_hi = u[k] >= uhi[k] - 1e-12 * us[k] && g[k] < 0;
      if (!at_lo && !at_hi) act.push_back(k);
    }
    out.iterations = it;
    if (act.empty()) {
      out.termination = "every parameter at a bound";
      break;
    }
    const Eigen::Index q = static_cast<Eigen::Index>(act.size());
    Mat Af(q, q);
    Vec gf(q);
    for (Eigen::Index i = 0; i < q; ++i) {
      gf[i] = g[act[i]];
      for (Eigen::Index j = 0; j < q; ++j) Af(i, j) = A(act[i], act[j]);
    }
    const double dmax = Af.diagonal().maxCoeff();
    bool accepted = false;
    double new_cost = cost, max_step = 0;
    Vec u_new, r_new;
    while (lambda <= 1e10) {
      Mat H = Af;
      for (Eigen::Index i = 0; i < q; ++i) H(i, i) += lambda * std::max(Af(i, i), 1e-12 * dmax);
      const Vec step = H.ldlt().solve(-gf);
      u_new = u;
      max_step = 0;
      for (Eigen::Index i = 0; i < q; ++i) {
        const Eigen::Index k = act[i];
        u_new[k] = std::clamp(u[k] + step[i], ulo[k], uhi[k]);
        max_step = std::max(max_step, std::abs(u_new[k] - u[k]) / us[k]);
      }
      try {
        new_cost = problem.Residuals(u_new, &r_new);
      } catch (const InputError&) {
        new_cost = std::numeric_limits<double>::infinity();
      }
      if (new_cost < cost) {
        accepted = true;
        lambda = std::max(lambda * 0.3, 1e-9);
        break;
      }
      lambda *= 10;
    }
    if (!accepted) {
      out.termination = "converged (no decrease at any damping)";
      break;
    }
    const double gain = (cost - new_cost) / cost;
    u = u_new;
    r = r_new;
    cost = new_cost;
    say("iteration " + std::to_string(it) + ": cost " + Num(cost / N) + ", largest step " +
        Num(max_step, 2) + " of a parameter's scale");
    // The simulated cost is not smooth below ~1e-5 (kVehicleStep's note):
    // smaller gains and steps are noise.
    if (gain < 1e-5 || max_step < 1e-3) {
      out.termination = "converged";
      break;
    }
  }
  out.cost_after = cost / N;

  // 4. Uncertainty at the optimum.
  problem.Jacobian(u, &Jm);
  const Eigen::Index nfit = fit_end - fit_begin;
  out.tau = AutocorrelationTime(r, nfit, m);
  const double s2 = r.squaredNorm() / std::max(1.0, N - static_cast<double>(p));
  const Mat A = Jm.transpose() * Jm;
  Eigen::SelfAdjointEigenSolver<Mat> eig(A);
  const Vec ev = eig.eigenvalues();
  Vec inv(p);
  for (Eigen::Index k = 0; k < p; ++k) inv[k] = ev[k] > ev[p - 1] * 1e-14 ? 1.0 / ev[k] : 0.0;
  const Mat cov =
      out.tau * s2 * eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  out.correlation.resize(p, p);
  for (Eigen::Index i = 0; i < p; ++i)
    for (Eigen::Index j = 0; j < p; ++j) {
      const double d = std::sqrt(cov(i, i) * cov(j, j));
      out.correlation(i, j) = d > 0 ? cov(i, j) / d : (i == j ? 1.0 : 0.0);
    }
  const Vec values = problem.Values(u);
  for (Eigen::Index k = 0; k < p; ++k) {
    const int idx = flat.keep[static_cast<size_t>(k)];
    ParameterResult& pr = out.parameters[static_cast<size_t>(idx)];
    pr.identified = true;
    pr.value = values[k];
    const double su = std::sqrt(std::max(cov(k, k), 0.0));
    // d L = d(L^2) / (2 L); at L = 0, the bound's half width sqrt(sigma).
    pr.sigma = Squared(pr.spec) ? (values[k] > 0 ? su / (2 * values[k]) : std::sqrt(su)) : su;
    out.identified.push_back(idx);
  }
  Vec final_values(static_cast<Eigen::Index>(free_specs.size()));
  for (size_t k = 0; k < free_specs.size(); ++k)
    final_values[static_cast<Eigen::Index>(k)] = out.parameters[k].value;
  out.vehicle = ApplyParameters(start, free_specs, final_values);
  out.vehicle.name = start.name + " calibrated";
  out.sensors = Corrections(sensors, free_specs, final_values);
  // The offset is reported as such, not as a parameter of the vehicle.
  out.x_offset_m = out.parameters.back().value;
  out.x_offset_sigma_m = out.parameters.back().sigma;
  out.x_offset_xcorr_m = offset;
  out.parameters.pop_back();
  out.identified.erase(std::remove(out.identified.begin(), out.identified.end(),
                                   static_cast<int>(out.parameters.size())),
                       out.identified.end());
  if (static_cast<Eigen::Index>(out.identified.size()) < out.correlation.rows())
    out.correlation.conservativeResize(out.correlation.rows() - 1, out.correlation.cols() - 1);
  const Mat after = problem.Readings(problem.Raw(u), u);
  out.simulations = static_cast<int>(1 + full.simulations() + problem.simulations());
  for (Eigen::Index c = 0; c < m; ++c) {
    ChannelFit f;
    f.column = sensors.sensors[static_cast<size_t>(c)].column;
    f.scale = scale[c];
    const Vec y = measured.col(c).segment(fit_begin, nfit);
    const Vec b = before.col(c).segment(fit_begin, nfit), a = after.col(c).segment(fit_begin, nfit);
    f.rms_before = std::sqrt((b - y).squaredNorm() / nfit);
    f.rms_after = std::sqrt((a - y).squaredNorm() / nfit);
    f.r_before = Pearson(b, y);
    f.r_after = Pearson(a, y);
    out.channels.push_back(f);
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {

std::string ValueText(const ParameterSpec& s, double v) {
  return s.kind == ParameterKind::kDelay ? Num(v * 1e3, 4) + " ms" : Num(v, 5);
}
std::string SigmaText(const ParameterSpec& s, double v) {
  return s.kind == ParameterKind::kDelay ? Num(v * 1e3, 2) + " ms" : Num(v, 2);
}

std::vector<std::string> FigureLines(const CalibrationSummary& s) {
  std::vector<std::string> l;
  for (const auto& p : s.parameters)
    l.push_back(
        p.spec.name + " " + ValueText(p.spec, p.value) +
        (p.identified ? " +- " + SigmaText(p.spec, p.sigma) : " (held at start: not identified)") +
        " " + (p.spec.kind == ParameterKind::kDelay ? "" : p.spec.unit));
  return l;
}

}  // namespace

std::string CalibratedVehicleToml(const CalibrationSummary& s,
                                  const std::vector<std::string>& header, bool with_time) {
  std::ostringstream o;
  for (const auto& h : header) o << "# " << h << "\n";
  o << "# " << s.BriefReport(with_time)
    << "\n# identified (factors of the start vehicle; +- one standard "
       "error):\n";
  for (const auto& l : FigureLines(s)) o << "#   " << l << "\n";
  bool sensor_params = false;
  for (const auto& p : s.parameters) sensor_params |= !p.spec.vehicle();
  if (sensor_params)
    o << "# the sensor delays, gains and biases are not part of a vehicle file: see the report\n";
  o << "\n" << vehicle::VehicleToToml(s.vehicle);
  return o.str();
}

std::string CalibrationReportMarkdown(const CalibrationSummary& s,
                                      const std::vector<std::string>& header, bool with_time) {
  std::ostringstream o;
  o << "# Calibration\n\n";
  for (const auto& h : header) o << "- " << h << "\n";
  o << "- x offset " << Num(s.x_offset_m) << " +- " << Num(s.x_offset_sigma_m, 2)
    << " m (reference x = run x + offset; cross-correlation " << Num(s.x_offset_xcorr_m)
    << " m at mean r " << Num(s.offset_correlation, 3)
    << " with the start vehicle, then fitted with the parameters)\n";
  o << "- fitted " << Num(s.fitted_length_m) << " m, " << Num(s.fitted_duration_s) << " s at "
    << Num(s.speed_min_m_per_s) << "-" << Num(s.speed_max_m_per_s) << " m/s, " << s.residuals
    << " residuals (" << s.channels.size() << " channels, each over its standard deviation)\n";
  o << "- output error, Levenberg-Marquardt with bounds: mean squared scaled residual "
    << Num(s.cost_before) << " -> " << Num(s.cost_after) << " in " << s.iterations
    << " iterations (" << s.termination << "), " << s.simulations << " simulations"
    << (with_time ? ", " + Num(s.time_s, 3) + " s" : std::string()) << "\n";
  o << "- standard errors from tau s^2 (J^T J)^-1 at the optimum, tau = " << Num(s.tau, 3)
    << " (the residuals' autocorrelation time, samples)\n\n";
  o << "## Identified\n\n| parameter | start | identified | +- sigma | unit | bounds |\n"
       "|---|---|---|---|---|---|\n";
  for (int i : s.identified) {
    const auto& p = s.parameters[static_cast<size_t>(i)];
    o << "| " << p.spec.name << " | " << ValueText(p.spec, p.spec.start) << " | "
      << ValueText(p.spec, p.value) << " | " << SigmaText(p.spec, p.sigma) << " | "
      << (p.spec.kind == ParameterKind::kDelay ? "" : p.spec.unit) << " | ["
      << ValueText(p.spec, p.spec.lower) << ", " << ValueText(p.spec, p.spec.upper) << "] |\n";
  }
  o << "\n## Not identified (held at the start value)\n\n";
  bool any = false;
  for (const auto& p : s.parameters)
    if (!p.identified) {
      if (!any) o << "| parameter | start | why |\n|---|---|---|\n";
      any = true;
      o << "| " << p.spec.name << " | " << ValueText(p.spec, p.spec.start) << " | " << p.note
        << " |\n";
    }
  if (!any) o << "None: every free parameter was identified.\n";
  o << "\n## Correlations of the identified parameters\n\n|  |";
  for (int i : s.identified) o << " " << s.parameters[static_cast<size_t>(i)].spec.name << " |";
  o << "\n|---|";
  for (size_t i = 0; i < s.identified.size(); ++i) o << "---|";
  o << "\n";
  for (size_t i = 0; i < s.identified.size(); ++i) {
    o << "| " << s.parameters[static_cast<size_t>(s.identified[i])].spec.name << " |";
    for (size_t j = 0; j < s.identified.size(); ++j)
      o << " "
        << FormatNumber(s.correlation(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)),
                        2)
        << " |";
    o << "\n";
  }
  o << "\n## Fit per channel (simulated - measured over the fitted rows)\n\n"
       "| channel | s_c | RMS before | RMS after | r before | r after |\n"
       "|---|---|---|---|---|---|\n";
  for (const auto& c : s.channels)
    o << "| " << c.column << " | " << Num(c.scale) << " | " << Num(c.rms_before) << " | "
      << Num(c.rms_after) << " | " << Num(c.r_before, 4) << " | " << Num(c.r_after, 4) << " |\n";
  o << "\n## Sensors\n\n| sensor | delay | gain | bias |\n|---|---|---|---|\n";
  for (const auto& c : s.sensors)
    o << "| " << c.column << " | " << Num(c.delay_s * 1e3) << " ms | " << Num(c.gain, 5) << " | "
      << Num(c.bias) << " |\n";
  return o.str();
}

}  // namespace roadprof::calibrate
