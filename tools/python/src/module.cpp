// The `probgrasp` Python module: registration, errors (probgrasp::Error and its subclasses
// become Python exceptions with the same message) and the small conversions every area uses.
#include <cstdio>

#include <spdlog/spdlog.h>

#include "dataset_kinds.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/version.hpp"
#include "py_common.hpp"

namespace probgrasp::python {

Eigen::MatrixXd numpyToMatrix(const py::handle& o, Eigen::Index rows, Eigen::Index cols, const std::string& field) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols)
    throwUsageError(field, "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " array of numbers");
  Eigen::MatrixXd m(rows, cols);
  auto r = a.unchecked<2>();
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index k = 0; k < cols; ++k) m(i, k) = r(i, k);
  return m;
}

Eigen::VectorXd numpyToVector(const py::handle& o, const std::string& field, Eigen::Index expected) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || (expected >= 0 && a.shape(0) != expected))
    throwUsageError(
        field, expected >= 0 ? "expected " + std::to_string(expected) + " numbers" : "expected a 1-D array of numbers");
  Eigen::VectorXd v(a.shape(0));
  std::copy(a.data(), a.data() + a.shape(0), v.data());
  return v;
}

std::string joinNumbers(const std::vector<double>& values) {
  std::string s;
  char buf[40];
  for (size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%.17g", values[i]);
    s += (i ? "," : "") + std::string(buf);
  }
  return s;
}

void bindErrors(py::module_& m) {
  // One translator, most derived type first; DataError and UsageError derive from Error.
  // Leaked on purpose: the types must outlive the interpreter's teardown of this module.
  static auto& error = *new py::exception<Error>(m, "Error", PyExc_RuntimeError);
  static auto& data_error = *new py::exception<DataError>(m, "DataError", error.ptr());
  static auto& usage_error = *new py::exception<UsageError>(m, "UsageError", error.ptr());
  error.doc() = "Any probgrasp error; the message names the file (or input) and the field.";
  data_error.doc() = "Bad or unreadable data, or a failed computation (the CLI's exit 1).";
  usage_error.doc() = "A bad argument value or an impossible parameter combination (the CLI's exit 2).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UsageError& e) {
      PyErr_SetString(usage_error.ptr(), e.what());
    } catch (const DataError& e) {
      PyErr_SetString(data_error.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
}

}  // namespace probgrasp::python

PYBIND11_MODULE(probgrasp, m) {
  using namespace probgrasp;
  namespace py = pybind11;
  m.doc() = "probgrasp: probabilistic TSDF fusion and assistive 6-DOF grasping (NumPy bindings of the C++ libraries)";
  m.attr("__version__") = kVersion;
  // As the CLI: warnings on stderr, no progress bars (Python callers are rarely TTY users of ours).
  spdlog::set_level(spdlog::level::warn);
  Progress::setEnabled(false);
  cli::registerDatasetKinds();
  m.def("set_threads", &setThreadCount, py::arg("threads"),
        "Worker threads of the parallel loops (0 = all cores), as --threads");
  m.def("config_dir", &cli::configDir,
        "The configs/ folder used for defaults (as the CLI: $PROBGRASP_CONFIG_DIR first)");
  python::bindErrors(m);
  python::bindDatasets(m);
  python::bindFusion(m);
  python::bindGrasps(m);
  python::bindRobot(m);
}
