#include "probgrasp/fusion/surface_io.hpp"

#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion {
namespace {
const char* kFields[] = {"x", "y", "z", "nx", "ny", "nz", "sigma", "weight"};

void writeFloats(std::ostream& os, const float* v, int n) { os.write(reinterpret_cast<const char*>(v), n * 4); }
}  // namespace

std::string sigmaUnitComment(SigmaUnit unit) {
  return unit == SigmaUnit::Metres
             ? "units: x y z in metres, n unit vectors; sigma in metres (sigma_normalized * truncation_m)"
             : "units: x y z in metres, n unit vectors; sigma in truncation units (normalized, THESIS-NOTES "
               "note 2): sigma [m] = sigma * truncation_m of the fusion config";
}

std::vector<SurfacePoint> sigmaInMetres(std::vector<SurfacePoint> points, double truncation_m) {
  for (SurfacePoint& p : points) p.sigma = static_cast<float>(p.sigma * truncation_m);
  return points;
}

void writeSurfacePly(const std::filesystem::path& path, const std::vector<SurfacePoint>& points, bool ascii,
                     SigmaUnit sigma_unit) {
  writeFileAtomically(
      path,
      [&](std::ostream& os) {
        os << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
           << "comment probgrasp surface points (eq 53-54): sigma = sqrt(1/min(W1,W2)), weight = min(W1,W2)\n"
           << "comment " << sigmaUnitComment(sigma_unit) << "\n"
           << "element vertex " << points.size() << "\n";
        for (const char* f : kFields) os << "property float " << f << "\n";
        os << "end_header\n";
        for (const SurfacePoint& p : points) {
          const float v[8] = {p.position.x(), p.position.y(), p.position.z(), p.normal.x(),
                              p.normal.y(),   p.normal.z(),   p.sigma,        p.weight};
          if (ascii) {
            os << fmt::format("{} {} {} {} {} {} {} {}\n", v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
          } else {
            writeFloats(os, v, 8);
          }
        }
      },
      !ascii);
}

std::vector<SurfacePoint> readSurfacePly(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throwDataError(src, "", "cannot open");
  std::string line;
  std::getline(in, line);
  if (line != "ply") throwDataError(src, "header", "not a PLY file");
  bool ascii = false;
  size_t n = 0;
  std::vector<std::string> props;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string w;
    ss >> w;
    if (w == "format") {
      std::string f;
      ss >> f;
      if (f == "ascii")
        ascii = true;
      else if (f != "binary_little_endian")
        throwDataError(src, "format", "unsupported PLY format " + f);
    } else if (w == "element") {
      std::string e;
      ss >> e >> n;
    } else if (w == "property") {
      std::string type, name;
      ss >> type >> name;
      if (type != "float") throwDataError(src, name, "expected float properties");
      props.push_back(name);
    } else if (w == "end_header") {
      break;
    }
  }
  if (props.size() != 8) throwDataError(src, "header", "expected the properties x y z nx ny nz sigma weight");
  for (int i = 0; i < 8; ++i)
    if (props[i] != kFields[i]) throwDataError(src, "header", "unexpected property " + props[i]);
  std::vector<SurfacePoint> out(n);
  for (size_t i = 0; i < n; ++i) {
    float v[8];
    if (ascii) {
      for (float& x : v)
        if (!(in >> x)) throwDataError(src, "vertex " + std::to_string(i), "truncated file");
    } else {
      in.read(reinterpret_cast<char*>(v), sizeof(v));
      if (!in) throwDataError(src, "vertex " + std::to_string(i), "truncated file");
    }
    out[i].position = {v[0], v[1], v[2]};
    out[i].normal = {v[3], v[4], v[5]};
    out[i].sigma = v[6];
    out[i].weight = out[i].w1 = out[i].w2 = v[7];
  }
  return out;
}

void writeMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                  const std::vector<Eigen::Vector3f>& normals, bool ascii) {
  const bool with_n = normals.size() == mesh.vertices.size() && !normals.empty();
  writeFileAtomically(
      path,
      [&](std::ostream& os) {
        os << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
           << "comment probgrasp TSDF mesh\nelement vertex " << mesh.vertices.size() << "\n"
           << "property float x\nproperty float y\nproperty float z\n";
        if (with_n) os << "property float nx\nproperty float ny\nproperty float nz\n";
        os << "element face " << mesh.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (size_t i = 0; i < mesh.vertices.size(); ++i) {
          const Eigen::Vector3f& p = mesh.vertices[i];
          if (ascii) {
            os << fmt::format("{} {} {}", p.x(), p.y(), p.z());
            if (with_n) os << fmt::format(" {} {} {}", normals[i].x(), normals[i].y(), normals[i].z());
            os << "\n";
          } else {
            writeFloats(os, p.data(), 3);
            if (with_n) writeFloats(os, normals[i].data(), 3);
          }
        }
        for (const Eigen::Vector3i& t : mesh.triangles) {
          if (ascii) {
            os << fmt::format("3 {} {} {}\n", t.x(), t.y(), t.z());
          } else {
            const unsigned char three = 3;
            os.write(reinterpret_cast<const char*>(&three), 1);
            os.write(reinterpret_cast<const char*>(t.data()), 12);
          }
        }
      },
      !ascii);
}

}  // namespace probgrasp::fusion
