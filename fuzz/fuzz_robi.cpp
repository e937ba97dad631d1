// ROBI files through a whole scene: a copy of datasets/fixtures/robi_tiny whose camera file
// (cam/Ensenso_DEPTH.yml), view pose JSON (DEPTH_view_71.json) or object ground truth
// (GT_world2obj.json), picked by the first byte, is replaced by the input; then the scene is
// opened (also as gt=1) and its first frame read: io::openRobi.
#include <filesystem>

#include "fuzz_support.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace fs = std::filesystem;

namespace {
const fs::path& root() {
  static const fs::path r = [] {
    const fs::path dst = fs::temp_directory_path() / ("probgrasp-fuzz-robi-" + std::to_string(::getpid()));
    fs::remove_all(dst);
    fs::copy(fs::path(PROBGRASP_SOURCE_DIR) / "datasets/fixtures/robi_tiny", dst, fs::copy_options::recursive);
    return dst;
  }();
  return r;
}
}  // namespace

// The fixture copy is made before libFuzzer arms its -timeout alarm, which would interrupt it.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  root();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kFiles[] = {"cam/Ensenso_DEPTH.yml", "Tiny/Scene_1/Ensenso/Depth/DEPTH_view_71.json",
                                       "Tiny/Scene_1/GT_world2obj.json"};
  static std::string originals[3];
  const int which = data[0] % 3;
  const fs::path target = root() / kFiles[which];
  if (originals[which].empty()) originals[which] = probgrasp::fuzz::readBytes(target);
  probgrasp::fuzz::writeBytes(target, probgrasp::fuzz::asText(data + 1, size - 1));
  for (const char* query : {"", "?gt=1"})
    probgrasp::fuzz::rejectOrRead([&] {
      auto seq = probgrasp::io::openDataset("robi:" + (root() / "Tiny" / "Scene_1").string() + query);
      if (seq->size() > 0) (void)seq->frame(0);
    });
  probgrasp::fuzz::writeBytes(target, originals[which]);
  return 0;
}
