#pragma once
// Surface points as a PCL point cloud file (`fuse --out-cloud C.pcd`), next to the PLY of
// surface_io.hpp: binary PCD v0.7 with the fields x y z normal_x normal_y normal_z sigma
// weight (float32), so pcl::io::loadPCDFile<pcl::PointNormal> reads the geometry and
// PCL / CloudCompare tools see sigma and weight as extra fields. Written atomically.
#include <filesystem>
#include <vector>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/surface_io.hpp"

namespace probgrasp::fusion {

/// `sigma_unit` as in writeSurfacePly: a `#` comment line at the top states it.
void writeSurfacePcd(const std::filesystem::path& path, const std::vector<SurfacePoint>& points,
                     SigmaUnit sigma_unit = SigmaUnit::Truncation);

}  // namespace probgrasp::fusion
