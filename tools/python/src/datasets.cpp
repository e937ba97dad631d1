// Datasets: io::openDataset (every kind the CLI registers) as a lazy, indexable object whose
// frames are NumPy float32 depth images in metres (zero-copy views of the loaded frame).
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "py_dataset.hpp"

namespace probgrasp::python {

PyDataset::PyDataset(const std::string& text) : spec(io::parseDatasetSpec(text)) {
  py::gil_scoped_release release;
  seq = io::openDataset(spec);
}

std::shared_ptr<DepthFrame> PyDataset::frame(long long i) const {
  const long long n = static_cast<long long>(seq->size());
  if (i < 0) i += n;
  if (i < 0 || i >= n)
    throw py::index_error("frame index " + std::to_string(i) + " outside 0.." + std::to_string(n - 1));
  py::gil_scoped_release release;
  return std::make_shared<DepthFrame>(seq->frame(static_cast<size_t>(i)));
}

py::dict intrinsicsDict(const Intrinsics& k) { return toPython(toJson(k)); }

namespace {

nlohmann::json metadataJson(const SequenceMetadata& md) {
  nlohmann::json j = {
      {"spec", md.spec}, {"kind", md.kind}, {"name", md.name}, {"sensor", md.sensor}, {"category", md.category}};
  j["extra"] = md.extra;
  return j;
}

py::array frameDepth(py::object self) {
  auto& f = self.cast<DepthFrame&>();
  const py::ssize_t h = f.depth.height(), w = f.depth.width();
  // A view of the frame's pixels; the frame object is the array's base (kept alive by it).
  return py::array_t<float>({h, w}, {w * py::ssize_t(sizeof(float)), py::ssize_t(sizeof(float))}, f.depth.data(), self);
}

}  // namespace

void bindDatasets(py::module_& m) {
  py::class_<DepthFrame, std::shared_ptr<DepthFrame>>(m, "Frame", "One depth frame with its camera pose")
      .def_readonly("index", &DepthFrame::index)
      .def_readonly("timestamp_s", &DepthFrame::timestamp_s, "Sequence time [s]")
      .def_readonly("source", &DepthFrame::source, "File or topic the frame came from")
      .def_property_readonly("depth", &frameDepth,
                             "Depth along the optical axis [m], float32 (height, width), 0 = invalid (a view: no copy)")
      .def_property_readonly(
          "T_W_C", [](const DepthFrame& f) { return matrixToNumpy(f.T_W_C.matrix()); },
          "Camera in world, 4x4 float64 [m]")
      .def_property_readonly(
          "colour",
          [](py::object self) -> py::object {
            auto& f = self.cast<DepthFrame&>();
            if (!f.colour) return py::none();
            const py::ssize_t h = f.colour->height(), w = f.colour->width();
            return py::array_t<std::uint8_t>({h, w, py::ssize_t(3)}, {w * 3, py::ssize_t(3), py::ssize_t(1)},
                                             reinterpret_cast<const std::uint8_t*>(f.colour->data()), self);
          },
          "Registered colour, uint8 (height, width, 3), or None");

  py::class_<PyDataset, std::shared_ptr<PyDataset>>(
      m, "Dataset", "A lazily loaded depth sequence (open_dataset); frames load on access")
      .def("__len__", [](const PyDataset& d) { return d.seq->size(); })
      .def("__getitem__", &PyDataset::frame, py::arg("index"), "Frame i (negative counts from the end); loads it")
      .def_property_readonly(
          "spec", [](const PyDataset& d) { return d.spec.canonical(); }, "The canonical spec")
      .def_property_readonly(
          "intrinsics", [](const PyDataset& d) { return intrinsicsDict(d.seq->intrinsics()); },
          "width, height [px], fx, fy, cx, cy [px], depth_unit_m")
      .def_property_readonly(
          "K", [](const PyDataset& d) { return matrixToNumpy(d.seq->intrinsics().K()); }, "The 3x3 camera matrix [px]")
      .def_property_readonly(
          "metadata", [](const PyDataset& d) { return toPython(metadataJson(d.seq->metadata())); },
          "spec, kind, name, sensor, category, extra (reader-specific facts)")
      .def_property_readonly(
          "poses",
          [](const PyDataset& d) {
            const size_t n = d.seq->size();
            py::array_t<double> a({py::ssize_t(n), py::ssize_t(4), py::ssize_t(4)});
            auto r = a.mutable_unchecked<3>();
            for (size_t i = 0; i < n; ++i) {
              Eigen::Matrix4d T;
              {
                py::gil_scoped_release release;
                T = d.seq->frame(i).T_W_C.matrix();
              }
              for (int x = 0; x < 4; ++x)
                for (int y = 0; y < 4; ++y) r(i, x, y) = T(x, y);
            }
            return a;
          },
          "Every frame's T_W_C, (n, 4, 4) float64 [m] (loads each frame)")
      .def(
          "info",
          [](const PyDataset& d) {
            nlohmann::json j;
            {
              py::gil_scoped_release release;
              j = describeSequence(*d.seq);
            }
            return toPython(j);
          },
          "The body of `probgrasp dataset info` (frames, intrinsics, pose bounds, objects)")
      .def("__repr__", [](const PyDataset& d) {
        return "<probgrasp.Dataset " + d.spec.canonical() + ", " + std::to_string(d.seq->size()) + " frames>";
      });

  m.def(
      "open_dataset", [](const std::string& spec) { return std::make_shared<PyDataset>(spec); }, py::arg("spec"),
      "Opens KIND:PATH[?k=v...] (robi:, dir:, bag:, synth:) as the CLI does");
}

}  // namespace probgrasp::python
