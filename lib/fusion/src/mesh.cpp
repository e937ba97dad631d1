// Marching cubes via VTK (vtkFlyingEdges3D) over the dense-ified allocated blocks.
#include "probgrasp/fusion/mesh.hpp"

#include <cmath>

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion {

MeshResult extractMesh(const TsdfVolume& vol, const FusionParams& params, const ExtractionParams& p) {
  MeshResult out;
  if (vol.blockCount() == 0) return out;
  double w_min = 0;
  bool strict = true;
  if (p.apply_threshold) {
    if (usesSigmaThreshold(params.variant)) {
      const double s = params.sigma_threshold;
      w_min = s > 0 ? 1.0 / (s * s) : INFINITY;
    } else {
      w_min = params.weight_threshold;
      strict = false;
    }
  }
  Eigen::Vector3i lo = vol.blockDims(), hi = Eigen::Vector3i::Constant(-1);
  for (size_t id = 0; id < vol.blockCount(); ++id) {
    lo = lo.cwiseMin(vol.blockCoord(static_cast<int32_t>(id)));
    hi = hi.cwiseMax(vol.blockCoord(static_cast<int32_t>(id)));
  }
  const Eigen::Vector3i n = (hi - lo + Eigen::Vector3i::Ones()) * kBlockSide;
  const double count = double(n.x()) * n.y() * n.z();
  if (count * 5 > params.memory_limit_bytes)
    throwDataError("fusion", "memory_limit_gb",
                   fmt::format("the dense mesh grid ({}x{}x{}) needs {:.2f} GB", n.x(), n.y(), n.z(), count * 5 / 1e9));
  const Eigen::Vector3i base = lo * kBlockSide;
  std::vector<unsigned char> valid(static_cast<size_t>(count), 0);
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(n.x(), n.y(), n.z());
  const Eigen::Vector3d o = vol.voxelCenter(base);
  image->SetOrigin(o.x(), o.y(), o.z());
  image->SetSpacing(vol.voxelSize(), vol.voxelSize(), vol.voxelSize());
  auto scalars = vtkSmartPointer<vtkFloatArray>::New();
  scalars->SetNumberOfTuples(static_cast<vtkIdType>(count));
  float* s = scalars->GetPointer(0);
  std::fill_n(s, static_cast<size_t>(count), 1.f);
  auto lin = [&](int x, int y, int z) { return static_cast<size_t>(x) + size_t(n.x()) * (y + size_t(n.y()) * z); };
  for (size_t id = 0; id < vol.blockCount(); ++id) {
    const Eigen::Vector3i b = vol.blockCoord(static_cast<int32_t>(id)) * kBlockSide - base;
    const float* mu = vol.channel(static_cast<int32_t>(id), 0);
    const float* W = vol.channel(static_cast<int32_t>(id), 1);
    for (int z = 0; z < kBlockSide; ++z)
      for (int y = 0; y < kBlockSide; ++y)
        for (int x = 0; x < kBlockSide; ++x) {
          const int off = voxelOffset(x, y, z);
          const bool ok = W[off] > 0 && std::isfinite(mu[off]) && (strict ? W[off] > w_min : W[off] >= w_min);
          const size_t i = lin(b.x() + x, b.y() + y, b.z() + z);
          if (ok) {
            s[i] = mu[off];
            valid[i] = 1;
          }
        }
  }
  scalars->SetName("mu");
  image->GetPointData()->SetScalars(scalars);
  auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  fe->SetInputData(image);
  fe->SetValue(0, 0.0);
  fe->ComputeNormalsOn();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  vtkPolyData* poly = fe->GetOutput();
  const vtkIdType np = poly->GetNumberOfPoints();
  vtkDataArray* normals = poly->GetPointData()->GetNormals();
  // Keep a vertex only when both voxels of its grid edge are valid.
  std::vector<int> remap(static_cast<size_t>(np), -1);
  std::vector<char> keep(static_cast<size_t>(np), 0);
  double agree = 0;  // sign of VTK's normals against the mu gradient
  for (vtkIdType i = 0; i < np; ++i) {
    double q[3];
    poly->GetPoint(i, q);
    Eigen::Vector3d g = (Eigen::Vector3d(q[0], q[1], q[2]) - o) / vol.voxelSize();
    int a0[3], a1[3];
    for (int a = 0; a < 3; ++a) {
      const double r = std::round(g[a]);
      if (std::abs(g[a] - r) < 1e-4) {
        a0[a] = a1[a] = static_cast<int>(r);
      } else {
        a0[a] = static_cast<int>(std::floor(g[a]));
        a1[a] = a0[a] + 1;
      }
    }
    bool ok = true;
    for (const int* c : {a0, a1}) {
      if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= n.x() || c[1] >= n.y() || c[2] >= n.z() ||
          !valid[lin(c[0], c[1], c[2])])
        ok = false;
    }
    keep[static_cast<size_t>(i)] = ok;
    if (ok && normals) {
      double nn[3];
      normals->GetTuple(i, nn);
      for (int a = 0; a < 3; ++a)
        if (a1[a] != a0[a]) agree += nn[a] * (s[lin(a1[0], a1[1], a1[2])] - s[lin(a0[0], a0[1], a0[2])]);
    }
  }
  const float nsign = agree < 0 ? -1.f : 1.f;
  vtkCellArray* polys = poly->GetPolys();
  auto it = vtk::TakeSmartPointer(polys->NewIterator());
  double orient = 0;
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
    vtkIdType cnt;
    const vtkIdType* ids;
    it->GetCurrentCell(cnt, ids);
    if (cnt != 3) continue;
    if (!keep[ids[0]] || !keep[ids[1]] || !keep[ids[2]]) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& m = remap[static_cast<size_t>(ids[k])];
      if (m < 0) {
        double q[3];
        poly->GetPoint(ids[k], q);
        m = static_cast<int>(out.mesh.vertices.size());
        out.mesh.vertices.emplace_back(float(q[0]), float(q[1]), float(q[2]));
        double nn[3] = {0, 0, 0};
        if (normals) normals->GetTuple(ids[k], nn);
        out.normals.emplace_back(nsign * float(nn[0]), nsign * float(nn[1]), nsign * float(nn[2]));
      }
      tri[k] = m;
    }
    out.mesh.triangles.push_back(tri);
    const size_t t = out.mesh.triangles.size() - 1;
    orient += out.mesh.faceNormal(t).dot(out.normals[tri[0]] + out.normals[tri[1]] + out.normals[tri[2]]);
  }
  // Normals point towards mu > 0 (out of the surface); wind triangles to agree with them.
  if (orient < 0)
    for (auto& t : out.mesh.triangles) std::swap(t[1], t[2]);
  return out;
}

}  // namespace probgrasp::fusion
