#include "roadprof/vehicle/sensors.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "roadprof/common/channels.h"
#include "roadprof/common/format.h"
#include "roadprof/common/rng.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"
#include "roadprof/vehicle/speed_profile.h"

namespace roadprof::vehicle {
namespace {

template <class E>
struct Names {
  E value;
  const char* text;
};
constexpr Names<SensorKind> kKinds[] = {
    {SensorKind::kAccelerometer, "accelerometer"},
    {SensorKind::kGyro, "gyro"},
    {SensorKind::kAngularAccelerometer, "angular_accelerometer"}};
constexpr Names<SensorMount> kMounts[] = {{SensorMount::kBody, "body"},
                                          {SensorMount::kFrontAxle, "front_axle"},
                                          {SensorMount::kRearAxle, "rear_axle"}};
constexpr Names<SensorAxis> kAxes[] = {
    {SensorAxis::kZ, "z"}, {SensorAxis::kPitch, "pitch"}, {SensorAxis::kRoll, "roll"}};

template <class E, size_t N>
E Parse(const Names<E> (&names)[N], const std::string& text, std::string_view field,
        const char* what) {
  std::string list;
  for (const auto& n : names) {
    if (text == n.text) return n.value;
    list += std::string(list.empty() ? "" : " | ") + n.text;
  }
  throw InputError({"", 0, std::string(field)},
                   "unknown " + std::string(what) + " '" + text + "' (expected " + list + ")");
}
template <class E, size_t N>
std::string Text(const Names<E> (&names)[N], E value) {
  for (const auto& n : names)
    if (n.value == value) return n.text;
  return "?";
}

// Refuses a table without a required key, Text fields included (the field
// reader checks only plain ones).
struct RequiredKeys {
  io::TomlSection& section;
  template <class T>
  void operator()(const io::FieldInfo& f, T&) {
    Check(f);
  }
  template <class T, class P, class F>
  void Text(const io::FieldInfo& f, T&, P, F) {
    Check(f);
  }
  void Check(const io::FieldInfo& f) {
    if (f.required && !section.Has(f.key))
      section.Fail("", "missing required key '" + std::string(f.key) + "'");
  }
};

std::uint64_t ColumnStream(const std::string& column) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : column) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The sensor's own checks (no vehicle needed), at its keys' lines.
void CheckSensor(const SensorSpec& s, io::TomlSection& t) {
  const bool angular = s.kind != SensorKind::kAccelerometer;
  if (angular && s.axis == SensorAxis::kZ)
    t.Fail("axis", "a " + SensorKindText(s.kind) +
                       " measures a rotation: axis must be pitch or roll, not the translational "
                       "axis z");
  if (!angular && s.axis != SensorAxis::kZ)
    t.Fail("axis",
           "an accelerometer measures along the vertical axis z (the ride model has no "
           "other translation), not " +
               SensorAxisText(s.axis));
  if (angular && s.mount != SensorMount::kBody)
    t.Fail("mount", "a " + SensorKindText(s.kind) +
                        " must be on the body (a beam axle's roll is not modelled as a sensor)");
  if (s.column.empty()) t.Fail("column", "must not be empty");
  for (std::string_view reserved : {kTimeColumn, kDistanceColumn, kSpeedColumn})
    if (s.column == reserved) t.Fail("column", "'" + s.column + "' is a column of its own");
  for (auto r : kRoadChannels)
    if (s.column == r) t.Fail("column", "'" + s.column + "' is a true-road column");
  if (!(s.noise_rms >= 0)) t.Fail("noise_rms", "must be >= 0");
  if (!(s.delay_s >= 0 && s.delay_s <= 1)) t.Fail("delay_s", "must be in [0, 1] s");
}

}  // namespace

SensorKind ParseSensorKind(const std::string& text, std::string_view field) {
  return Parse(kKinds, text, field, "kind");
}
std::string SensorKindText(SensorKind kind) { return Text(kKinds, kind); }
SensorMount ParseSensorMount(const std::string& text, std::string_view field) {
  return Parse(kMounts, text, field, "mount");
}
std::string SensorMountText(SensorMount mount) { return Text(kMounts, mount); }
SensorAxis ParseSensorAxis(const std::string& text, std::string_view field) {
  return Parse(kAxes, text, field, "axis");
}
std::string SensorAxisText(SensorAxis axis) { return Text(kAxes, axis); }

std::vector<std::string> SensorSet::Columns() const {
  std::vector<std::string> c;
  for (const auto& s : sensors) c.push_back(s.column);
  return c;
}

void SensorSet::Validate(const VehicleParams& vehicle) const {
  const VehicleStatics st = Statics(vehicle);
  const double a = st.sprung_cg_to_front_axle_m, b = st.sprung_cg_to_rear_axle_m;
  const double half_track = 0.5 * std::max(vehicle.front.track_m, vehicle.rear.track_m);
  const double tol = 1e-9;
  for (const auto& s : sensors) {
    if (s.mount == SensorMount::kBody) {
      if (s.x_m > a + tol || s.x_m < -b - tol)
        throw InputError(s.where_x, "the body point is outside the vehicle: x_m must be within [" +
                                        FormatNumber(-b) + ", " + FormatNumber(a) +
                                        "] m (rear axle to front axle of vehicle '" + vehicle.name +
                                        "'), got " + FormatNumber(s.x_m));
      if (std::abs(s.y_m) > half_track + tol)
        throw InputError(s.where_y, "the body point is outside the vehicle: |y_m| must be <= " +
                                        FormatNumber(half_track) + " m (half the track), got " +
                                        FormatNumber(s.y_m));
    } else {
      const AxleParams& axle = s.mount == SensorMount::kFrontAxle ? vehicle.front : vehicle.rear;
      if (std::abs(s.x_m) > tol)
        throw InputError(s.where_x,
                         "an axle point is on the axle: x_m must be 0, got " + FormatNumber(s.x_m));
      if (std::abs(s.y_m) > 0.5 * axle.track_m + tol)
        throw InputError(s.where_y, "the axle point is outside the vehicle: |y_m| must be <= " +
                                        FormatNumber(0.5 * axle.track_m) +
                                        " m (half the track, the wheel end), got " +
                                        FormatNumber(s.y_m));
    }
  }
}

bool SensorSet::IsPaperSeven(const VehicleParams& vehicle) const {
  const SensorSet p = PaperSevenSensors(vehicle);
  if (sensors.size() != p.sensors.size()) return false;
  for (size_t i = 0; i < sensors.size(); ++i) {
    const SensorSpec &s = sensors[i], &q = p.sensors[i];
    if (s.column != q.column || s.kind != q.kind || s.mount != q.mount || s.axis != q.axis ||
        s.x_m != q.x_m || s.y_m != q.y_m || s.bias != 0 || s.delay_s != 0)
      return false;
  }
  return true;
}

bool SensorSet::SeparatesLeftRight() const {
  std::set<std::pair<int, double>> ys;  // (mount, y) of the accelerometers
  for (const auto& s : sensors) {
    if (s.kind != SensorKind::kAccelerometer && s.axis == SensorAxis::kRoll) return true;
    if (s.kind == SensorKind::kAccelerometer) ys.insert({static_cast<int>(s.mount), s.y_m});
  }
  for (auto it = ys.begin(); it != ys.end(); ++it) {
    auto next = std::next(it);
    if (next != ys.end() && next->first == it->first) return true;  // two y on one body
  }
  return false;
}

bool SensorSet::HasWheelChannels() const {
  bool front = false, rear = false;
  for (const auto& s : sensors) {
    front = front || s.mount == SensorMount::kFrontAxle;
    rear = rear || s.mount == SensorMount::kRearAxle;
  }
  return front && rear;
}

namespace {

SensorSet FromToml(const toml::table& root, const std::string& path) {
  io::TomlSection top(root, path);
  SensorSet set;
  set.source = path;
  if (!top.Has("name")) top.Fail("", "missing required key 'name'");
  set.name = top.String("name");
  std::vector<io::TomlSection> tables = top.TableArray("sensor");
  if (tables.empty()) top.Fail("sensor", "needs at least one [[sensor]] table");
  if (tables.size() > static_cast<size_t>(kMaxSensors))
    top.Fail("sensor", "at most " + std::to_string(kMaxSensors) + " sensors");
  std::set<std::string> seen;
  for (io::TomlSection& t : tables) {
    SensorSpec s;
    RequiredKeys req{t};
    s.VisitFields(req);
    io::ReadTomlFields(t, &s);
    t.RejectUnknown();
    s.where = t.Where();
    s.where_x = t.Where("x_m");
    s.where_y = t.Where("y_m");
    CheckSensor(s, t);
    if (!seen.insert(s.column).second)
      t.Fail("column", "duplicated column '" + s.column + "' (each sensor has its own column)");
    set.sensors.push_back(s);
  }
  if (auto speed = top.Table("speed")) {
    io::ReadTomlFields(*speed, &set.speed);
    speed->RejectUnknown();
    if (!(set.speed.update_hz >= 0 && set.speed.update_hz <= 1e4))
      speed->Fail("update_hz", "must be in [0, 1e4] Hz (0: every sample)");
    if (!(set.speed.noise_rms_m_per_s >= 0 && set.speed.noise_rms_m_per_s < 10))
      speed->Fail("noise_rms_m_per_s", "must be in [0, 10) m/s");
  }
  top.RejectUnknown();
  return set;
}

}  // namespace

SensorSet ReadSensorToml(const std::string& path) {
  return FromToml(io::ParseTomlFile(path), path);
}

SensorSet ParseSensorToml(const std::string& text, const std::string& source) {
  return FromToml(io::ParseTomlText(text, source), source);
}

SensorSet PaperSevenSensors(const VehicleParams& vehicle) {
  SensorSet set;
  set.name = "paper7";
  auto add = [&](int c, SensorKind kind, SensorMount mount, SensorAxis axis, double y) {
    SensorSpec s;
    s.column = std::string(kAccChannels[c]);
    s.kind = kind;
    s.mount = mount;
    s.axis = axis;
    s.y_m = y;
    set.sensors.push_back(s);
  };
  const double hf = 0.5 * vehicle.front.track_m, hr = 0.5 * vehicle.rear.track_m;
  using K = SensorKind;
  using M = SensorMount;
  using A = SensorAxis;
  add(0, K::kAccelerometer, M::kFrontAxle, A::kZ, hf);
  add(1, K::kAccelerometer, M::kFrontAxle, A::kZ, -hf);
  add(2, K::kAccelerometer, M::kRearAxle, A::kZ, hr);
  add(3, K::kAccelerometer, M::kRearAxle, A::kZ, -hr);
  add(4, K::kAccelerometer, M::kBody, A::kZ, 0);
  add(5, K::kAngularAccelerometer, M::kBody, A::kPitch, 0);
  add(6, K::kAngularAccelerometer, M::kBody, A::kRoll, 0);
  return set;
}

std::string SensorSetToToml(const SensorSet& set) {
  std::string s = "name = " + io::TomlQuote(set.name) + "\n";
  for (const auto& sensor : set.sensors) s += "\n[[sensor]]\n" + io::WriteTomlFields(sensor);
  const SpeedSensorSpec plain;
  if (set.speed.update_hz != plain.update_hz ||
      set.speed.noise_rms_m_per_s != plain.noise_rms_m_per_s ||
      set.speed.write_x_m != plain.write_x_m)
    s += "\n[speed]\n" + io::WriteTomlFields(set.speed);
  return s;
}

SensorMap MapSensors(const SensorSet& set, const VehicleParams& vehicle) {
  const Eigen::Index m = static_cast<Eigen::Index>(set.sensors.size());
  SensorMap map{Mat::Zero(m, 7), Mat::Zero(m, 2)};
  for (Eigen::Index i = 0; i < m; ++i) {
    const SensorSpec& s = set.sensors[i];
    if (s.kind == SensorKind::kGyro) {
      map.rate(i, s.axis == SensorAxis::kPitch ? 0 : 1) = 1;
    } else if (s.kind == SensorKind::kAngularAccelerometer) {
      map.acc(i, s.axis == SensorAxis::kPitch ? 5 : 6) = 1;
    } else if (s.mount == SensorMount::kBody) {
      map.acc(i, 4) = 1;  // z_b'' - x theta'' + y phi''
      map.acc(i, 5) = -s.x_m;
      map.acc(i, 6) = s.y_m;
    } else {
      // The axle's bounce is the mean of its wheel channels, its roll their
      // difference over the track: z_a'' + y phi_a''.
      const bool front = s.mount == SensorMount::kFrontAxle;
      const double track = front ? vehicle.front.track_m : vehicle.rear.track_m;
      const int left = front ? 0 : 2;
      map.acc(i, left) = 0.5 + s.y_m / track;
      map.acc(i, left + 1) = 0.5 - s.y_m / track;
    }
  }
  return map;
}

Mat SensorReadings(const SensorSet& set, const VehicleParams& vehicle, const Run& run,
                   std::uint64_t seed) {
  const Eigen::Index n = run.acc.rows();
  Require(run.acc.cols() == 7, "acc", "needs the simulator's seven channels");
  Require(run.body_rate_rad_per_s.rows() == n && run.body_rate_rad_per_s.cols() == 2,
          "body_rate_rad_per_s", "needs the simulated body rates");
  const SensorMap map = MapSensors(set, vehicle);
  Mat y = run.acc * map.acc.transpose() + run.body_rate_rad_per_s * map.rate.transpose();
  const double rate = run.rate_hz();
  for (Eigen::Index i = 0; i < y.cols(); ++i) {
    const SensorSpec& s = set.sensors[i];
    if (s.delay_s > 0) {
      // Reports at t what happened at t - delay: linear between samples,
      // the first sample held before it.
      const Vec col = y.col(i);
      const double shift = s.delay_s * rate;
      for (Eigen::Index k = 0; k < n; ++k) {
        const double u = static_cast<double>(k) - shift;
        if (u <= 0) {
          y(k, i) = col(0);
          continue;
        }
        const Eigen::Index j = static_cast<Eigen::Index>(u);
        const double f = u - static_cast<double>(j);
        y(k, i) = j + 1 < n ? (1 - f) * col(j) + f * col(j + 1) : col(n - 1);
      }
    }
    Rng rng(Rng::Derive(seed, ColumnStream(s.column)));
    for (Eigen::Index k = 0; k < n; ++k) y(k, i) += s.bias + s.noise_rms * rng.Normal();
  }
  return y;
}

Vec SensedSpeed(const SpeedSensorSpec& spec, const Vec& t_s, const Vec& speed_m_per_s,
                std::uint64_t seed) {
  const Eigen::Index n = speed_m_per_s.size();
  Vec out = speed_m_per_s;
  Rng rng(Rng::Derive(seed, ColumnStream(std::string(kSpeedColumn))));
  double held = 0, next_update = -1;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (spec.update_hz <= 0 || t_s(k) >= next_update - 1e-9) {
      held = std::max(0.1, speed_m_per_s(k) + spec.noise_rms_m_per_s * rng.Normal());
      if (spec.update_hz > 0)
        next_update = (next_update < 0 ? t_s(0) : next_update) + 1.0 / spec.update_hz;
    }
    out(k) = held;
  }
  return out;
}

void WriteSensorRunCsv(const std::string& path, const SensorSet& set, const Run& run,
                       const std::vector<std::string>& comments) {
  const Eigen::Index n = run.t_s.size();
  Require(run.acc.cols() == static_cast<Eigen::Index>(set.sensors.size()), "acc",
          "needs one column per sensor");
  const bool with_x = run.x_m.size() == n, with_speed = run.speed_m_per_s.size() == n;
  const bool with_road = run.road.cols() == 4;
  std::vector<std::string> names{std::string(kTimeColumn)};
  if (with_x) names.emplace_back(kDistanceColumn);
  if (with_speed) names.emplace_back(kSpeedColumn);
  const bool with_track = run.lat_deg.size() == n && run.lon_deg.size() == n;
  if (with_track) {
    names.emplace_back(kLatitudeColumn);
    names.emplace_back(kLongitudeColumn);
  }
  for (const auto& s : set.sensors) names.push_back(s.column);
  if (with_road)
    for (auto c : kRoadChannels) names.emplace_back(c);
  Mat m(n, static_cast<Eigen::Index>(names.size()));
  Eigen::Index col = 0;
  m.col(col++) = run.t_s;
  if (with_x) m.col(col++) = run.x_m;
  if (with_speed) m.col(col++) = run.speed_m_per_s;
  if (with_track) {
    m.col(col++) = run.lat_deg;
    m.col(col++) = run.lon_deg;
  }
  m.middleCols(col, run.acc.cols()) = run.acc;
  col += run.acc.cols();
  if (with_road) m.middleCols(col, 4) = run.road;
  io::WriteCsv(path, names, m, comments);
}

std::string RunSpeedInfo::Comment() const {
  std::string s;
  if (speed_held)
    s = "speed_m_per_s holds its value in steps (one change per " + FormatNumber(speed_update_s) +
        " s, as from a GPS receiver): interpolated linearly between its updates";
  if (x_from_speed)
    s += std::string(s.empty() ? "" : "; ") +
         "the run has no x_m: x is the integral of its speed from 0 (drifts with a speed error)";
  return s;
}

RunSpeedInfo PrepareSensedSpeed(Run* run) {
  RunSpeedInfo in;
  const Eigen::Index n = run->t_s.size();
  Vec& v = run->speed_m_per_s;
  if (v.size() == n && n > 1) {
    // Held steps: the value changes at fewer than one row in five.
    std::vector<Eigen::Index> changes;
    for (Eigen::Index k = 1; k < n; ++k)
      if (v[k] != v[k - 1]) changes.push_back(k);
    if (changes.size() >= 2 && static_cast<Eigen::Index>(changes.size()) * 5 < n) {
      in.speed_held = true;
      std::vector<double> gaps;
      for (size_t i = 1; i < changes.size(); ++i)
        gaps.push_back(run->t_s[changes[i]] - run->t_s[changes[i - 1]]);
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      in.speed_update_s = gaps[gaps.size() / 2];
      // Each update is the speed at its instant: linear between updates,
      // held after the last.
      std::vector<Eigen::Index> knots{0};
      knots.insert(knots.end(), changes.begin(), changes.end());
      const Vec held = v;
      for (size_t i = 0; i + 1 < knots.size(); ++i) {
        const Eigen::Index a = knots[i], b = knots[i + 1];
        for (Eigen::Index k = a; k < b; ++k) {
          const double f = static_cast<double>(k - a) / static_cast<double>(b - a);
          v[k] = (1 - f) * held[a] + f * held[b];
        }
      }
    }
  }
  if (run->x_m.size() != n && v.size() == n && n > 0) {
    in.x_from_speed = true;
    run->x_m.resize(n);
    run->x_m[0] = 0;
    for (Eigen::Index k = 1; k < n; ++k)
      run->x_m[k] = run->x_m[k - 1] + 0.5 * (v[k] + v[k - 1]) * (run->t_s[k] - run->t_s[k - 1]);
  }
  return in;
}

Run ReadSensorRunCsv(const std::string& path, const SensorSet& set, RunSpeedInfo* info) {
  return SensorRunFromCsvTable(io::ReadCsv(path), set, info);
}

Run SensorRunFromCsvTable(const io::CsvTable& t, const SensorSet& set, RunSpeedInfo* info) {
  const std::string& path = t.source;
  Run run;
  RunSpeedInfo local;
  RunSpeedInfo& in = info ? *info : local;
  in = RunSpeedInfo{};
  run.t_s = t.Column(kTimeColumn);
  if (t.rows() < 2)
    throw InputError({path, t.header_line, std::string(kTimeColumn)},
                     "needs at least two rows (samples) to know the sample rate");
  io::RequireUniformSpacing(t, kTimeColumn);
  for (const auto& s : set.sensors)
    if (!t.Has(s.column))
      throw InputError({path, t.header_line, s.column},
                       "missing column '" + s.column + "', declared by the sensor set '" +
                           set.name + "'" + (set.source.empty() ? "" : " (" + set.source + ")"));
  if (t.Has(kSpeedColumn)) {
    run.speed_m_per_s = t.Column(kSpeedColumn);
    for (int i = 0; i < t.rows(); ++i)
      if (!(run.speed_m_per_s[i] > 0))
        throw InputError({path, t.LineOf(i), std::string(kSpeedColumn)},
                         "must be > 0 m/s, got " + FormatNumber(run.speed_m_per_s[i]));
  }
  if (t.Has(kDistanceColumn)) run.x_m = t.Column(kDistanceColumn);
  // As the seven-channel reader: a given x_m must follow the given speed.
  if (run.x_m.size() > 0)
    RequireDistanceFollowsSpeed(run.t_s, run.x_m, run.speed_m_per_s, path, t.line_of_row);
  in = PrepareSensedSpeed(&run);
  run.acc.resize(t.rows(), static_cast<Eigen::Index>(set.sensors.size()));
  for (size_t c = 0; c < set.sensors.size(); ++c)
    run.acc.col(static_cast<Eigen::Index>(c)) = t.Column(set.sensors[c].column);
  int road_cols = 0;
  for (auto c : kRoadChannels) road_cols += t.Has(c) ? 1 : 0;
  run.road.resize(t.rows(), road_cols > 0 ? 4 : 0);
  if (road_cols > 0)
    for (int c = 0; c < 4; ++c) run.road.col(c) = t.Column(kRoadChannels[c]);
  ReadRunTrack(t, &run);
  return run;
}

}  // namespace roadprof::vehicle
