#include "roadprof/field/field_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/field/survey.h"
#include "roadprof/io/json_file.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/vehicle/run_speed.h"

namespace roadprof::field {

nn::NarxOptions FieldNetwork() {
  nn::NarxOptions n;
  n.hidden = {8};
  n.input_delays = {-10, -5, 0, 5, 10};
  n.feedback_delays = {};
  n.epochs = 300;
  n.restarts = 1;
  n.seed = 1;
  return n;
}

void TargetBand::Validate() const {
  if (!(spacing_m >= 0.01 && spacing_m <= 1))
    throw InputError({"", 0, "spacing_m"}, "grid spacing must be in 0.01..1 m");
  if (!(band_min_cycle_per_m > 0 && band_max_cycle_per_m > band_min_cycle_per_m))
    throw InputError({"", 0, "band"}, "the target band needs 0 < min < max (cycle/m)");
  if (!(band_max_cycle_per_m <= 0.5 / spacing_m))
    throw InputError({"", 0, "band"}, "the target band's top exceeds the grid's Nyquist 1/(2 dx)");
}

double FieldModel::GainAt(double v) const {
  const auto& x = calibration_speeds_m_per_s;
  const auto& g = calibration_gains;
  if (g.empty()) return 1;
  if (v <= x.front()) return g.front();
  if (v >= x.back()) return g.back();
  size_t k = 1;
  while (x[k] < v) ++k;
  const double f = (v - x[k - 1]) / (x[k] - x[k - 1]);
  return (1 - f) * g[k - 1] + f * g[k];
}

std::vector<std::string> FeatureNames() {
  std::vector<std::string> n;
  for (const char* w : {"fl", "fr", "rl", "rr"}) n.push_back(std::string("zw_") + w);
  for (const char* w : {"fl", "fr", "rl", "rr"}) n.push_back(std::string("aw_") + w);
  for (const char* b : {"bounce", "pitch", "roll"}) n.push_back(std::string("zb_") + b);
  for (const char* b : {"bounce", "pitch", "roll"}) n.push_back(std::string("ab_") + b);
  n.emplace_back("speed");
  return n;
}

Mat Features(const Mat& acc, const Vec& speed, const TargetBand& b) {
  // Spatial accelerations a / v^2 (1/m, or rad/m^2 for pitch and roll).
  Mat spatial = acc.array().colwise() / speed.array().square();
  const Mat z =
      BandIntegrate(spatial, b.spacing_m, b.band_min_cycle_per_m, b.band_max_cycle_per_m, 2);
  const Mat c = BandIntegrate(acc, b.spacing_m, b.band_min_cycle_per_m, b.band_max_cycle_per_m, 0);
  Mat f(acc.rows(), 15);
  f.leftCols(4) = z.leftCols(4);
  f.middleCols(4, 4) = c.leftCols(4);
  f.middleCols(8, 3) = z.rightCols(3);
  f.middleCols(11, 3) = c.rightCols(3);
  f.col(14) = speed;
  return f;
}

std::vector<std::string> FeatureNames(const vehicle::SensorSet& set) {
  std::vector<std::string> n;
  for (const auto& s : set.sensors) {
    if (s.kind == vehicle::SensorKind::kGyro) {
      n.push_back("i_" + s.column);
      n.push_back("g_" + s.column);
    } else {
      n.push_back("z_" + s.column);
      n.push_back("a_" + s.column);
    }
  }
  n.emplace_back("speed");
  return n;
}

Mat SensorFeatures(const vehicle::SensorSet& set, const Mat& y, const Vec& speed,
                   const TargetBand& b) {
  const Eigen::Index m = static_cast<Eigen::Index>(set.sensors.size());
  // Per column: a / v^2 integrated twice, or a gyro's rate / v once.
  Mat spatial(y.rows(), m);
  for (Eigen::Index c = 0; c < m; ++c)
    spatial.col(c) = set.sensors[c].kind == vehicle::SensorKind::kGyro
                         ? Vec(y.col(c).array() / speed.array())
                         : Vec(y.col(c).array() / speed.array().square());
  const double lo = b.band_min_cycle_per_m, hi = b.band_max_cycle_per_m;
  const Mat band = BandIntegrate(y, b.spacing_m, lo, hi, 0);
  Mat f(y.rows(), 2 * m + 1);
  for (Eigen::Index c = 0; c < m; ++c) {
    const int power = set.sensors[c].kind == vehicle::SensorKind::kGyro ? 1 : 2;
    f.col(2 * c) = BandIntegrate(spatial.col(c), b.spacing_m, lo, hi, power).col(0);
    f.col(2 * c + 1) = band.col(c);
  }
  f.col(2 * m) = speed;
  return f;
}

namespace {

struct OnGrid {
  DistanceGrid grid;
  Mat features;
  Vec speed;      // on the grid
  Vec run_speed;  // at the run's rows
};

OnGrid ToGrid(const vehicle::Run& run, const TargetBand& band, const std::string& source,
              const std::optional<vehicle::SensorSet>& sensors) {
  if (run.x_m.size() != run.t_s.size())
    throw InputError({source, 0, std::string(kDistanceColumn)},
                     "the field model works in distance: the run needs x_m (and speed_m_per_s, or "
                     "speed from x_m)");
  OnGrid g;
  g.run_speed = vehicle::RunSpeed(run, source);
  const Vec& v = g.run_speed;
  g.grid = GridInside(run.x_m, band.spacing_m, source);
  if (g.grid.size < 64)
    throw InputError(
        {source, 0, std::string(kDistanceColumn)},
        "the run covers too little distance for the field model (under 64 grid steps)");
  const Eigen::Index channels = sensors ? static_cast<Eigen::Index>(sensors->sensors.size()) : 7;
  if (run.acc.cols() != channels)
    throw InputError({source, 0, "acc"},
                     "the run has " + std::to_string(run.acc.cols()) + " sensor columns, the " +
                         (sensors ? "sensor set '" + sensors->name + "'" : std::string("model")) +
                         " " + std::to_string(channels));
  const Mat acc = ToDistance(run.x_m, run.acc, g.grid);
  g.speed = ToDistance(run.x_m, v, g.grid).col(0);
  g.features =
      sensors ? SensorFeatures(*sensors, acc, g.speed, band) : Features(acc, g.speed, band);
  return g;
}

// Averages the front and rear estimates of each track at the same road
// position (the rear wheel is at x - wheelbase when the front axle is at x).
void TieFrontRear(Mat& road, const DistanceGrid& grid, double wheelbase_m) {
  const double lag = wheelbase_m / grid.spacing_m;
  const long g = grid.size;
  auto at = [&](long col, double u) {  // column value at fractional row u
    const long j = static_cast<long>(std::floor(u));
    const double f = u - static_cast<double>(j);
    return (1 - f) * road(j, col) + f * road(j + 1, col);
  };
  Mat tied = road;
  for (long side = 0; side < 2; ++side) {
    const long front = side, rear = side + 2;
    for (long j = 0; j < g; ++j) {
      // Track point x_j: front wheel at row j; rear wheel at fractional row j + lag.
      const double u_rear = static_cast<double>(j) + lag;
      if (u_rear < static_cast<double>(g - 1))
        tied(j, front) = 0.5 * (road(j, front) + at(rear, u_rear));
      // Rear wheel at row j sits on track point x_j - wheelbase: front row j - lag.
      const double u_front = static_cast<double>(j) - lag;
      if (u_front >= 0) tied(j, rear) = 0.5 * (road(j, rear) + at(front, u_front));
    }
  }
  road = tied;
}

// The calibration (field_model.h): at kCalibrationKnots speeds evenly over
// the trained range, the sum of true over the sum of estimated IRI of the
// training runs' 100 m segments (front tracks, gain 1, inside the trained
// part) whose mean speed is nearest that knot; where a knot has none, the
// gain of `init` at that speed (fine-tuning), else 1.
void Calibrate(FieldModel* m, const std::vector<const vehicle::Run*>& runs,
               const std::vector<std::string>& names, long skip, const FieldModel* init) {
  FieldModel raw = *m;
  raw.calibration_speeds_m_per_s.clear();
  raw.calibration_gains.clear();
  const int k = kCalibrationKnots;
  const Vec knots = Vec::LinSpaced(k, m->speed_min_m_per_s, m->speed_max_m_per_s);
  Vec t = Vec::Zero(k), e = Vec::Zero(k);
  SurveyOptions so;
  for (size_t i = 0; i < runs.size(); ++i) {
    const FieldEstimate est = EstimateField(raw, *runs[i], names[i]);
    const Mat truth = ToDistance(runs[i]->x_m, runs[i]->road, est.grid);
    const double lo = est.grid.At(skip), hi = est.grid.At(est.grid.size - 1 - skip);
    const auto ts = Survey(est.grid, truth.leftCols(2), so);
    const auto es = Survey(est.grid, est.road_on_grid_m.leftCols(2), so);
    for (size_t j = 0; j < ts.size() && j < es.size(); ++j) {
      if (ts[j].start_m < lo || ts[j].end_m > hi) continue;
      const long a = std::lround((ts[j].start_m - est.grid.x0_m) / est.grid.spacing_m);
      const long n = std::lround(so.segment_m / est.grid.spacing_m);
      const double v = est.speed_on_grid.segment(a, std::min(n, est.grid.size - a)).mean();
      Eigen::Index nearest;
      (knots.array() - v).abs().minCoeff(&nearest);
      t(nearest) += ts[j].iri_m_per_km;
      e(nearest) += es[j].iri_m_per_km;
    }
  }
  m->calibration_speeds_m_per_s.assign(knots.data(), knots.data() + k);
  for (int j = 0; j < k; ++j)
    m->calibration_gains.push_back(e(j) > 0 && t(j) > 0 ? t(j) / e(j)
                                   : init               ? init->GainAt(knots(j))
                                                        : 1.0);
}

// Fine-tuning: the model to start from must read and write what is asked for.
void RequireSameSetting(const FieldModel& init, const FieldTrainOptions& o) {
  const auto same = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); };
  Require(same(init.band.spacing_m, o.band.spacing_m) &&
              same(init.band.band_min_cycle_per_m, o.band.band_min_cycle_per_m) &&
              same(init.band.band_max_cycle_per_m, o.band.band_max_cycle_per_m),
          "init", "the initial model's grid and target band are not the ones asked for");
  Require(same(init.wheelbase_m, o.wheelbase_m), "init",
          "the initial model's wheelbase is not the one asked for");
  const auto columns = [](const std::optional<vehicle::SensorSet>& s) {
    return s ? s->Columns() : std::vector<std::string>{};
  };
  Require(columns(init.sensors) == columns(o.sensors), "init",
          "the initial model was trained on another sensor set");
}

}  // namespace

void FieldTrainOptions::Validate() const {
  band.Validate();
  narx.Validate();
  if (!narx.feedback_delays.empty())
    throw InputError({"", 0, "feedback_delays"}, "the field network has no feedback");
  if (!(wheelbase_m > 0) || !(skip_m >= 0))
    throw InputError({"", 0, "wheelbase_m"}, "wheelbase must be > 0 and skip >= 0");
}

FieldTrainResult TrainField(const std::vector<const vehicle::Run*>& runs,
                            const std::vector<std::string>& names, const FieldTrainOptions& o,
                            const nn::NarxEpochCallback& callback, const FieldModel* init) {
  o.Validate();
  if (init) RequireSameSetting(*init, o);
  std::vector<nn::NarxSequence> seqs;
  double vmin = INFINITY, vmax = 0;
  const long skip = static_cast<long>(std::ceil(o.skip_m / o.band.spacing_m));
  for (size_t i = 0; i < runs.size(); ++i) {
    const vehicle::Run& run = *runs[i];
    if (run.road.cols() != 4)
      throw InputError({names[i], 0, "road_fl"}, "a training run needs its true road columns");
    const OnGrid g = ToGrid(run, o.band, names[i], o.sensors);
    const Mat road = ToDistance(run.x_m, run.road, g.grid);
    const Mat target = BandIntegrate(road, o.band.spacing_m, o.band.band_min_cycle_per_m,
                                     o.band.band_max_cycle_per_m, 0);
    const long keep = g.grid.size - 2 * skip;
    if (keep < 64) throw InputError({names[i], 0, "x_m"}, "training run too short for skip_m");
    seqs.push_back({names[i], g.features.middleRows(skip, keep), target.middleRows(skip, keep)});
    vmin = std::min(vmin, g.speed.segment(skip, keep).minCoeff());
    vmax = std::max(vmax, g.speed.segment(skip, keep).maxCoeff());
  }
  nn::NarxOptions narx = o.narx;
  narx.skip_s = 0;  // skipped above, in distance
  FieldTrainResult r;
  r.network = nn::TrainNarx(
      seqs, 1.0 / o.band.spacing_m, o.sensors ? FeatureNames(*o.sensors) : FeatureNames(),
      nn::RoadChannelNames(), narx, callback, init ? &init->network : nullptr);
  if (init) {  // what the network knew before keeps its range
    vmin = std::min(vmin, init->speed_min_m_per_s);
    vmax = std::max(vmax, init->speed_max_m_per_s);
  }
  r.model.sensors = o.sensors;
  r.model.band = o.band;
  r.model.wheelbase_m = o.wheelbase_m;
  r.model.speed_min_m_per_s = vmin;
  r.model.speed_max_m_per_s = vmax;
  r.model.network = r.network.model;
  Calibrate(&r.model, runs, names, skip, init);
  return r;
}

namespace {

// The network, the tie and the tracks' mean on features already on a grid.
Mat RoadOnGrid(const FieldModel& m, const Mat& features, const DistanceGrid& grid) {
  Mat road = nn::EstimateClosedLoop(m.network, features);
  TieFrontRear(road, grid, m.wheelbase_m);
  if (m.sensors && !m.sensors->SeparatesLeftRight())
    for (int axle = 0; axle < 2; ++axle) {  // what the set can tell: the tracks' mean
      const Vec mean = 0.5 * (road.col(2 * axle) + road.col(2 * axle + 1));
      road.col(2 * axle) = mean;
      road.col(2 * axle + 1) = mean;
    }
  return road;
}

// A long run block by block (field_model.h, "Long runs") into
// e.road_on_grid_m and e.speed_on_grid.
long BlockMargin(const FieldModel& m, const FieldEstimateOptions& o) {
  const TargetBand& b = m.band;
  long support = 0;
  const bool gyro = m.sensors && std::any_of(m.sensors->sensors.begin(), m.sensors->sensors.end(),
                                             [](const vehicle::SensorSpec& s) {
                                               return s.kind == vehicle::SensorKind::kGyro;
                                             });
  for (int power : {0, 1, 2}) {
    if (power == 1 && !gyro) continue;
    support =
        std::max(support, BandSupportPoints(b.spacing_m, b.band_min_cycle_per_m,
                                            b.band_max_cycle_per_m, power, o.block_tolerance));
  }
  const long lag = static_cast<long>(std::ceil(m.wheelbase_m / b.spacing_m)) + 1;
  return support + m.network.history() + m.network.lookahead() + lag;
}

void EstimateInBlocks(const FieldModel& m, const vehicle::Run& run, const Vec& run_speed,
                      const FieldEstimateOptions& o, FieldEstimate& e) {
  const TargetBand& b = m.band;
  const long margin = BlockMargin(m, o);
  const long g = e.grid.size, n = run.x_m.size();
  const Eigen::Index channels = run.acc.cols();
  e.road_on_grid_m.resize(g, 4);
  e.speed_on_grid.resize(g);
  e.margin_points = margin;
  for (long s = 0; s < g; s += o.block_points) {
    const long end = std::min(g, s + o.block_points);
    const long a = std::max(0L, s - margin), z = std::min(g, end + margin);
    DistanceGrid sub = e.grid;
    sub.x0_m = e.grid.At(a);
    sub.size = z - a;
    // The run's rows that cover the sub-grid's bins.
    const double lo = sub.At(0) - sub.spacing_m, hi = sub.At(sub.size - 1) + sub.spacing_m;
    const long k0 =
        std::max(0L, static_cast<long>(std::lower_bound(run.x_m.data(), run.x_m.data() + n, lo) -
                                       run.x_m.data()) -
                         1);
    const long k1 =
        std::min(n, static_cast<long>(std::upper_bound(run.x_m.data(), run.x_m.data() + n, hi) -
                                      run.x_m.data()) +
                        1);
    const Vec x = run.x_m.segment(k0, k1 - k0);
    Mat cols(k1 - k0, channels + 1);
    cols.leftCols(channels) = run.acc.middleRows(k0, k1 - k0);
    cols.col(channels) = run_speed.segment(k0, k1 - k0);
    const Mat on_grid = ToDistance(x, cols, sub);
    const Mat acc = on_grid.leftCols(channels);
    const Vec speed = on_grid.col(channels);
    const Mat features =
        m.sensors ? SensorFeatures(*m.sensors, acc, speed, b) : Features(acc, speed, b);
    const Mat road = RoadOnGrid(m, features, sub);
    e.road_on_grid_m.middleRows(s, end - s) = road.middleRows(s - a, end - s);
    e.speed_on_grid.segment(s, end - s) = speed.segment(s - a, end - s);
    ++e.blocks;
  }
}

}  // namespace

long BandSupportPoints(double spacing_m, double n_min, double n_max, int power, double tolerance) {
  // The impulse response on a record of 40 longest wavelengths, the impulse
  // in its middle.
  // The impulse response within 20 longest wavelengths of the impulse, on a
  // record twice as long: BandIntegrate removes the record's mean, whose
  // response (the operator is zero at n = 0) lies at the record's edges.
  const long half = static_cast<long>(std::ceil(20 / (n_min * spacing_m)));
  Mat impulse = Mat::Zero(4 * half + 1, 1);
  impulse(2 * half, 0) = 1;
  const Mat h =
      BandIntegrate(impulse, spacing_m, n_min, n_max, power).middleRows(half, 2 * half + 1);
  const double total = h.cwiseAbs().sum();
  double tail = total;
  for (long p = 0; p < half; ++p) {
    tail -= std::abs(h(half + p, 0)) + (p > 0 ? std::abs(h(half - p, 0)) : 0.0);
    if (tail <= tolerance * total) return p;
  }
  return half;
}

namespace {
// The warning of a run whose speed leaves the trained range (2 % grace: a
// speed profile's ends are rarely exactly the trained range's).
void SetSpeedWarning(const FieldModel& m, FieldEstimate& e) {
  if (e.speed_min_m_per_s < 0.98 * m.speed_min_m_per_s ||
      e.speed_max_m_per_s > 1.02 * m.speed_max_m_per_s) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "WARNING: the run's speed %.3g..%.3g m/s leaves the model's trained range "
                  "%.3g..%.3g m/s; the estimate there is an extrapolation",
                  e.speed_min_m_per_s, e.speed_max_m_per_s, m.speed_min_m_per_s,
                  m.speed_max_m_per_s);
    e.warning = buf;
  }
}
}  // namespace

FieldEstimate EstimateField(const FieldModel& m, const vehicle::Run& run, const std::string& source,
                            const FieldEstimateOptions& o) {
  ROADPROF_CHECK(o.block_points >= 1024 && o.block_tolerance > 0 && o.block_tolerance < 1,
                 "FieldEstimateOptions: block_points >= 1024, tolerance in (0, 1)");
  FieldEstimate e;
  OnGrid g;
  const bool whole = [&] {
    if (run.x_m.size() != run.t_s.size()) return true;  // ToGrid says what is missing
    const DistanceGrid grid = GridInside(run.x_m, m.band.spacing_m, source);
    return grid.size <= o.block_points;
  }();
  if (whole) {
    g = ToGrid(run, m.band, source, m.sensors);
    e.grid = g.grid;
    e.road_on_grid_m = RoadOnGrid(m, g.features, e.grid);
    e.speed_on_grid = g.speed;
  } else {
    g.run_speed = vehicle::RunSpeed(run, source);
    e.grid = GridInside(run.x_m, m.band.spacing_m, source);
    const Eigen::Index channels =
        m.sensors ? static_cast<Eigen::Index>(m.sensors->sensors.size()) : 7;
    if (run.acc.cols() != channels)
      throw InputError({source, 0, "acc"}, "the run has " + std::to_string(run.acc.cols()) +
                                               " sensor columns, the model's " +
                                               std::to_string(channels));
    for (long k = 1; k < run.x_m.size(); ++k)
      if (!(run.x_m(k) > run.x_m(k - 1)))
        throw InputError({source, 0, "x_m"}, "distance must increase (speed > 0) to resample in x");
    EstimateInBlocks(m, run, g.run_speed, o, e);
  }
  for (long j = 0; j < e.grid.size; ++j) e.road_on_grid_m.row(j) *= m.GainAt(e.speed_on_grid(j));
  e.road_m = ToRunPositions(e.grid, e.road_on_grid_m, run.x_m);
  e.speed_min_m_per_s = g.run_speed.minCoeff();
  e.speed_max_m_per_s = g.run_speed.maxCoeff();
  SetSpeedWarning(m, e);
  return e;
}

namespace {
// GridInside's grid from the run's ends, without its limit on the points: a
// stream holds a block of them, not the grid (a sanity bound stays: 10^11
// points, 10^7 km at 0.1 m).
DistanceGrid StreamGrid(double first_x, double last_x, double spacing_m,
                        const std::string& source) {
  DistanceGrid g;
  g.spacing_m = spacing_m;
  g.x0_m = first_x + spacing_m / 2;
  const double span = last_x - first_x;
  const double points = std::floor(span / spacing_m * (1 + 1e-12));
  if (!(points >= 0 && points <= 1e11))
    throw InputError({source, 0, "x_m"}, "the run covers " + FormatNumber(span) +
                                             " m: not a distance grid roadprof can hold");
  g.size = static_cast<long>(points);
  return g;
}
}  // namespace

bool FieldStream::Blocks(const FieldModel& m, double first_x, double last_x,
                         const FieldEstimateOptions& o) {
  return StreamGrid(first_x, last_x, m.band.spacing_m, "").size > o.block_points;
}

struct FieldStream::Impl {
  struct Row {
    double t, x, v;
    std::array<double, 7> acc;
  };
  const FieldModel& m;
  FieldEstimateOptions o;
  std::string source;
  RowSink sink;
  FieldEstimate e;
  long margin = 0;
  std::deque<Row> rows;  // rows[0] is run row `first`
  long first = 0, pushed = 0, emitted = 0;
  long next_block = 0;  // first grid point of the next block
  // The finished grid points [grid_lo, grid_lo + grid.rows()), gains applied.
  Mat grid;
  long grid_lo = 0;
  double v_min = std::numeric_limits<double>::infinity(), v_max = 0, last_x = 0;

  Impl(const FieldModel& model, double x0, double x1, std::string src, RowSink s,
       const FieldEstimateOptions& opt)
      : m(model), o(opt), source(std::move(src)), sink(std::move(s)) {
    e.grid = StreamGrid(x0, x1, m.band.spacing_m, source);
    margin = BlockMargin(m, o);
    e.margin_points = margin;
  }
  // Run index of the first row with x >= v (lower) or > v (!lower), among the rows held.
  long Find(double v, bool lower) const {
    const auto it = lower ? std::lower_bound(rows.begin(), rows.end(), v,
                                             [](const Row& r, double x) { return r.x < x; })
                          : std::upper_bound(rows.begin(), rows.end(), v,
                                             [](double x, const Row& r) { return x < r.x; });
    return first + (it - rows.begin());
  }
  // Computes every block whose rows have come (all at the end), and sends
  // the rows whose grid points are done.
  void Drain(bool at_end) {
    const long g = e.grid.size;
    while (next_block < g) {
      const long s = next_block, end = std::min(g, s + o.block_points);
      const long a = std::max(0L, s - margin), z = std::min(g, end + margin);
      DistanceGrid sub = e.grid;
      sub.x0_m = e.grid.At(a);
      sub.size = z - a;
      const double lo = sub.At(0) - sub.spacing_m, hi = sub.At(sub.size - 1) + sub.spacing_m;
      // EstimateInBlocks's rows k0..k1 over the whole run: here once a row past hi has come.
      if (!at_end && !(rows.back().x > hi)) break;
      const long k0 = std::max(0L, Find(lo, true) - 1);
      const long k1 = std::min(pushed, Find(hi, false) + 1);
      ROADPROF_CHECK(k0 >= first, "the rows of a block were dropped");
      Vec x(k1 - k0);
      Mat cols(k1 - k0, 8);
      for (long k = k0; k < k1; ++k) {
        const Row& r = rows[k - first];
        x(k - k0) = r.x;
        for (int c = 0; c < 7; ++c) cols(k - k0, c) = r.acc[c];
        cols(k - k0, 7) = r.v;
      }
      const Mat on_grid = ToDistance(x, cols, sub);
      const Mat acc = on_grid.leftCols(7);
      const Vec speed = on_grid.col(7);
      const Mat road = RoadOnGrid(m, Features(acc, speed, m.band), sub);
      // The finished points: the last two of the previous block (the rows
      // between them and this block) and this block's, with their gains.
      const long keep = std::min<long>(2, grid.rows());
      Mat next(keep + (end - s), 4);
      if (keep > 0) next.topRows(keep) = grid.bottomRows(keep);
      next.bottomRows(end - s) = road.middleRows(s - a, end - s);
      for (long j = s; j < end; ++j) next.row(keep + j - s) *= m.GainAt(speed(j - a));
      grid = next;
      grid_lo = s - keep;
      ++e.blocks;
      next_block = end;
      Emit(end == g);
      // Rows before the next block's k0 and already sent are not needed again.
      if (next_block < g) {
        const long a2 = std::max(0L, next_block - margin);
        const double lo2 = e.grid.At(a2) - e.grid.spacing_m;
        const long k0n = std::max(0L, Find(lo2, true) - 1);
        while (first < std::min(k0n, emitted)) {
          rows.pop_front();
          ++first;
        }
      }
    }
  }
  // ToRunPositions for the rows whose two grid points are done (all when `last`).
  void Emit(bool last) {
    const long g_last = e.grid.size - 1;
    const double x0 = e.grid.x0_m, dx = e.grid.spacing_m;
    double out[4];
    while (emitted < pushed) {
      const Row& r = rows[emitted - first];
      const double u = (r.x - x0) / dx;
      auto at = [&](long j, int c) { return grid(j - grid_lo, c); };
      if (u <= 0 || g_last < 1) {
        ROADPROF_CHECK(grid_lo == 0, "grid point 0 is kept until the rows before it leave");
        for (int c = 0; c < 4; ++c) out[c] = at(0, c);
      } else if (u >= static_cast<double>(g_last)) {
        if (!last) return;
        for (int c = 0; c < 4; ++c) out[c] = at(g_last, c);
      } else {
        const long j = static_cast<long>(u);
        if (j + 1 >= next_block) return;
        const double f = u - static_cast<double>(j);
        for (int c = 0; c < 4; ++c) out[c] = (1 - f) * at(j, c) + f * at(j + 1, c);
      }
      sink(emitted, r.t, r.x, out);
      ++emitted;
    }
  }
};

FieldStream::FieldStream(const FieldModel& model, double first_x, double last_x, std::string source,
                         RowSink sink, const FieldEstimateOptions& o) {
  ROADPROF_CHECK(o.block_points >= 1024 && o.block_tolerance > 0 && o.block_tolerance < 1,
                 "FieldEstimateOptions: block_points >= 1024, tolerance in (0, 1)");
  if (model.sensors)
    throw InputError({source, 0, "acc"}, "a field model of a sensor set needs the run whole");
  impl_ = std::make_unique<Impl>(model, first_x, last_x, std::move(source), std::move(sink), o);
  ROADPROF_CHECK(impl_->e.grid.size > o.block_points, "a short run takes EstimateField");
}

FieldStream::~FieldStream() = default;

void FieldStream::Push(const Vec& t, const Mat& acc, const Vec& speed, const Vec& x) {
  Impl& s = *impl_;
  const long n = t.size();
  if (acc.cols() != 7)
    throw InputError({s.source, 0, "acc"}, "the run has " + std::to_string(acc.cols()) +
                                               " sensor columns, the model's 7");
  for (long k = 0; k < n; ++k) {
    if (s.pushed + k > 0 && !(x(k) > (k > 0 ? x(k - 1) : s.last_x)))
      throw InputError({s.source, 0, "x_m"}, "distance must increase (speed > 0) to resample in x");
    if (!(speed(k) > 0))
      throw InputError({s.source, 0, "speed_m_per_s"}, "speed must be > 0 at every row (row " +
                                                           std::to_string(s.pushed + k + 1) + ")");
    Impl::Row r{t(k), x(k), speed(k), {}};
    for (int c = 0; c < 7; ++c) r.acc[c] = acc(k, c);
    s.rows.push_back(r);
    s.v_min = std::min(s.v_min, speed(k));
    s.v_max = std::max(s.v_max, speed(k));
  }
  if (n > 0) s.last_x = x(n - 1);
  s.pushed += n;
  if (n > 0) s.Drain(false);
}

FieldEstimate FieldStream::Finish() {
  Impl& s = *impl_;
  s.Drain(true);
  s.Emit(true);
  ROADPROF_CHECK(s.emitted == s.pushed, "every row leaves");
  FieldEstimate e = s.e;
  e.speed_min_m_per_s = s.v_min;
  e.speed_max_m_per_s = s.v_max;
  SetSpeedWarning(s.m, e);
  return e;
}

nlohmann::json FieldToJson(const FieldModel& m) {
  nlohmann::json j = {{"format", kFieldFormat},
                      {"format_version", kFieldFormatVersion},
                      {"spacing_m", m.band.spacing_m},
                      {"band_min_cycle_per_m", m.band.band_min_cycle_per_m},
                      {"band_max_cycle_per_m", m.band.band_max_cycle_per_m},
                      {"wheelbase_m", m.wheelbase_m},
                      {"speed_min_m_per_s", m.speed_min_m_per_s},
                      {"speed_max_m_per_s", m.speed_max_m_per_s},
                      {"calibration_speeds_m_per_s", m.calibration_speeds_m_per_s},
                      {"calibration_gains", m.calibration_gains},
                      {"features", m.sensors ? FeatureNames(*m.sensors) : FeatureNames()},
                      {"network", nn::NarxToJson(m.network)}};
  // The sensor set as its own file's text (read back by the same reader).
  if (m.sensors) j["sensors_toml"] = vehicle::SensorSetToToml(*m.sensors);
  return j;
}

FieldModel FieldFromJson(const nlohmann::json& j, const std::string& source) {
  io::RequireJsonFormat(j, source, kFieldFormat, kFieldFormatVersion);
  auto number = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number())
      throw InputError({source, 0, key}, "missing or not a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) throw InputError({source, 0, key}, "not finite");
    return v;
  };
  FieldModel m;
  m.band.spacing_m = number("spacing_m");
  m.band.band_min_cycle_per_m = number("band_min_cycle_per_m");
  m.band.band_max_cycle_per_m = number("band_max_cycle_per_m");
  m.wheelbase_m = number("wheelbase_m");
  m.speed_min_m_per_s = number("speed_min_m_per_s");
  m.speed_max_m_per_s = number("speed_max_m_per_s");
  auto numbers = [&](const char* key) {
    std::vector<double> v;
    if (!j.contains(key) || !j[key].is_array())
      throw InputError({source, 0, key}, "missing or not an array");
    for (const auto& x : j[key]) {
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw InputError({source, 0, key}, "holds a value that is not a finite number");
      v.push_back(x.get<double>());
    }
    return v;
  };
  m.calibration_speeds_m_per_s = numbers("calibration_speeds_m_per_s");
  m.calibration_gains = numbers("calibration_gains");
  if (m.calibration_gains.size() != m.calibration_speeds_m_per_s.size())
    throw InputError({source, 0, "calibration_gains"}, "needs one gain per calibration speed");
  for (size_t k = 0; k < m.calibration_gains.size(); ++k)
    if (!(m.calibration_gains[k] > 0.1 && m.calibration_gains[k] < 10) ||
        (k > 0 && !(m.calibration_speeds_m_per_s[k] > m.calibration_speeds_m_per_s[k - 1])))
      throw InputError({source, 0, "calibration_gains"},
                       "gains must be in (0.1, 10) at increasing speeds");
  try {
    m.band.Validate();
  } catch (const InputError& e) {
    throw InputError({source, 0, e.where().field}, e.bare_message());
  }
  if (!(m.wheelbase_m > 0) || !(m.speed_min_m_per_s > 0) ||
      !(m.speed_max_m_per_s >= m.speed_min_m_per_s))
    throw InputError({source, 0, "speed_min_m_per_s"}, "wheelbase and speed range must be > 0");
  if (!j.contains("network")) throw InputError({source, 0, "network"}, "missing");
  m.network = nn::NarxFromJson(j["network"], source);
  if (j.contains("sensors_toml")) {
    if (!j["sensors_toml"].is_string())
      throw InputError({source, 0, "sensors_toml"}, "must be the sensor file's text");
    m.sensors =
        vehicle::ParseSensorToml(j["sensors_toml"].get<std::string>(), source + " (sensors_toml)");
  }
  if (m.network.input_channels != (m.sensors ? FeatureNames(*m.sensors) : FeatureNames()) ||
      m.network.output_channels != nn::RoadChannelNames())
    throw InputError({source, 0, "network.input_channels"},
                     "the network's channels are not the field features and road_fl..road_rr");
  return m;
}

void SaveField(const std::string& path, const FieldModel& model) {
  model.network.Validate();
  io::WriteJsonFile(path, FieldToJson(model));
}

FieldModel LoadField(const std::string& path) {
  return FieldFromJson(io::ReadJsonFile(path), path);
}

bool IsFieldModelFile(const std::string& path) {
  try {
    const nlohmann::json j = io::ReadJsonFile(path);
    return j.is_object() && j.contains("format") && j["format"] == kFieldFormat;
  } catch (...) {
    return false;
  }
}

}  // namespace roadprof::field
