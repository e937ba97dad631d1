#pragma once
// Private to lib/robot: the KD-subtrees behind CollisionMap (collision_map_index.cpp builds
// and queries them, collision_map_file.cpp saves and loads them).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <nanoflann.hpp>

#include "probgrasp/robot/collision_map.hpp"

namespace probgrasp::robot {

struct Dataset {
  const std::int8_t* pts = nullptr;
  size_t n = 0;
  size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(size_t i, size_t d) const { return static_cast<float>(pts[i * kMapDims + d]); }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Dataset, float, std::uint32_t>,
                                                 Dataset, kMapDims, std::uint32_t>;

struct CollisionMap::Index {
  struct Part {
    size_t offset = 0;
    Dataset data;
    std::array<float, kMapDims> lo{}, hi{};  ///< bounding box of the part's cells (grid units)
    std::unique_ptr<Tree> tree;
  };
  std::vector<Part> parts;
  int leaf = 0;
  void rebase(const std::int8_t* pts) {
    for (Part& part : parts) part.data.pts = pts + part.offset * kMapDims;
  }
};

/// A subtree over `data` with the given leaf size, not built yet (built or loaded next).
std::unique_ptr<Tree> emptyTree(const Dataset& data, int leaf);

}  // namespace probgrasp::robot
