#include "probgrasp/fusion/surface_pcd.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cstring>

#include "probgrasp/core/atomic_file.hpp"

namespace probgrasp::fusion {

void writeSurfacePcd(const std::filesystem::path& path, const std::vector<SurfacePoint>& points, SigmaUnit sigma_unit) {
  static const char* const kFields[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "sigma", "weight"};
  constexpr int kCount = 8;
  pcl::PCLPointCloud2 cloud;
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  for (int f = 0; f < kCount; ++f) {
    pcl::PCLPointField field;
    field.name = kFields[f];
    field.offset = static_cast<std::uint32_t>(f * sizeof(float));
    field.datatype = pcl::PCLPointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back(field);
  }
  cloud.point_step = kCount * sizeof(float);
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.data.resize(static_cast<size_t>(cloud.row_step));
  for (size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint& p = points[i];
    const float v[kCount] = {p.position.x(), p.position.y(), p.position.z(), p.normal.x(),
                             p.normal.y(),   p.normal.z(),   p.sigma,        p.weight};
    std::memcpy(cloud.data.data() + i * cloud.point_step, v, sizeof(v));
  }
  // PCL's own header for a binary PCD; as pcl::PCDWriter::writeBinary, the DATA line and
  // the packed points follow it.
  const std::string header =
      pcl::PCDWriter().generateHeaderBinary(cloud, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity());
  writeFileAtomically(path, [&](std::ostream& os) {
    // PCD readers skip '#' lines; PCL's generated header starts with one already.
    os << "# probgrasp " << sigmaUnitComment(sigma_unit) << "\n" << header << "DATA binary\n";
    os.write(reinterpret_cast<const char*>(cloud.data.data()), static_cast<std::streamsize>(cloud.data.size()));
  });
}

}  // namespace probgrasp::fusion
