#pragma once
// Internal: a sequence whose frames are PNG files with known poses (all `dir:` flavours).
#include <filesystem>
#include <vector>

#include "probgrasp/core/sequence.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::io::detail {

struct PngFrameRef {
  std::filesystem::path png;
  Transform T_W_C = Transform::Identity();
  double timestamp_s = 0;
};

class PngListSequence : public Sequence {
 public:
  /// `invalid_count` (> 0) is a raw count that marks invalid pixels besides 0 (7-Scenes: 65535).
  PngListSequence(SequenceMetadata meta, Intrinsics k, std::vector<PngFrameRef> frames, Scene scene,
                  int invalid_count = 0)
      : meta_(std::move(meta)),
        k_(k),
        frames_(std::move(frames)),
        scene_(std::move(scene)),
        invalid_count_(invalid_count) {}
  const SequenceMetadata& metadata() const override { return meta_; }
  const Intrinsics& intrinsics() const override { return k_; }
  size_t size() const override { return frames_.size(); }
  DepthFrame frame(size_t i) const override;
  const Scene& scene() const override { return scene_; }

 private:
  SequenceMetadata meta_;
  Intrinsics k_;
  std::vector<PngFrameRef> frames_;
  Scene scene_;
  int invalid_count_ = 0;
};

/// The width and height of a PNG (read from the file, errors name it).
std::pair<int, int> pngSize(const std::filesystem::path& png);

std::unique_ptr<Sequence> openPlainDirectory(const DatasetSpec& spec);
std::unique_ptr<Sequence> open3DMatchDirectory(const DatasetSpec& spec);
std::unique_ptr<Sequence> openTumDirectory(const DatasetSpec& spec);

/// ?fx=&fy=&cx=&cy= (all four or none) into `k`; returns whether they were given.
bool intrinsicsFromSpec(const DatasetSpec& spec, Intrinsics& k);

}  // namespace probgrasp::io::detail
