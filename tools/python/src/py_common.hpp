#pragma once
// Shared by the binding files: JSON <-> Python through the json module (the CLI's numbers,
// bit for bit: nlohmann writes the shortest round-trip form and Python reads it back
// exactly), zero-copy NumPy views of C++ buffers, and the per-area registration functions.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"

namespace probgrasp::python {
namespace py = pybind11;

inline py::object toPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// A Python dict / list / number as JSON (json.dumps; NaN refused since JSON has none).
inline nlohmann::json toJsonValue(const py::handle& o) {
  const std::string text =
      py::module_::import("json").attr("dumps")(o, py::arg("allow_nan") = false).cast<std::string>();
  return nlohmann::json::parse(text);
}

/// Takes ownership of `value` (moved to the heap) and returns a capsule that deletes it:
/// the base of arrays that view its memory.
template <typename T>
py::capsule ownerCapsule(T&& value, T** out) {
  auto* heap = new T(std::forward<T>(value));
  *out = heap;
  return py::capsule(heap, [](void* p) { delete static_cast<T*>(p); });
}

/// A float64 copy of an Eigen matrix (small fixed-size results: poses, Jacobians).
inline py::array_t<double> matrixToNumpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index k = 0; k < m.cols(); ++k) r(i, k) = m(i, k);
  return a;
}

inline py::array_t<double> vectorToNumpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

/// A matrix of the given shape from any array-like (float64 copy); throws UsageError
/// naming `field` for a wrong shape.
Eigen::MatrixXd numpyToMatrix(const py::handle& o, Eigen::Index rows, Eigen::Index cols, const std::string& field);
Eigen::VectorXd numpyToVector(const py::handle& o, const std::string& field, Eigen::Index expected = -1);

/// "a,b,c" with every digit of each double (the CLI parsers then read the same values).
std::string joinNumbers(const std::vector<double>& values);

void bindErrors(py::module_& m);
void bindDatasets(py::module_& m);
void bindFusion(py::module_& m);
void bindGrasps(py::module_& m);
void bindRobot(py::module_& m);

}  // namespace probgrasp::python
