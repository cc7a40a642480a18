// The Python module roadprof._roadprof (imported as `roadprof`): the
// library's own functions over numpy arrays, nothing computed here. Bad
// input raises ValueError with the library's located message (file:line:
// field, as the CLI prints it), every other roadprof error RuntimeError.
#include <pybind11/numpy.h>

#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "python/bind.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/version.h"

namespace roadprof::python {

nlohmann::json KwargsJson(const py::kwargs& kwargs) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    if (py::isinstance<py::bool_>(value))
      j[k] = value.cast<bool>();
    else if (py::isinstance<py::int_>(value))
      j[k] = value.cast<long long>();
    else if (py::isinstance<py::float_>(value))
      j[k] = value.cast<double>();
    else if (py::isinstance<py::str>(value))
      j[k] = value.cast<std::string>();
    else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& x : value) {
        if (py::isinstance<py::int_>(x) && !py::isinstance<py::bool_>(x))
          a.push_back(x.cast<long long>());
        else if (py::isinstance<py::float_>(x))
          a.push_back(x.cast<double>());
        else
          a.push_back(py::str(x).cast<std::string>());
      }
      j[k] = a;
    } else {
      throw InputError({"", 0, k}, "expected a number, a string, a bool or a list");
    }
  }
  return j;
}

Vec ToVec(const py::handle& array, const std::string& name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1)
    throw InputError({"", 0, name}, "expected a one-dimensional array of numbers");
  Vec v(a.shape(0));
  const double* p = a.data();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(p[i]))
      throw InputError({"", 0, name}, "element " + std::to_string(i) + " is not a finite number");
    v[i] = p[i];
  }
  return v;
}

io::CsvTable TableOf(const std::vector<std::pair<std::string, Vec>>& columns,
                     const std::string& source) {
  io::CsvTable t;
  t.source = source;
  if (columns.empty()) throw InputError({source, 0, ""}, "has no columns");
  const Eigen::Index n = columns.front().second.size();
  t.data.resize(n, static_cast<Eigen::Index>(columns.size()));
  for (size_t c = 0; c < columns.size(); ++c) {
    const auto& [name, v] = columns[c];
    if (v.size() != n)
      throw InputError({source, 0, name}, "has " + std::to_string(v.size()) + " rows, column " +
                                              columns.front().first + " " + std::to_string(n));
    for (const auto& other : t.names)
      if (other == name) throw InputError({source, 0, name}, "is given twice");
    t.names.push_back(name);
    t.data.col(static_cast<Eigen::Index>(c)) = v;
  }
  return t;
}

py::dict ColumnsDict(const std::vector<std::string>& names, const Mat& data) {
  py::dict d;
  for (size_t c = 0; c < names.size(); ++c)
    d[py::str(names[c])] = py::cast(Vec(data.col(static_cast<Eigen::Index>(c))));
  return d;
}

py::object ToPandas(const py::dict& columns) {
  return py::module_::import("pandas").attr("DataFrame")(columns);
}

std::vector<std::pair<std::string, Vec>> ColumnsOf(const py::handle& frame_or_dict) {
  std::vector<std::pair<std::string, Vec>> out;
  // A DataFrame iterates over its column names, as a dict over its keys.
  for (const auto& key : frame_or_dict) {
    const std::string name = py::str(key);
    const py::object column = frame_or_dict[key];
    out.emplace_back(name, ToVec(column, name));
  }
  return out;
}

py::object JsonToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

namespace {

void TranslateErrors(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const ComputationError& e) {
    PyErr_SetString(PyExc_RuntimeError, ("failed: " + std::string(e.what())).c_str());
  } catch (const InternalError& e) {
    PyErr_SetString(PyExc_RuntimeError, ("internal error: " + std::string(e.what())).c_str());
  }
}

}  // namespace

}  // namespace roadprof::python

PYBIND11_MODULE(_roadprof, m) {
  namespace rp = roadprof::python;
  m.doc() =
      "roadprof: road profiles from vehicle accelerations (the C++ library, over numpy arrays).";
  m.attr("__version__") = roadprof::kVersion;
  pybind11::register_exception_translator(&rp::TranslateErrors);
  rp::BindRoad(m);
  rp::BindRun(m);
}
