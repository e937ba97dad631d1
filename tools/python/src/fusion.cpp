// Fusion: `fuse` resolves its parameters exactly as `probgrasp fuse` (configs/fusion, the
// dataset's sensor, --config, the keywords as the flags) and returns a Volume whose
// channels are dense NumPy arrays; extraction, ray casting, meshes and files as the CLI's.
#include <optional>

#include <pybind11/stl.h>

#include "fuse_exports.hpp"
#include "fuse_options.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/dense_grid.hpp"
#include "probgrasp/fusion/mesh.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "py_dataset.hpp"
#include "py_volume.hpp"
#include "volume_inputs.hpp"

namespace probgrasp::python {
namespace {

/// A float32 array of `shape` that owns `values` (moved: no copy).
py::array ownedFloatArray(std::vector<float>&& values, const std::vector<py::ssize_t>& shape) {
  std::vector<float>* heap = nullptr;
  py::capsule base = ownerCapsule(std::move(values), &heap);
  return py::array_t<float>(shape, heap->data(), base);
}

py::array denseArray(const PyVolume& v, int c) {
  std::vector<float> values;
  {
    py::gil_scoped_release release;
    values = fusion::denseChannel(v.vol(), c);
  }
  const Eigen::Vector3i n = v.vol().voxelDims();
  return ownedFloatArray(std::move(values), {n.x(), n.y(), n.z()});
}

std::optional<Eigen::AlignedBox3d> optionalBox(const py::object& o, const std::string& field) {
  if (o.is_none()) return std::nullopt;
  const Eigen::VectorXd b = numpyToVector(o, field, 6);
  if ((b.tail<3>().array() <= b.head<3>().array()).any()) throwUsageError(field, "x1,y1,z1 must exceed x0,y0,z0");
  return Eigen::AlignedBox3d(b.head<3>(), b.tail<3>());
}

/// Surface points as zero-copy strided views into one owned vector (SurfacePoint is 10
/// packed floats: position, normal, sigma, weight, w1, w2).
py::dict surfaceDict(std::vector<fusion::SurfacePoint>&& points) {
  static_assert(sizeof(fusion::SurfacePoint) == 10 * sizeof(float), "SurfacePoint is not packed floats");
  std::vector<fusion::SurfacePoint>* heap = nullptr;
  py::capsule base = ownerCapsule(std::move(points), &heap);
  const auto n = static_cast<py::ssize_t>(heap->size());
  const py::ssize_t stride = sizeof(fusion::SurfacePoint), f = sizeof(float);
  auto* first = heap->empty() ? nullptr : reinterpret_cast<float*>(heap->data());
  static std::vector<fusion::SurfacePoint> none(1);
  if (!first) first = reinterpret_cast<float*>(none.data());
  py::dict d;
  d["points"] = py::array_t<float>({n, py::ssize_t(3)}, {stride, f}, first, base);
  d["normals"] = py::array_t<float>({n, py::ssize_t(3)}, {stride, f}, first + 3, base);
  d["sigma"] = py::array_t<float>({n}, {stride}, first + 6, base);
  d["weight"] = py::array_t<float>({n}, {stride}, first + 7, base);
  return d;
}

Intrinsics intrinsicsArg(const py::object& K, const std::optional<int>& width, const std::optional<int>& height) {
  if (py::isinstance<py::dict>(K)) {
    return intrinsicsFromJson(toJsonValue(K), "intrinsics");
  }
  const Eigen::MatrixXd M = numpyToMatrix(K, 3, 3, "K");
  if (!width || !height) throwUsageError("width, height", "give the image size with a 3x3 K [px]");
  Intrinsics k;
  k.width = *width;
  k.height = *height;
  k.fx = M(0, 0);
  k.fy = M(1, 1);
  k.cx = M(0, 2);
  k.cy = M(1, 2);
  k.validate("K");
  return k;
}

Transform poseArg(const py::handle& T, const std::string& field) {
  return makeRigidTransform(Eigen::Matrix4d(numpyToMatrix(T, 4, 4, field)), field, "");
}

/// Frames given as a list of Frame objects or (depth [m] HxW, T_W_C 4x4) pairs.
std::unique_ptr<Sequence> framesSequence(const py::sequence& frames, const py::object& intrinsics) {
  if (intrinsics.is_none())
    throwUsageError("intrinsics", "fusing a list of frames needs intrinsics= (dict or Dataset.intrinsics)");
  const Intrinsics k = intrinsicsFromJson(toJsonValue(intrinsics), "intrinsics");
  std::vector<DepthFrame> list;
  for (size_t i = 0; i < frames.size(); ++i) {
    const py::object item = frames[i];
    if (py::isinstance<DepthFrame>(item)) {
      list.push_back(item.cast<DepthFrame>());
      continue;
    }
    const std::string where = "frames[" + std::to_string(i) + "]";
    const auto pair = item.cast<py::sequence>();
    if (pair.size() != 2) throwUsageError(where, "expected a Frame or a (depth, T_W_C) pair");
    auto depth = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(pair[0]);
    if (!depth || depth.ndim() != 2 || depth.shape(0) != k.height || depth.shape(1) != k.width)
      throwUsageError(where + ".depth", "expected a (" + std::to_string(k.height) + ", " + std::to_string(k.width) +
                                            ") array of depths [m]");
    DepthFrame f;
    f.index = static_cast<int>(i);
    f.depth = DepthImage(k.width, k.height);
    std::copy(depth.data(), depth.data() + depth.size(), f.depth.data());
    f.T_W_C = poseArg(pair[1], where + ".T_W_C");
    f.source = where;
    list.push_back(std::move(f));
  }
  SequenceMetadata md;
  md.spec = "python:frames";
  md.kind = "python";
  md.name = "frames";
  return std::make_unique<InMemorySequence>(md, k, std::move(list));
}

std::shared_ptr<PyVolume> fuse(const py::object& source, const std::string& variant, std::optional<double> voxel_size,
                               std::optional<double> truncation, const py::object& bounds, const std::string& sensor,
                               std::optional<double> memory_limit_gb, const std::string& refine_poses,
                               std::optional<std::pair<size_t, size_t>> frames, const std::string& config,
                               const py::object& intrinsics) {
  std::shared_ptr<PyDataset> dataset;
  std::unique_ptr<Sequence> in_memory;
  io::DatasetSpec spec;
  if (py::isinstance<py::str>(source)) {
    dataset = std::make_shared<PyDataset>(source.cast<std::string>());
  } else if (py::isinstance<PyDataset>(source)) {
    dataset = source.cast<std::shared_ptr<PyDataset>>();
  } else if (py::isinstance<py::sequence>(source)) {
    in_memory = framesSequence(source.cast<py::sequence>(), intrinsics);
    spec.kind = "python";
    spec.path = "frames";
    spec.text = "python:frames";
  } else {
    throwUsageError("source", "expected a dataset spec, a Dataset or a list of frames");
  }
  if (dataset) spec = dataset->spec;
  const Sequence& seq = dataset ? *dataset->seq : *in_memory;

  cli::FusionCliOptions o;
  o.variant = variant;
  o.voxel_size = voxel_size;
  o.truncation = truncation;
  o.memory_limit_gb = memory_limit_gb;
  o.sensor = sensor;
  o.refine_poses = refine_poses;
  if (py::isinstance<py::str>(bounds))
    o.bounds = bounds.cast<std::string>();
  else if (!bounds.is_none()) {
    const Eigen::VectorXd b = numpyToVector(bounds, "--bounds", 6);
    o.bounds = joinNumbers(std::vector<double>(b.data(), b.data() + 6));
  }
  if (!o.refine_poses.empty() && o.refine_poses != "none" && o.refine_poses != "icp")
    throwUsageError("--refine-poses", "'" + o.refine_poses + "': expected none or icp");
  cli::GlobalOptions g;  // as the CLI's --config
  g.config_path = config;
  auto v = std::make_shared<PyVolume>();
  v->params = cli::resolveFusionParams(spec, seq, o, g);
  const std::string bounds_source = cli::applyDatasetWorkspace(v->params, seq, o);
  const auto noise = sensor::resolveNoiseModel(v->params.sensor, cli::configDir());
  const size_t first = frames ? frames->first : 0, last = frames ? frames->second : static_cast<size_t>(-1);
  fusion::FusionResult r;
  {
    py::gil_scoped_release release;
    r = fusion::fuseSequence(seq, v->params, *noise, nullptr, first, last);
  }
  v->integrator = std::move(r.integrator);
  v->params = v->integrator->params();
  v->source = spec.text.empty() ? spec.canonical() : spec.text;
  v->info["dataset"] = dataset ? spec.canonical() : "python:frames";
  v->info["bounds_source"] = bounds_source.empty() ? "auto" : bounds_source;
  v->info["noise_model"] = {{"name", noise->name()}, {"parameters", noise->parameters()}};
  v->info["frames"] = {
      {"first", first}, {"last", std::min(last, seq.size())}, {"fused", r.frames_fused}, {"sequence_size", seq.size()}};
  nlohmann::json pc = nlohmann::json::array();
  for (const auto& c : r.pose_corrections) pc.push_back(c.toJson());
  if (v->params.refine_poses != fusion::PoseRefinement::None) v->info["pose_corrections"] = pc;
  return v;
}

std::shared_ptr<PyVolume> loadVolume(const std::string& path, double memory_limit_gb) {
  auto v = std::make_shared<PyVolume>();
  {
    py::gil_scoped_release release;
    if (!std::filesystem::exists(path)) throwDataError(path, "", "volume file not found");
    v->owned = fusion::loadVolume(path, memory_limit_gb * double(1ull << 30));
  }
  v->params = cli::fusionParamsOf(*v->owned, path);
  v->source = path;
  return v;
}

}  // namespace

void bindFusion(py::module_& m) {
  py::class_<PyVolume, std::shared_ptr<PyVolume>>(
      m, "Volume",
      "A fused TSDF volume. Dense channels are (nx, ny, nz) float32 arrays indexed [i, j, k] (x slowest); voxel "
      "(i, j, k) has its centre at origin + (ijk + 0.5) * voxel_size [m].")
      .def_property_readonly(
          "mu", [](const PyVolume& v) { return denseArray(v, 0); },
          "Normalized signed distance (units of the truncation xi); NaN = known free")
      .def_property_readonly(
          "W", [](const PyVolume& v) { return denseArray(v, 1); }, "Accumulated weight (0 = unknown)")
      .def_property_readonly(
          "tau_sq",
          [](const PyVolume& v) -> py::object {
            if (v.vol().channels() < 3) return py::none();
            return denseArray(v, 2);
          },
          "tau^2 (proposed only, normalized units), else None")
      .def_property_readonly(
          "v",
          [](const PyVolume& v) -> py::object {
            if (v.vol().channels() < 4) return py::none();
            return denseArray(v, 3);
          },
          "v (proposed only), else None")
      .def_property_readonly(
          "sigma",
          [](const PyVolume& v) {
            std::vector<float> s;
            {
              py::gil_scoped_release release;
              s = fusion::sigmaFromWeights(fusion::denseChannel(v.vol(), 1));
            }
            const Eigen::Vector3i n = v.vol().voxelDims();
            return ownedFloatArray(std::move(s), {n.x(), n.y(), n.z()});
          },
          "sqrt(1/W) per voxel (note 5; xi units for the TSDF variants), inf where W = 0")
      .def_property_readonly("shape",
                             [](const PyVolume& v) {
                               const Eigen::Vector3i n = v.vol().voxelDims();
                               return py::make_tuple(n.x(), n.y(), n.z());
                             })
      .def_property_readonly(
          "voxel_size", [](const PyVolume& v) { return v.vol().voxelSize(); }, "Voxel edge [m]")
      .def_property_readonly(
          "truncation", [](const PyVolume& v) { return v.vol().truncation(); }, "xi [m]")
      .def_property_readonly(
          "origin", [](const PyVolume& v) { return vectorToNumpy(v.vol().origin()); }, "Min corner of the grid [m]")
      .def_property_readonly(
          "box",
          [](const PyVolume& v) {
            const Eigen::AlignedBox3d b = v.vol().box();
            Eigen::MatrixXd M(2, 3);
            M.row(0) = b.min().transpose();
            M.row(1) = b.max().transpose();
            return matrixToNumpy(M);
          },
          "(2, 3): min and max corner [m] (the requested box extended to whole blocks)")
      .def_property_readonly("variant", [](const PyVolume& v) { return fusion::variantName(v.params.variant); })
      .def_property_readonly(
          "parameters", [](const PyVolume& v) { return toPython(v.params.toJson()); },
          "The resolved fusion parameters (the CLI's `parameters`)")
      .def_property_readonly("metadata", [](const PyVolume& v) { return toPython(v.vol().metadata); })
      .def_property_readonly(
          "info", [](const PyVolume& v) { return toPython(v.info); },
          "From fuse: dataset, bounds_source, noise_model, frames (as the CLI's JSON)")
      .def_property_readonly(
          "memory_bytes",
          [](const PyVolume& v) { return v.integrator ? v.integrator->memoryBytes() : v.vol().memoryBytes(); },
          "Bytes held (the CLI's memory.bytes)")
      .def_property_readonly(
          "allocated_voxels",
          [](const PyVolume& v) { return v.integrator ? v.integrator->allocatedVoxels() : v.vol().allocatedVoxels(); })
      .def(
          "extract",
          [](const PyVolume& v, bool apply_threshold, const py::object& crop) {
            fusion::ExtractionParams ep;
            ep.apply_threshold = apply_threshold;
            ep.crop = optionalBox(crop, "crop");
            std::vector<fusion::SurfacePoint> pts;
            {
              py::gil_scoped_release release;
              pts = v.integrator ? v.integrator->extractSurface(ep)
                                 : fusion::extractSurface(v.vol(), v.params.variant, v.params, ep);
            }
            return surfaceDict(std::move(pts));
          },
          py::arg("apply_threshold") = true, py::arg("crop") = py::none(),
          "Surface points (eq 53-54): dict of points (n, 3) [m], normals (n, 3), sigma (n,), weight (n,), float32 "
          "views of one buffer; the same points as `fuse --out-cloud`")
      .def(
          "mesh",
          [](const PyVolume& v) {
            fusion::MeshResult r;
            {
              py::gil_scoped_release release;
              r = fusion::extractMesh(v.vol(), v.params, {});
            }
            const auto nv = static_cast<py::ssize_t>(r.mesh.vertices.size()),
                       nt = static_cast<py::ssize_t>(r.mesh.triangles.size());
            py::array_t<float> verts({nv, py::ssize_t(3)}), normals({nv, py::ssize_t(3)});
            py::array_t<int> tris({nt, py::ssize_t(3)});
            for (py::ssize_t i = 0; i < nv; ++i)
              for (int c = 0; c < 3; ++c) {
                verts.mutable_at(i, c) = r.mesh.vertices[size_t(i)][c];
                normals.mutable_at(i, c) = r.normals.size() == size_t(nv) ? r.normals[size_t(i)][c] : 0.f;
              }
            for (py::ssize_t i = 0; i < nt; ++i)
              for (int c = 0; c < 3; ++c) tris.mutable_at(i, c) = r.mesh.triangles[size_t(i)][c];
            py::dict d;
            d["vertices"] = verts;
            d["triangles"] = tris;
            d["normals"] = normals;
            return d;
          },
          "Marching-cubes mesh (as `fuse --out-mesh`): vertices (n, 3) [m], triangles (m, 3) int32, normals (n, 3)")
      .def(
          "raycast",
          [](const PyVolume& v, const py::object& K, const py::object& T_W_C, std::optional<int> width,
             std::optional<int> height, double min_depth_m, double max_depth_m, double min_weight, double step_voxels) {
            const Intrinsics k = intrinsicsArg(K, width, height);
            const Transform T = poseArg(T_W_C, "T_W_C");
            fusion::RaycastParams p;
            p.min_depth_m = min_depth_m;
            p.max_depth_m = max_depth_m;
            p.min_weight = min_weight;
            p.step_voxels = step_voxels;
            fusion::RaycastResult r;
            {
              py::gil_scoped_release release;
              r = fusion::raycast(v.vol(), k, T, p);
            }
            const py::ssize_t h = k.height, w = k.width;
            py::array depth = ownedFloatArray(std::move(r.depth.pixels()), {h, w});
            static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "Vector3f is not 3 packed floats");
            std::vector<Eigen::Vector3f>* heap = nullptr;
            py::capsule base = ownerCapsule(std::move(r.normals.pixels()), &heap);
            py::array normals =
                py::array_t<float>({h, w, py::ssize_t(3)}, reinterpret_cast<float*>(heap->data()), base);
            return py::make_tuple(depth, normals);
          },
          py::arg("K"), py::arg("T_W_C"), py::arg("width") = py::none(), py::arg("height") = py::none(),
          py::arg("min_depth_m") = 0.05, py::arg("max_depth_m") = 3.0, py::arg("min_weight") = 0.0,
          py::arg("step_voxels") = 0.5,
          "Renders (depth [m] (h, w) float32, 0 = no hit; normals (h, w, 3) in the camera frame) as `probgrasp "
          "raycast`. K: an intrinsics dict, or a 3x3 matrix [px] with width and height")
      .def(
          "save",
          [](const PyVolume& v, const std::string& path) {
            py::gil_scoped_release release;
            fusion::saveVolume(v.vol(), path);
          },
          py::arg("path"), "Writes the .pgv volume file (as `fuse --out-volume`), atomically")
      .def(
          "save_npz",
          [](const PyVolume& v, const std::string& path) {
            py::gil_scoped_release release;
            cli::writeVolumeNpz(path, v.vol());
          },
          py::arg("path"), "Writes the dense grid as .npz (as `fuse --out-npz`)")
      .def(
          "save_cloud",
          [](const PyVolume& v, const std::string& path, bool ascii) {
            py::gil_scoped_release release;
            const auto pts = v.integrator ? v.integrator->extractSurface({})
                                          : fusion::extractSurface(v.vol(), v.params.variant, v.params, {});
            return cli::writeSurfaceCloud(path, pts, ascii);
          },
          py::arg("path"), py::arg("ascii") = false, "Surface points as PLY or (.pcd) PCD, as `fuse --out-cloud`")
      .def(
          "save_mesh",
          [](const PyVolume& v, const std::string& path, bool ascii) {
            py::gil_scoped_release release;
            return cli::writeMesh(path, fusion::extractMesh(v.vol(), v.params, {}), ascii);
          },
          py::arg("path"), py::arg("ascii") = false, "Mesh as PLY or (.obj) OBJ, as `fuse --out-mesh`")
      .def("__repr__", [](const PyVolume& v) {
        const Eigen::Vector3i n = v.vol().voxelDims();
        return "<probgrasp.Volume " + fusion::variantName(v.params.variant) + " " + std::to_string(n.x()) + "x" +
               std::to_string(n.y()) + "x" + std::to_string(n.z()) + " voxels of " +
               std::to_string(v.vol().voxelSize()) + " m>";
      });

  m.def("fuse", &fuse, py::arg("source"), py::kw_only(), py::arg("variant") = "proposed",
        py::arg("voxel_size") = py::none(), py::arg("truncation") = py::none(), py::arg("bounds") = py::none(),
        py::arg("sensor") = "", py::arg("memory_limit_gb") = py::none(), py::arg("refine_poses") = "",
        py::arg("frames") = py::none(), py::arg("config") = "", py::arg("intrinsics") = py::none(),
        "Fuses a dataset spec, a Dataset, or a list of Frames / (depth, T_W_C) pairs (with intrinsics=) as `probgrasp "
        "fuse`: variant (proposed | sensor-model | bylow-exp | bylow-lin | bylow-const | traditional | open3d | "
        "open3d-scalable), voxel_size [m], truncation [m], bounds ('auto' or x0,y0,z0,x1,y1,z1 [m]), sensor, "
        "memory_limit_gb [GiB], refine_poses (none | icp), frames (first, last), config (a --config YAML). Defaults "
        "as the CLI's; errors name the matching flag (--voxel-size ...).");
  m.def("load_volume", &loadVolume, py::arg("path"), py::arg("memory_limit_gb") = 64.0,
        "Reads a .pgv volume file (fuse --out-volume / Volume.save)");
}

}  // namespace probgrasp::python
