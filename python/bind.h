#pragma once
// What the binding files of the Python module share: the Python types that
// hold library values (a road, a vehicle, a run, an estimate, a model) and
// the helpers that turn library errors and options into Python's.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>

#include "roadprof/common/error.h"
#include "roadprof/common/types.h"
#include "roadprof/field/field_model.h"
#include "roadprof/io/csv.h"
#include "roadprof/nn/narx.h"
#include "roadprof/road/profile.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::python {

namespace py = pybind11;

// A vehicle and where it came from ("built-in" or the TOML path).
struct Vehicle {
  vehicle::VehicleParams params;
  std::string source;
};

// A run: its columns as the run file has them (t_s, x_m, speed_m_per_s,
// acc_*, road_*), checked by the run file's reader when made.
struct Run {
  io::CsvTable table;
};

// A trained network: a NARX model or a field model.
struct Model {
  std::variant<nn::NarxModel, field::FieldModel> model;
  std::string source;
};

// Runs `f` without the GIL (other Python threads run meanwhile), then
// raises KeyboardInterrupt if Ctrl-C came during the call. The library has
// no cancel hook, so a call runs to its end before the interrupt is seen.
template <class F>
auto WithoutGil(F&& f) {
  auto result = [&] {
    py::gil_scoped_release release;
    return f();
  }();
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  return result;
}

// Re-raises an InputError of an argument (no file) whose field is a
// library key under the Python keyword's name (`names`: key -> keyword), as
// the CLI names its flags; a file's errors pass unchanged.
template <class F>
auto RenamingFields(const std::map<std::string, std::string>& names, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    const auto it = names.find(e.where().field);
    if (it == names.end() || !e.where().file.empty()) throw;
    InputLocation where = e.where();
    where.field = it->second;
    throw InputError(where, e.bare_message());
  }
}

// Keyword arguments as a JSON object, for an options struct's field list
// (io::ReadJsonFields: unknown keys refused, ranges checked, errors naming
// `source` and the key).
nlohmann::json KwargsJson(const py::kwargs& kwargs);

// A 1-D float64 array as a Vec (copied); `name` in the error when it is not one.
Vec ToVec(const py::handle& array, const std::string& name);

// A table of columns in memory (names in order); `source` names it in errors.
io::CsvTable TableOf(const std::vector<std::pair<std::string, Vec>>& columns,
                     const std::string& source);
// Its columns as a dict of numpy arrays, in order.
py::dict ColumnsDict(const std::vector<std::string>& names, const Mat& data);
// A pandas DataFrame of the columns (pandas imported only here).
py::object ToPandas(const py::dict& columns);
// The (name, column) pairs of a DataFrame or a mapping of arrays.
std::vector<std::pair<std::string, Vec>> ColumnsOf(const py::handle& frame_or_dict);

// JSON as Python objects (dicts, lists, floats).
py::object JsonToPython(const nlohmann::json& j);

void BindRoad(py::module_& m);
void BindRun(py::module_& m);

}  // namespace roadprof::python
