// Vehicles, runs, estimates and scores: what `roadprof simulate`,
// `estimate` and `evaluate` call.
#include <pybind11/numpy.h>

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "python/bind.h"
#include "roadprof/common/channels.h"
#include "roadprof/common/format.h"
#include "roadprof/common/quantities.h"
#include "roadprof/io/fields.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/score/evaluation.h"
#include "roadprof/score/metrics.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/vehicle/simulate.h"
#include "roadprof/vehicle/speed_profile.h"

namespace roadprof::python {
namespace {

using namespace pybind11::literals;

// A Python UserWarning (an exception when the warnings filter makes it one).
void Warn(const std::string& text) {
  if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) < 0) throw py::error_already_set();
}

// A run table checked by the run file's one reader (t_s evenly spaced, the
// seven accelerations, speed > 0, x_m following the speed, road_* all or
// none).
Run CheckedRun(io::CsvTable table) {
  vehicle::RunFromCsvTable(table);
  return Run{std::move(table)};
}

Run RunOfColumns(const py::handle& columns, const std::string& source) {
  return CheckedRun(TableOf(ColumnsOf(columns), source));
}

Vehicle LoadVehicle(const std::optional<std::string>& path) {
  if (!path) return {vehicle::DefaultJeep(), "built-in"};
  return {vehicle::ReadVehicleToml(*path), *path};
}

Vehicle VehicleOr(const std::optional<Vehicle>& v) { return v ? *v : LoadVehicle(std::nullopt); }

Run Simulate(const road::RoadProfile& road, const std::optional<Vehicle>& vehicle_or_none,
             const py::object& speed, double rate_hz, std::uint64_t seed, double noise_rms_m_per_s2,
             double noise_rms_rad_per_s2, std::optional<double> start_m, double duration_s,
             double max_step_s) {
  const Vehicle v = VehicleOr(vehicle_or_none);
  vehicle::SimulationOptions o;
  const io::CsvTable table = RenamingFields(
      {{"speed", "speed_m_per_s"},
       {"rate", "rate_hz"},
       {"max_step", "max_step_s"},
       {"noise_rms", "noise_rms_m_per_s2"},
       {"noise_rms_angular", "noise_rms_rad_per_s2"},
       {"start", "start_m"},
       {"duration", "duration_s"}},
      [&] {
        if (py::isinstance<py::float_>(speed) || py::isinstance<py::int_>(speed)) {
          o.speed_m_per_s = speed.cast<double>();
        } else {
          // An (x_m, speed_m_per_s) pair: a speed profile over the front axle's distance.
          const py::tuple pair = py::tuple(speed);
          Require(pair.size() == 2, "speed_m_per_s",
                  "expected a number (m/s) or an (x_m, speed_m_per_s) pair of arrays");
          vehicle::SpeedProfile p;
          p.x_m = ToVec(pair[0], "speed_m_per_s[0] (x_m)");
          p.speed_m_per_s = ToVec(pair[1], "speed_m_per_s[1] (speed)");
          o.speed_profile = p;
        }
        o.rate_hz = rate_hz;
        o.seed = seed;
        o.noise_rms_m_per_s2 = noise_rms_m_per_s2;
        o.noise_rms_rad_per_s2 = noise_rms_rad_per_s2;
        o.start_m = start_m;
        o.duration_s = duration_s;
        o.max_step_s = max_step_s;
        o.Validate();
        const vehicle::Run run = WithoutGil([&] { return vehicle::Simulate(v.params, road, o); });
        // Which road the wheels saw, as `simulate` writes it (estimates carry it on).
        return vehicle::RunTable(
            run, {"roadprof (Python) simulate: vehicle " + v.params.name + " (" + v.source + ")",
                  score::RoadIdentityComment(score::RoadIdentityOf(road))});
      });
  io::CsvTable t = table;
  t.source = "simulate";
  return Run{std::move(t)};
}

score::EstimateFile EstimateKalman(const Run& run, const std::optional<Vehicle>& vehicle_or_none,
                                   std::optional<std::string> iso_class,
                                   std::optional<double> gd_n0_m3,
                                   std::optional<double> speed_m_per_s, const py::object& noise_rms,
                                   const py::kwargs& kwargs) {
  kalman::RoadSmootherOptions o;
  io::ReadJsonFields(KwargsJson(kwargs), "estimate_kalman", &o, io::kEverywhere);
  RenamingFields({{"class", "iso_class"}, {"gd_n0", "gd_n0_m3"}, {"speed", "speed_m_per_s"}}, [&] {
    if (gd_n0_m3) {
      RequireIn(*gd_n0_m3, kGdN0Range, "gd_n0");
      o.gd_n0_m3 = *gd_n0_m3;
    } else if (iso_class) {
      o.gd_n0_m3 = road::IsoClassOf(*iso_class, "class").geometric_mean;
    }
    if (speed_m_per_s) {
      RequireIn(*speed_m_per_s, kSpeedRange, "speed");
      Require(*speed_m_per_s > 0, "speed", "must be > 0 m/s");
    }
    return 0;
  });
  if (py::isinstance<py::str>(noise_rms)) {
    Require(noise_rms.cast<std::string>() == "auto", "noise_rms_m_per_s2",
            "expected a number (m/s^2) or 'auto'");
    o.estimate_noise = true;
  } else if (!noise_rms.is_none()) {
    const double v = noise_rms.cast<double>();
    RequireIn(v, kNoiseRmsRange, "noise_rms_m_per_s2");
    Require(v > 0, "noise_rms_m_per_s2",
            "must be > 0 m/s^2 (a floor > 0 stands for model error) or 'auto'");
    o.noise_rms_m_per_s2 = v;
  }
  o.Validate();
  const Vehicle v = VehicleOr(vehicle_or_none);
  const vehicle::Run r = vehicle::RunFromCsvTable(run.table);
  const kalman::RoadEstimate e = WithoutGil([&] {
    return kalman::EstimateRoadOfRun(v.params, nullptr, r, speed_m_per_s.value_or(0.0),
                                     run.table.source, o);
  });
  score::EstimateFile f{r.t_s,    r.x_m, nn::RoadChannelNames(),
                        e.road_m, {},    score::RunIdentityOf(nn::AccChannelNames(), r.acc)};
  f.road = score::FindRoadIdentity(run.table.comments);
  f.source = "estimate_kalman";
  f.comments = {"roadprof (Python) estimate_kalman: vehicle " + v.params.name + " (" + v.source +
                    "), run " + run.table.source,
                "from the accelerations alone: Kalman filter + RTS smoother on the linearised "
                "ride model, road prior Gd(n0) = " +
                    FormatNumber(o.gd_n0_m3) + " m^3",
                e.summary.BriefReport()};
  return f;
}

Model LoadModel(const std::string& path) {
  return WithoutGil([&] {
    if (field::IsFieldModelFile(path)) return Model{field::LoadField(path), path};
    return Model{nn::LoadNarx(path), path};
  });
}

score::EstimateFile EstimateNarx(const Run& run, const Model& model, bool open_loop) {
  if (const auto* fm = std::get_if<field::FieldModel>(&model.model)) {
    Require(!open_loop, "open_loop", "a field model has no feedback");
    Require(!fm->sensors, "model",
            "the field model was trained on a sensor set; the Python module reads the seven "
            "channels only");
    const vehicle::Run r = vehicle::RunFromCsvTable(run.table);
    const field::FieldEstimate e =
        WithoutGil([&] { return field::EstimateField(*fm, r, run.table.source); });
    if (!e.warning.empty()) Warn("roadprof estimate: " + e.warning);
    score::EstimateFile f{r.t_s,    r.x_m, nn::RoadChannelNames(),
                          e.road_m, {},    score::RunIdentityOf(nn::AccChannelNames(), r.acc)};
    f.road = score::FindRoadIdentity(run.table.comments);
    f.source = "estimate";
    f.comments = {"roadprof (Python) estimate: field model " + model.source + ", run " +
                  run.table.source};
    return f;
  }
  const nn::NarxModel& m = std::get<nn::NarxModel>(model.model);
  const nn::RunData d =
      nn::RunDataFromTable(run.table, m.input_channels, m.output_channels, open_loop);
  nn::RequireRunFitsModel(d, m, model.source);
  const Mat y = WithoutGil([&] {
    return open_loop ? nn::RunOpenLoop(m, d.inputs, d.outputs)
                     : nn::EstimateClosedLoop(m, d.inputs);
  });
  score::EstimateFile f{d.t_s, d.x_m, m.output_channels,
                        y,     {},    score::RunIdentityOf(m.input_channels, d.inputs)};
  f.road = score::FindRoadIdentity(d.comments);
  f.open_loop = open_loop;
  f.source = "estimate";
  f.comments = {"roadprof (Python) estimate: model " + model.source + ", run " + run.table.source};
  return f;
}

py::object Evaluate(const Run& run, const score::EstimateFile& est, std::pair<double, double> band,
                    double skip_m, int segment) {
  score::ScoreOptions so;
  std::tie(so.band_min_cycle_per_m, so.band_max_cycle_per_m) = band;
  so.segment_length = segment;
  RenamingFields({{"band_min_cycle_per_m", "band"},
                  {"band_max_cycle_per_m", "band"},
                  {"segment_length", "segment"}},
                 [&] {
                   so.Validate();
                   return 0;
                 });
  Require(std::isfinite(skip_m) && skip_m >= 0, "skip_m", "must be a number >= 0 (m)");
  if (est.x_m.size() != est.road_m.rows())
    throw InputError({est.source, 0, std::string(kDistanceColumn)},
                     "the estimate has no x_m (scores live in distance)");
  io::RequireUniformSpacing(est.x_m, est.source, "x_m", 1e-4, est.line_of_row);
  const score::Truth truth = score::TruthFromRunTable(run.table, est);
  for (const auto& w : truth.warnings) Warn("roadprof evaluate: " + w);
  if (est.open_loop)
    Warn(
        "roadprof evaluate: the estimate is an open-loop diagnostic (true profiles fed back), "
        "not an estimate from accelerations alone");
  const score::WheelScores ws = RenamingFields({{"segment_length", "segment"}}, [&] {
    return WithoutGil(
        [&] { return score::ScoreWheels(truth.road_m, est.road_m, est.x_m, skip_m, so); });
  });
  return JsonToPython(score::MetricsJson(run.table.source, est.source, so, skip_m, ws));
}

// The estimate's columns: t_s, x_m (when it has them), then its channels.
py::dict EstimateColumns(const score::EstimateFile& f) {
  py::dict d;
  if (f.t_s.size() == f.road_m.rows()) d["t_s"] = f.t_s;
  if (f.x_m.size() == f.road_m.rows()) d["x_m"] = f.x_m;
  for (size_t c = 0; c < f.channels.size(); ++c)
    d[py::str(f.channels[c])] = Vec(f.road_m.col(static_cast<Eigen::Index>(c)));
  return d;
}

score::EstimateFile EstimateOfColumns(const py::handle& columns, const std::string& source) {
  const io::CsvTable t = TableOf(ColumnsOf(columns), source);
  score::EstimateFile f;
  f.source = source;
  if (t.Has("t_s")) f.t_s = t.Column("t_s");
  if (t.Has("x_m")) f.x_m = t.Column("x_m");
  f.channels = nn::RoadChannelNames();
  f.road_m.resize(t.rows(), static_cast<Eigen::Index>(f.channels.size()));
  for (size_t c = 0; c < f.channels.size(); ++c)
    f.road_m.col(static_cast<Eigen::Index>(c)) = t.Column(f.channels[c]);
  return f;
}

Vec EstimateChannel(const score::EstimateFile& f, const std::string& name) {
  for (size_t c = 0; c < f.channels.size(); ++c)
    if (f.channels[c] == name) return f.road_m.col(static_cast<Eigen::Index>(c));
  throw InputError({f.source, 0, name}, "the estimate has no such channel");
}

}  // namespace

void BindRun(py::module_& m) {
  py::class_<Vehicle>(m, "Vehicle", "Vehicle parameters (a TOML vehicle file, or the jeep).")
      .def_property_readonly("name", [](const Vehicle& v) { return v.params.name; })
      .def_property_readonly("wheelbase_m", [](const Vehicle& v) { return v.params.wheelbase_m; })
      .def_readonly("source", &Vehicle::source, "'built-in' or the file it was read from.")
      .def("__repr__", [](const Vehicle& v) {
        return "<roadprof.Vehicle " + v.params.name + " (" + v.source + ")>";
      });
  m.def("load_vehicle", &LoadVehicle, "path"_a = py::none(),
        "A vehicle TOML file (`--vehicle`); None: the built-in jeep (data/vehicles/jeep.toml).");

  py::class_<Run>(m, "Run",
                  "A run: the columns of a run file (t_s, x_m, speed_m_per_s, acc_fl..acc_roll, "
                  "road_fl..road_rr), checked as the run file's reader checks them.")
      .def(py::init(&RunOfColumns), "columns"_a, "source"_a = "Run",
           "A run from a mapping of column name to array (a dict or a DataFrame).")
      .def_static(
          "from_pandas",
          [](const py::object& df, const std::string& source) { return RunOfColumns(df, source); },
          "df"_a, "source"_a = "DataFrame", "A run from a pandas DataFrame's columns.")
      .def_property_readonly(
          "columns", [](const Run& r) { return ColumnsDict(r.table.names, r.table.data); },
          "The columns: a dict of numpy arrays (copies), in file order.")
      .def_property_readonly("names", [](const Run& r) { return r.table.names; })
      .def_property_readonly("comments", [](const Run& r) { return r.table.comments; })
      .def_property_readonly("source", [](const Run& r) { return r.table.source; })
      .def_property_readonly(
          "rate_hz", [](const Run& r) { return vehicle::RunFromCsvTable(r.table).rate_hz(); },
          "Sample rate from t_s, Hz.")
      .def("__getitem__",
           [](const Run& r, const std::string& name) { return r.table.Column(name); })
      .def("__contains__", [](const Run& r, const std::string& name) { return r.table.Has(name); })
      .def("__len__", [](const Run& r) { return r.table.rows(); })
      .def(
          "to_pandas",
          [](const Run& r) { return ToPandas(ColumnsDict(r.table.names, r.table.data)); },
          "The columns as a pandas DataFrame (needs pandas).")
      .def(
          "write_csv",
          [](const Run& r, const std::string& path) {
            WithoutGil([&] {
              io::WriteCsv(path, r.table.names, r.table.data, r.table.comments);
              return 0;
            });
          },
          "path"_a, "Writes the run file (atomically, as `roadprof simulate`).")
      .def("__repr__", [](const Run& r) {
        return "<roadprof.Run " + std::to_string(r.table.rows()) + " rows from " + r.table.source +
               ">";
      });
  m.def(
      "read_run", [](const std::string& path) { return CheckedRun(io::ReadCsv(path)); }, "path"_a,
      "Reads a run file (`simulate --out`, or a recording with the same columns).");

  py::class_<score::EstimateFile>(m, "Estimate",
                                  "Estimated road heights under the four wheels "
                                  "(road_fl, road_fr, road_rl, road_rr, m) at a run's rows.")
      .def(py::init(&EstimateOfColumns), "columns"_a, "source"_a = "Estimate",
           "An estimate from a mapping of columns: road_fl..road_rr, optional t_s and x_m.")
      .def_static(
          "from_pandas",
          [](const py::object& df, const std::string& source) {
            return EstimateOfColumns(df, source);
          },
          "df"_a, "source"_a = "DataFrame", "An estimate from a pandas DataFrame's columns.")
      .def_readonly("t_s", &score::EstimateFile::t_s, "Time, s (empty if unknown).")
      .def_readonly("x_m", &score::EstimateFile::x_m, "Front axle position, m (empty if unknown).")
      .def_readonly("road_m", &score::EstimateFile::road_m, "[n x 4] the heights, m.")
      .def_readonly("channels", &score::EstimateFile::channels)
      .def_readonly("comments", &score::EstimateFile::comments, "What made it.")
      .def_readonly("open_loop", &score::EstimateFile::open_loop,
                    "True for an open-loop diagnostic (true profiles fed back).")
      .def_readonly("source", &score::EstimateFile::source)
      .def_property_readonly(
          "road_fl", [](const score::EstimateFile& f) { return EstimateChannel(f, "road_fl"); })
      .def_property_readonly(
          "road_fr", [](const score::EstimateFile& f) { return EstimateChannel(f, "road_fr"); })
      .def_property_readonly(
          "road_rl", [](const score::EstimateFile& f) { return EstimateChannel(f, "road_rl"); })
      .def_property_readonly(
          "road_rr", [](const score::EstimateFile& f) { return EstimateChannel(f, "road_rr"); })
      .def_property_readonly("columns", &EstimateColumns,
                             "The columns: a dict of numpy arrays (t_s, x_m, road_*).")
      .def("__len__", [](const score::EstimateFile& f) { return f.road_m.rows(); })
      .def(
          "to_pandas", [](const score::EstimateFile& f) { return ToPandas(EstimateColumns(f)); },
          "The columns as a pandas DataFrame (needs pandas).")
      .def(
          "write_csv",
          [](const score::EstimateFile& f, const std::string& path) {
            WithoutGil([&] {
              score::WriteEstimateFile(path, f);
              return 0;
            });
          },
          "path"_a, "Writes the estimate file (as `roadprof estimate --out`).")
      .def("__repr__", [](const score::EstimateFile& f) {
        return "<roadprof.Estimate " + std::to_string(f.road_m.rows()) + " rows from " + f.source +
               ">";
      });
  m.def(
      "read_estimate", [](const std::string& path) { return score::ReadEstimateFile(path); },
      "path"_a, "Reads an estimate file (`roadprof estimate --out`).");

  py::class_<Model>(m, "Model", "A trained network: NARX (`roadprof train`) or a field model.")
      .def_property_readonly("kind",
                             [](const Model& mo) {
                               return std::holds_alternative<nn::NarxModel>(mo.model) ? "narx"
                                                                                      : "field";
                             })
      .def_readonly("source", &Model::source)
      .def_property_readonly("sample_rate_hz",
                             [](const Model& mo) {
                               const auto* n = std::get_if<nn::NarxModel>(&mo.model);
                               return n ? n->sample_rate_hz : 0.0;
                             })
      .def("__repr__", [](const Model& mo) {
        return std::string("<roadprof.Model ") +
               (std::holds_alternative<nn::NarxModel>(mo.model) ? "narx" : "field") + " " +
               mo.source + ">";
      });
  m.def("load_model", &LoadModel, "path"_a,
        "A model file: a NARX network from `roadprof train` or a field study's field model.");

  m.def("simulate", &Simulate, "road"_a, "vehicle"_a = py::none(), py::kw_only(),
        "speed_m_per_s"_a = 30.0, "rate_hz"_a = 200.0, "seed"_a = 1, "noise_rms_m_per_s2"_a = 0.0,
        "noise_rms_rad_per_s2"_a = -1.0, "start_m"_a = py::none(), "duration_s"_a = 0.0,
        "max_step_s"_a = 1.25e-3,
        "Drives the vehicle (None: the jeep) over the road (`roadprof simulate`): the seven "
        "accelerations and the true road under each wheel at rate_hz. speed_m_per_s a number "
        "or an (x_m, speed_m_per_s) pair of arrays (a speed profile over the front axle's "
        "distance); noise seeded by seed (noise_rms_rad_per_s2 < 0: the same number as "
        "noise_rms_m_per_s2); start_m None: road start + wheelbase; duration_s 0: to the road's "
        "end.");
  m.def("estimate_kalman", &EstimateKalman, "run"_a, "vehicle"_a = py::none(), py::kw_only(),
        "iso_class"_a = py::none(), "gd_n0_m3"_a = py::none(), "speed_m_per_s"_a = py::none(),
        "noise_rms_m_per_s2"_a = py::none(),
        "Road profiles from the run's accelerations alone by the Kalman filter + RTS smoother "
        "on the vehicle's ride model (`roadprof estimate --method kalman`). The road prior's "
        "roughness from iso_class or gd_n0_m3 (default class E); speed_m_per_s None: the run's "
        "speed_m_per_s or x_m; noise_rms_m_per_s2 a number or 'auto'. Other keywords are the "
        "command's flags with '_' (low_cutoff, high_cutoff, airborne_inflate, ...).");
  m.def("estimate", &EstimateNarx, "run"_a, "model"_a, py::kw_only(), "open_loop"_a = false,
        "Road profiles from the run's accelerations by a trained network (`roadprof estimate "
        "--model`), in closed loop (its own estimates fed back); open_loop True feeds back the "
        "run's TRUE road_* columns (a diagnostic, not an estimate).");
  m.def("evaluate", &Evaluate, "run"_a, "estimate"_a, py::kw_only(),
        "band"_a = std::pair<double, double>(0.1, 1.0), "skip_m"_a = 0.0, "segment"_a = 0,
        "Scores an estimate against the run it came from (`roadprof evaluate`): a dict of the "
        "metrics `evaluate --json` writes (per wheel: correlations in time and of the PSD over "
        "band, RMS errors, ISO classes, IRI; and their means). skip_m: start-up transient "
        "dropped, m; segment: Welch segment length (0: from the data).");
}

}  // namespace roadprof::python
