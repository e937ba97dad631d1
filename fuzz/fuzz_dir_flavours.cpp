// The dir: flavours through whole folders: a 3DMatch / 7-Scenes folder (frame-000000.pose.txt,
// camera-intrinsics.txt), a TUM RGB-D folder (groundtruth.txt, depth.txt) and a plain
// probgrasp folder (dataset.json), each with the 8x6 fixture depth PNG. The first input
// byte picks the file the rest replaces; then the folder is opened as `dir:` and its first
// frame read: io::openDataset -> io::openDirectory.
#include <filesystem>

#include "fuzz_support.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace fs = std::filesystem;

namespace {
struct Target {
  const char* folder;
  const char* file;
  const char* query;
};
constexpr Target kTargets[] = {{"3dmatch", "frame-000000.pose.txt", ""},
                               {"3dmatch", "camera-intrinsics.txt", ""},
                               {"tum", "groundtruth.txt", "?freiburg=1"},
                               {"tum", "depth.txt", "?freiburg=1"},
                               {"plain", "dataset.json", ""}};

std::string originals[sizeof kTargets / sizeof kTargets[0]];

const fs::path& root() {
  static const fs::path r = [] {
    const fs::path dst = fs::temp_directory_path() / ("probgrasp-fuzz-dir-" + std::to_string(::getpid()));
    fs::remove_all(dst);
    const fs::path png =
        fs::path(PROBGRASP_SOURCE_DIR) / "datasets/fixtures/robi_tiny/Tiny/Scene_1/Ensenso/Depth/DEPTH_view_71.png";
    fs::create_directories(dst / "3dmatch");
    const std::string png_bytes = probgrasp::fuzz::readBytes(png);
    probgrasp::fuzz::writeBytes(dst / "3dmatch/frame-000000.depth.png", png_bytes);
    fs::create_directories(dst / "tum/depth");
    probgrasp::fuzz::writeBytes(dst / "tum/depth/0.png", png_bytes);
    fs::create_directories(dst / "plain/depth");
    probgrasp::fuzz::writeBytes(dst / "plain/depth/000000.png", png_bytes);
    for (size_t k = 0; k < sizeof kTargets / sizeof kTargets[0]; ++k) {
      const Target& t = kTargets[k];
      std::string text;
      const std::string f = t.file;
      if (f == "frame-000000.pose.txt") text = "1 0 0 0\n0 1 0 0\n0 0 1 0.5\n0 0 0 1\n";
      if (f == "camera-intrinsics.txt") text = "5 0 4\n0 5 3\n0 0 1\n";
      if (f == "groundtruth.txt") text = "# timestamp tx ty tz qx qy qz qw\n0.0 0 0 0.5 0 0 0 1\n";
      if (f == "depth.txt") text = "# timestamp filename\n0.0 depth/0.png\n";
      if (f == "dataset.json")
        text = R"({"format": "probgrasp-dir", "version": 1, "name": "fuzz", "intrinsics": {"width": 8, "height": 6,)"
               R"( "fx": 5, "fy": 5, "cx": 4, "cy": 3, "depth_unit_m": 0.001}, "frames": [{"file": "depth/000000.png",)"
               R"( "timestamp_s": 0.0, "T_W_C": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]}]})";
      probgrasp::fuzz::writeBytes(dst / t.folder / t.file, text);
      originals[k] = text;
    }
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
  const size_t which = data[0] % (sizeof kTargets / sizeof kTargets[0]);
  const Target& t = kTargets[which];
  const fs::path target = root() / t.folder / t.file;
  probgrasp::fuzz::writeBytes(target, probgrasp::fuzz::asText(data + 1, size - 1));
  probgrasp::fuzz::rejectOrRead([&] {
    auto seq = probgrasp::io::openDataset("dir:" + (root() / t.folder).string() + t.query);
    if (seq->size() > 0) (void)seq->frame(0);
  });
  probgrasp::fuzz::writeBytes(target, originals[which]);
  return 0;
}
