#include "roadprof/vehicle/simulate.h"

#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>
#include <cmath>
#include <sstream>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/rng.h"
#include "roadprof/io/csv.h"
#include "roadprof/signal/filter.h"
#include "roadprof/vehicle/tyre_contact.h"

namespace roadprof::vehicle {
namespace {

namespace odeint = boost::numeric::odeint;
using Stepper = odeint::runge_kutta4<State>;

// The road under the four wheels at time t: front axle at drive->PositionAt(t)
// (x0 + v t at constant speed), rear at that minus the wheelbase (a distance
// lag), both moving at drive->SpeedAt(t). Bounds are checked before the loop.
struct RoadUnderWheels {
  const double* left;
  const double* right;
  Eigen::Index n;
  double x0, inv_dx;
  const DriveKinematics* drive;
  double wheelbase;

  void Track(const double* z, double x, double v, double& h, double& rate) const {
    const double u = (x - x0) * inv_dx;
    Eigen::Index i = static_cast<Eigen::Index>(u);
    if (i < 0) i = 0;
    if (i > n - 2) i = n - 2;
    const double f = u - static_cast<double>(i);
    const double dz = z[i + 1] - z[i];
    h = z[i] + f * dz;
    rate = dz * inv_dx * v;
  }
  RoadInput At(double t) const {
    RoadInput r;
    double xf, v;
    drive->At(t, xf, v);
    const double xr = xf - wheelbase;
    Track(left, xf, v, r.z_m[0], r.rate_m_per_s[0]);
    Track(right, xf, v, r.z_m[1], r.rate_m_per_s[1]);
    Track(left, xr, v, r.z_m[2], r.rate_m_per_s[2]);
    Track(right, xr, v, r.z_m[3], r.rate_m_per_s[3]);
    return r;
  }
};

struct RoadSystem {
  const RideModel* model;
  const RoadUnderWheels* road;
  void operator()(const State& s, State& ds, double t) const {
    model->Derivative(s, road->At(t), ds);
  }
};

struct FlatSystem {
  const RideModel* model;
  void operator()(const State& s, State& ds, double) const {
    model->Derivative(s, RoadInput{}, ds);
  }
};

// One internal step of the road simulation: classical RK4 from (t, x, f =
// f(t, x)) to t + dt, restarted at every instant where a force law changes
// piece (RideModel::Branches: tyre lift-off and landing, stop contacts,
// damper and spring curve knees). Without that, a step across a kink or a
// jump loses RK4's order (the error of one crossing is O(h^2) or O(h)), and
// on rough roads with lift-off the answer depended on the step. The instant
// is found by bisection on the cubic Hermite interpolant of the tentative
// step (no extra right-hand sides), then the step is taken to just past it.
// On return x and f are at t + dt.
class EventLocatingStepper {
 public:
  EventLocatingStepper(const RideModel& model, const RoadUnderWheels& road)
      : model_(model), road_(road), system_{&model, &road} {}

  void Step(State& x, State& f, double t, double dt) {
    const double t_end = t + dt;
    double tc = t;
    std::uint64_t b0 = model_.Branches(x, road_.At(tc));
    for (int n = 0;; ++n) {
      const double rem = t_end - tc;
      stepper_.do_step(system_, x, f, tc, x1_, rem);
      const RoadInput r1 = road_.At(t_end);
      const std::uint64_t b1 = model_.Branches(x1_, r1);
      if (b1 == b0 || n == kMaxEventsPerStep) {
        x = x1_;
        model_.Derivative(x, r1, f);
        return;
      }
      model_.Derivative(x1_, r1, f1_);
      double lo = 0, hi = rem;
      while (hi - lo > kLocateTolerance * dt) {
        const double mid = 0.5 * (lo + hi);
        Hermite(x, f, x1_, f1_, rem, mid, xm_);
        (model_.Branches(xm_, road_.At(tc + mid)) == b0 ? lo : hi) = mid;
      }
      if (hi >= rem) hi = rem;
      stepper_.do_step(system_, x, f, tc, x1_, hi);
      tc = hi >= rem ? t_end : tc + hi;
      x = x1_;
      const RoadInput r = road_.At(tc);
      model_.Derivative(x, r, f);
      ++events_;
      if (tc >= t_end) return;
      b0 = model_.Branches(x, r);
    }
  }
  long events() const { return events_; }

 private:
  static constexpr int kMaxEventsPerStep = 32;      // a bound, against chattering
  static constexpr double kLocateTolerance = 1e-4;  // of the step

  // Cubic Hermite interpolant of the step (x0, f0) -> (x1, f1) of length h at s.
  static void Hermite(const State& x0, const State& f0, const State& x1, const State& f1, double h,
                      double s, State& out) {
    const double u = s / h, u2 = u * u, u3 = u2 * u;
    const double h00 = 2 * u3 - 3 * u2 + 1, h10 = (u3 - 2 * u2 + u) * h;
    const double h01 = -2 * u3 + 3 * u2, h11 = (u3 - u2) * h;
    for (int i = 0; i < kNumState; ++i)
      out[i] = h00 * x0[i] + h10 * f0[i] + h01 * x1[i] + h11 * f1[i];
  }

  const RideModel& model_;
  const RoadUnderWheels& road_;
  RoadSystem system_;
  Stepper stepper_;
  State x1_{}, f1_{}, xm_{};
  long events_ = 0;
};

// Internal steps per half averaging window (the window is two internal
// sample periods of the filter, 1 / (2 rate)): the smallest p with
// 1 / (4 rate p) <= max_step_s.
int StepsPerHalfWindow(const SimulationOptions& o) {
  return std::max(1, static_cast<int>(std::ceil(1.0 / (4.0 * o.rate_hz * o.max_step_s) - 1e-9)));
}

}  // namespace

void SimulationOptions::Validate() const {
  RequireIn(speed_m_per_s, kSpeedRange, "speed");
  RequireIn(rate_hz, kSampleRateRange, "rate");
  RequireIn(max_step_s, kMaxStepRange, "max_step");
  RequireIn(noise_rms_m_per_s2, kNoiseRmsRange, "noise_rms");
  RequireIn(noise_rms_rad_per_s2, kAngularNoiseRmsRange, "noise_rms_angular");
  if (start_m) RequireIn(*start_m, kPositionRange, "start");
  if (speed_profile) speed_profile->Validate();
  RequireIn(duration_s, kDurationRange, "duration");
  Require(anti_alias_order >= 1 && anti_alias_order <= 16, "anti_alias_order",
          "must be in [1, 16], got " + std::to_string(anti_alias_order));
  Require(anti_alias_cutoff_fraction > 0 && anti_alias_cutoff_fraction < 1,
          "anti_alias_cutoff_fraction",
          "must be in (0, 1), got " + FormatNumber(anti_alias_cutoff_fraction));
  const double k = 4 * std::ceil(1.0 / (4.0 * rate_hz * max_step_s) - 1e-9);
  Require(k <= 1e4, "max_step", "gives more than 10^4 internal steps per output sample");
}

double Run::rate_hz() const {
  if (t_s.size() < 2) return 0;
  return static_cast<double>(t_s.size() - 1) / (t_s[t_s.size() - 1] - t_s[0]);
}

namespace {

void CheckRoad(const road::RoadProfile& road) {
  Require(road.size() >= 2 && road.right_m.size() == road.size(), "x_m",
          "the road needs at least two samples and equal left and right tracks");
  Require(road.spacing_m > 0 && std::isfinite(road.spacing_m), "x_m", "road spacing must be > 0");
  Require(road.left_m.allFinite() && road.right_m.allFinite(), "left_m",
          "road heights must be finite");
  Require(road.left_m.cwiseAbs().maxCoeff() <= kMaxRoadHeight_m &&
              road.right_m.cwiseAbs().maxCoeff() <= kMaxRoadHeight_m,
          "left_m", "road heights must be within +-" + FormatNumber(kMaxRoadHeight_m) + " m");
}

// What the run covers: the front axle's motion, the output samples and the
// internal step.
struct DrivePlan {
  DriveKinematics drive;
  double front_x0 = 0;
  Eigen::Index n_out = 0;
  int p = 1;  // internal steps per half averaging window
  int k = 4;  // internal steps per output sample
  double h = 0;
};

std::string SpeedText(const SimulationOptions& o) {
  return o.speed_profile ? "the speed profile's " + FormatNumber(o.speed_profile->min_speed()) +
                               "-" + FormatNumber(o.speed_profile->max_speed()) + " m/s"
                         : FormatNumber(o.speed_m_per_s) + " m/s";
}

// Sizes the run before anything is allocated (a tiny speed or a
// huge road would ask for petabytes; counted in double, nothing overflows),
// then checks that the road and the speed profile cover it.
DrivePlan PlanDrive(const VehicleParams& params, const road::RoadProfile& road,
                    const SimulationOptions& options) {
  const double wb = params.wheelbase_m;
  const double front_x0 = options.start_m ? *options.start_m : road.x0_m + wb;
  const double tol = 1e-9 * std::max(1.0, std::abs(road.end_m()));
  const SpeedProfile* profile = options.speed_profile ? &*options.speed_profile : nullptr;
  if (profile && profile->x_m[0] > front_x0 + tol)
    throw InputError({"", 0, "speed_profile"},
                     "the speed profile starts at x = " + FormatNumber(profile->x_m[0]) +
                         " m, after the drive's start (front axle at " + FormatNumber(front_x0) +
                         " m)");
  DrivePlan plan{profile ? DriveKinematics(front_x0, *profile)
                         : DriveKinematics(front_x0, options.speed_m_per_s)};
  plan.front_x0 = front_x0;
  plan.p = StepsPerHalfWindow(options);
  plan.k = 4 * plan.p;
  plan.h = 1.0 / (options.rate_hz * plan.k);
  const double t_run = options.duration_s > 0     ? options.duration_s
                       : road.end_m() <= front_x0 ? -1.0
                                                  : plan.drive.TimeAt(road.end_m());
  const double samples = t_run > 0 ? std::floor(t_run * options.rate_hz + 1e-9) + 1 : 0;
  const double steps = samples * plan.k;
  if (samples > kMaxOutputSamples || steps > kMaxInternalSteps)
    throw InputError({"", 0, "samples"},
                     "the run would have " + FormatNumber(samples) + " output samples (" +
                         FormatNumber(t_run) + " s at " + FormatNumber(options.rate_hz) +
                         " Hz) and " + FormatNumber(steps) + " internal steps; the limits are " +
                         FormatNumber(kMaxOutputSamples) + " and " +
                         FormatNumber(kMaxInternalSteps) +
                         " (check --speed, --rate, --duration, --max-step and the road's length)");
  plan.n_out = static_cast<Eigen::Index>(samples);
  const double t_last = std::max(static_cast<double>(plan.n_out - 1) / options.rate_hz, 0.0);
  const double need_lo = front_x0 - wb, need_hi = plan.drive.PositionAt(t_last);
  if (plan.n_out < 2 && options.duration_s > 0)
    throw InputError({"", 0, "duration_s"}, "gives " + FormatNumber(samples) + " sample(s) at " +
                                                FormatNumber(options.rate_hz) +
                                                " Hz; a run needs at least 2 (a duration "
                                                "of at least 1/rate = " +
                                                FormatNumber(1 / options.rate_hz) + " s)");
  if (plan.n_out < 2 || need_lo < road.x0_m - tol || need_hi > road.end_m() + tol)
    throw InputError({"", 0, "x_m"}, "road too short for the run: it needs x from " +
                                         FormatNumber(need_lo) + " m (rear axle at the start) to " +
                                         FormatNumber(need_hi) + " m (front axle at the end, " +
                                         FormatNumber(t_last) + " s at " + SpeedText(options) +
                                         "), but covers [" + FormatNumber(road.x0_m) + ", " +
                                         FormatNumber(road.end_m()) + "] m");
  if (profile && profile->x_m[profile->x_m.size() - 1] < need_hi - tol)
    throw InputError(
        {"", 0, "speed_profile"},
        "the speed profile ends at x = " + FormatNumber(profile->x_m[profile->x_m.size() - 1]) +
            " m, before the drive's end (front axle at " + FormatNumber(need_hi) + " m)");
  return plan;
}

// The integration loop: RK4 with located events on the road the tyres see
// (`wheels`); at every output instant the time, position, speed, true road
// (`truth`, the same object without a contact filter) and diagnostics go
// into `run`, and the window
// means of the accelerations into the filter's padded buffer `raw`. All
// storage is allocated by the caller: the loop allocates nothing.
long Integrate(const RideModel& model, const RoadUnderWheels& wheels, const RoadUnderWheels& truth,
               const DrivePlan& plan, double rate_hz, Eigen::Index pad, signal::FilterRows& raw,
               Run& run) {
  const int p = plan.p, k = plan.k;
  const double h = plan.h, window_s = 2 * p * h;
  const Eigen::Index n_out = plan.n_out, n_int = (n_out - 1) * k + 1;
  State x = model.Equilibrium(wheels.At(0.0));
  State dxdt;
  model.Derivative(x, wheels.At(0.0), dxdt);
  State v_edge{}, mean_acc{};  // velocities at the last window edge; a window's mean
  EventLocatingStepper stepper(model, wheels);
  auto store = [&](Eigen::Index m, const State& ds) {
    const Accelerations a = model.Outputs(ds);
    double* row = raw.row(pad + m).data();
    for (int c = 0; c < 7; ++c) row[c] = a[c];
  };
  for (Eigen::Index i = 0; i < n_int; ++i) {
    const double t = static_cast<double>(i) * h;
    if (i % p == 0 && (i / p) % 2 == 1) {
      // A window edge: the window that ends here is centred p steps back.
      if (i > p) {
        for (int c = 0; c < kNumDof; ++c)
          mean_acc[kNumDof + c] = (x[kNumDof + c] - v_edge[kNumDof + c]) / window_s;
        store((i / p - 1) / 2, mean_acc);
      }
      v_edge = x;
    }
    if (i % k == 0) {
      const Eigen::Index j = i / k;
      const RoadInput r = wheels.At(t);
      const RoadInput true_road = &truth == &wheels ? r : truth.At(t);
      run.t_s[j] = static_cast<double>(j) / rate_hz;
      plan.drive.At(run.t_s[j], run.x_m[j], run.speed_m_per_s[j]);
      const auto tf = model.TyreForces(x, r);
      const auto d = model.Deflections(x);
      for (int c = 0; c < 4; ++c) {
        run.road(j, c) = true_road.z_m[c];
        run.tyre_force_N(j, c) = tf[c];
        run.deflection_m(j, c) = d[c];
      }
      run.body_rate_rad_per_s(j, 0) = x[kNumDof + kBodyPitch];
      run.body_rate_rad_per_s(j, 1) = x[kNumDof + kBodyRoll];
      // The first and the last window reach outside the run: the
      // instantaneous accelerations stand in for their means.
      if (j == 0 || j == n_out - 1) store(2 * j, dxdt);
    }
    if (i + 1 < n_int) stepper.Step(x, dxdt, t, h);
  }
  return stepper.events();
}

// The window mean has the response sinc(f T) (T the window); a three-tap
// correction flattens it in the band (|error| < 3e-4 below 0.15 / T, i.e.
// 30 Hz at 200 Hz output), then the zero-phase Butterworth and every
// second sample.
void FilterAndDecimate(const signal::SosFilter& aa, Eigen::Index pad, Eigen::Index n_win,
                       signal::FilterRows& raw, Run& run) {
  {
    Eigen::Matrix<double, 1, 7> prev = raw.row(pad), cur;
    for (Eigen::Index m = 1; m + 1 < n_win; ++m) {
      cur = raw.row(pad + m);
      raw.row(pad + m) = (13.0 / 12.0) * cur - (1.0 / 24.0) * (prev + raw.row(pad + m + 1));
      prev = cur;
    }
  }
  signal::FiltFiltPaddedRows(aa, raw, pad, n_win);
  const Eigen::Index n_out = run.t_s.size();
  run.acc.resize(n_out, 7);
  for (Eigen::Index j = 0; j < n_out; ++j) run.acc.row(j) = raw.row(pad + 2 * j);
}

void AddSensorNoise(const SimulationOptions& options, Mat& acc) {
  if (!(options.noise_rms_m_per_s2 > 0 || options.noise_rms_rad_per_s2 > 0)) return;
  const double angular =
      options.noise_rms_rad_per_s2 < 0 ? options.noise_rms_m_per_s2 : options.noise_rms_rad_per_s2;
  for (int c = 0; c < 7; ++c) {
    Rng rng(Rng::Derive(options.seed, static_cast<std::uint64_t>(c)));
    const double sigma = c < 5 ? options.noise_rms_m_per_s2 : angular;
    for (Eigen::Index i = 0; i < acc.rows(); ++i) acc(i, c) += sigma * rng.Normal();
  }
}

}  // namespace

Run Simulate(const VehicleParams& params, const road::RoadProfile& road,
             const SimulationOptions& options) {
  options.Validate();
  const RideModel model(params);
  CheckRoad(road);
  // The road the tyres see: the road itself (point contact) or its moving
  // average over the contact length (tyre_contact.h).
  road::RoadProfile enveloped;
  if (params.tyre.contact_length_m > 0)
    enveloped = ContactFiltered(road, params.tyre.contact_length_m);
  const road::RoadProfile& seen = params.tyre.contact_length_m > 0 ? enveloped : road;
  const DrivePlan plan = PlanDrive(params, seen, options);
  auto under_wheels = [&](const road::RoadProfile& r) {
    return RoadUnderWheels{r.left_m.data(),   r.right_m.data(), r.size(),          r.x0_m,
                           1.0 / r.spacing_m, &plan.drive,      params.wheelbase_m};
  };
  const RoadUnderWheels wheels = under_wheels(seen);
  const RoadUnderWheels truth = under_wheels(road);
  const Eigen::Index n_out = plan.n_out;
  // Window averages at twice the output rate, i.e. every 2p internal steps.
  const Eigen::Index n_win = 2 * (n_out - 1) + 1;
  const signal::SosFilter aa = signal::ButterworthLowPass(
      options.anti_alias_order, options.anti_alias_cutoff_fraction * 0.5 / 2.0, 1.0);
  const Eigen::Index pad = signal::FiltFiltPadding(aa, n_win);
  signal::FilterRows raw(n_win + 2 * pad, 7);
  Run run;
  run.internal_steps_per_sample = plan.k;
  run.t_s.resize(n_out);
  run.x_m.resize(n_out);
  run.speed_m_per_s.resize(n_out);
  run.road.resize(n_out, 4);
  run.tyre_force_N.resize(n_out, 4);
  run.deflection_m.resize(n_out, 4);
  run.body_rate_rad_per_s.resize(n_out, 2);
  run.located_events = Integrate(model, wheels, &seen == &road ? wheels : truth, plan,
                                 options.rate_hz, pad, raw, run);
  FilterAndDecimate(aa, pad, n_win, raw, run);
  // Never write a non-finite number: say what caused it.
  if (!run.acc.allFinite())
    throw InputError({"", 0, "vehicle"},
                     "the simulation of vehicle '" + params.name +
                         "' gave non-finite accelerations: its parameters make the model "
                         "unstable at the internal step " +
                         FormatNumber(plan.h) + " s (try a smaller --max-step) or are implausible");
  AddSensorNoise(options, run.acc);
  return run;
}

FreeResponse SimulateFree(const VehicleParams& params, const State& offset, double step_s,
                          int steps, int record_every) {
  Require(step_s > 0, "step_s", "must be > 0");
  Require(steps >= 0, "steps", "must be >= 0");
  Require(record_every >= 1, "record_every", "must be >= 1");
  const RideModel model(params);
  const RoadInput flat{};
  State x = model.Equilibrium(flat);
  for (int i = 0; i < kNumState; ++i) x[i] += offset[i];
  const int m = steps / record_every + 1;
  FreeResponse fr;
  fr.t_s.resize(m);
  fr.state.resize(m, kNumState);
  fr.acc.resize(m, 7);
  fr.energy_J.resize(m);
  fr.tyre_force_N.resize(m, 4);
  const FlatSystem system{&model};
  Stepper stepper;
  State dxdt;
  for (int i = 0; i <= steps; ++i) {
    model.Derivative(x, flat, dxdt);
    if (i % record_every == 0) {
      const int j = i / record_every;
      fr.t_s[j] = i * step_s;
      for (int c = 0; c < kNumState; ++c) fr.state(j, c) = x[c];
      const Accelerations a = model.Outputs(dxdt);
      for (int c = 0; c < 7; ++c) fr.acc(j, c) = a[c];
      fr.energy_J[j] = model.Energy(x, flat);
      const auto tf = model.TyreForces(x, flat);
      for (int c = 0; c < 4; ++c) fr.tyre_force_N(j, c) = tf[c];
    }
    if (i < steps) stepper.do_step(system, x, dxdt, i * step_s, step_s);
  }
  return fr;
}

io::CsvTable RunTable(const Run& run, const std::vector<std::string>& comments) {
  const Eigen::Index n = run.t_s.size();
  const bool with_road = run.road.cols() == 4;
  const bool with_x = run.x_m.size() == n;
  const bool with_speed = run.speed_m_per_s.size() == n;
  io::CsvTable t;
  t.comments = comments;
  std::vector<std::string>& names = t.names;
  names.emplace_back(kTimeColumn);
  if (with_x) names.emplace_back(kDistanceColumn);
  if (with_speed) names.emplace_back(kSpeedColumn);
  const bool with_track = run.lat_deg.size() == n && run.lon_deg.size() == n;
  if (with_track) {
    names.emplace_back(kLatitudeColumn);
    names.emplace_back(kLongitudeColumn);
  }
  for (auto c : kAccChannels) names.emplace_back(c);
  if (with_road)
    for (auto c : kRoadChannels) names.emplace_back(c);
  Mat& m = t.data;
  m.resize(n, static_cast<Eigen::Index>(names.size()));
  Eigen::Index col = 0;
  m.col(col++) = run.t_s;
  if (with_x) m.col(col++) = run.x_m;
  if (with_speed) m.col(col++) = run.speed_m_per_s;
  if (with_track) {
    m.col(col++) = run.lat_deg;
    m.col(col++) = run.lon_deg;
  }
  m.middleCols(col, 7) = run.acc;
  col += 7;
  if (with_road) m.middleCols(col, 4) = run.road;
  return t;
}

void WriteRunCsv(const std::string& path, const Run& run,
                 const std::vector<std::string>& comments) {
  const io::CsvTable t = RunTable(run);
  io::WriteCsv(path, t.names, t.data, comments);
}

Run RunFromCsvTable(const io::CsvTable& t, bool accelerations) {
  const std::string& path = t.source;
  Run run;
  run.t_s = t.Column(kTimeColumn);
  if (t.rows() < 2)
    throw InputError({path, t.header_line, std::string(kTimeColumn)},
                     "needs at least two rows (samples) to know the sample rate");
  io::RequireUniformSpacing(t, kTimeColumn);
  if (t.Has(kDistanceColumn)) run.x_m = t.Column(kDistanceColumn);
  if (t.Has(kSpeedColumn)) {
    run.speed_m_per_s = t.Column(kSpeedColumn);
    for (int i = 0; i < t.rows(); ++i)
      if (!(run.speed_m_per_s[i] > 0))  // the parser has refused non-finite cells
        throw InputError({path, t.LineOf(i), std::string(kSpeedColumn)},
                         "must be > 0 m/s, got " + FormatNumber(run.speed_m_per_s[i]));
  }
  // x_m must be the distance the speed gives (bounds every distance grid later).
  if (run.x_m.size() == run.t_s.size())
    RequireDistanceFollowsSpeed(run.t_s, run.x_m, run.speed_m_per_s, path, t.line_of_row);
  run.acc.resize(t.rows(), accelerations ? 7 : 0);
  for (int c = 0; c < run.acc.cols(); ++c) run.acc.col(c) = t.Column(kAccChannels[c]);
  int road_cols = 0;
  for (auto c : kRoadChannels) road_cols += t.Has(c) ? 1 : 0;
  if (road_cols > 0) {
    run.road.resize(t.rows(), 4);
    for (int c = 0; c < 4; ++c)
      run.road.col(c) = t.Column(kRoadChannels[c]);  // names a missing one
  } else {
    run.road.resize(t.rows(), 0);
  }
  ReadRunTrack(t, &run);
  return run;
}

void ReadRunTrack(const io::CsvTable& t, Run* run) {
  if (!ReadTrack(t, &run->lat_deg, &run->lon_deg, &run->track)) return;
  const Eigen::Index n = run->t_s.size();
  if (run->x_m.size() == n || run->speed_m_per_s.size() == n) return;
  run->x_m = TrackDistance_m(run->lat_deg, run->lon_deg);
  run->track.x_from_track = true;
  // A track that never moves gives no distance (a speed or x_m is needed then).
  io::RequireIncreasing(run->x_m, t.source, kLatitudeColumn, t.line_of_row);
}

Run ReadRunCsv(const std::string& path) { return RunFromCsvTable(io::ReadCsv(path)); }

}  // namespace roadprof::vehicle
