// The `synth` dataset kind: generation on first use into a cache folder keyed by the
// canonical spec, written atomically (staging folder + rename, under a file lock so that
// concurrent `eval --jobs` processes generate a scene once), then read back through the
// ROBI reader so that cached and freshly generated scenes are the same bytes.
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/io/robi.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "probgrasp/synth/synth.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"
#include "probgrasp/synth/ycb_model.hpp"

namespace fs = std::filesystem;

namespace probgrasp::synth {
namespace {

// Bump when the generator's output changes, so stale cache entries are not reused.
constexpr int kGeneratorVersion = 2;          // 2: Ensenso angular coefficient 0.002079
constexpr int kTabletopGeneratorVersion = 1;  // synth:tabletop, its own cache names (tabletop_...)

std::uint64_t hashText(const std::string& s) {
  std::uint64_t h = 0x243F6A8885A308D3ULL;
  for (unsigned char c : s) h = splitmix64(h ^ c);
  return h;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwDataError(path, "", "cannot read synth config");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool isTabletop(const io::DatasetSpec& spec) { return spec.path == "tabletop"; }

void requireBin(const io::DatasetSpec& spec) {
  if (spec.path != "bin")
    throw UsageError("dataset spec '" + spec.text + "': unknown synthetic dataset '" + spec.path +
                     "' (known: bin, tabletop)");
}

// RAII advisory lock on a file (released on close, also when the process dies).
class FileLock {
 public:
  explicit FileLock(const fs::path& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throwDataError(path.string(), "", "cannot create cache lock file");
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        ::close(fd_);
        throwDataError(path.string(), "", "cannot lock cache entry");
      }
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

// Delegates to the ROBI reader but reports itself as the synth spec it was opened from.
class SynthSequence : public Sequence {
 public:
  /// hide_poses: every frame gets the identity pose and the metadata says so (extra
  /// "poses" = "none ...", as a bag without poses=), for tracking without poses.
  SynthSequence(std::unique_ptr<Sequence> inner, SequenceMetadata meta, bool hide_poses = false)
      : inner_(std::move(inner)), meta_(std::move(meta)), hide_poses_(hide_poses) {
    if (hide_poses_) meta_.extra["poses"] = "none (hidden by the spec's poses=none)";
  }
  const SequenceMetadata& metadata() const override { return meta_; }
  const Intrinsics& intrinsics() const override { return inner_->intrinsics(); }
  size_t size() const override { return inner_->size(); }
  DepthFrame frame(size_t i) const override {
    DepthFrame f = inner_->frame(i);
    if (hide_poses_) f.T_W_C = Transform::Identity();
    return f;
  }
  const Scene& scene() const override { return inner_->scene(); }

 private:
  std::unique_ptr<Sequence> inner_;
  SequenceMetadata meta_;
  bool hide_poses_ = false;
};

nlohmann::json sceneSummary(const io::RobiSceneData& d, const BinSceneParams& p, const std::string& canonical,
                            const fs::path& root) {
  const std::string rel = d.object_name + "/Scene_" + std::to_string(d.scene_number);
  return {{"spec", canonical},
          {"path", rel},
          {"robi_spec", "robi:" + (root / rel).string() + "?sensor=" + d.sensor},
          {"robi_gt_spec", "robi:" + (root / rel).string() + "?sensor=" + d.sensor + "&gt=1"},
          {"category", d.category},
          {"fill", toString(p.fill)},
          {"material", toString(p.material)},
          {"frames", d.frames.size()},
          {"gt_frames", d.gt_frames.size()},
          {"objects", d.scene.objects.size()},
          {"parts_dropped", p.partCount()},
          {"width", d.intrinsics.width},
          {"height", d.intrinsics.height}};
}

}  // namespace

fs::path cacheRoot() {
  if (const char* env = std::getenv("PROBGRASP_CACHE_DIR"); env && *env) return fs::path(env) / "synth";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "probgrasp" / "synth";
  return fs::temp_directory_path() / "probgrasp-cache" / "synth";
}

namespace {

std::string tabletopCacheEntryName(const io::DatasetSpec& spec) {
  const TabletopParams p = tabletopParamsFromSpec(spec);
  const std::string config = spec.has("config") ? readFile(spec.get("config")) : "";
  // A YCB target's mesh may come from any ycb_root: its resolved file and size are part
  // of the key, so another ycb_root (or an updated mesh) never reuses a stale entry.
  std::string mesh;
  if (p.isYcb()) {
    const fs::path dir = findYcbObject(p.object, p.ycb_root);
    std::error_code ec;
    for (const char* f : {"model.urdf", "textured_simple_reoriented.obj", "collision_vhacd.obj"}) {
      const auto size = fs::file_size(dir / f, ec);
      mesh += (dir / f).string() + ":" + (ec ? std::string("-") : std::to_string(size)) + ";";
    }
  }
  const std::string key = canonicalTabletopSpec(p, spec.has("config") ? "file" : "") + "#v" +
                          std::to_string(kTabletopGeneratorVersion) + "#" + config + "#" + mesh;
  const std::string per_view = p.frames_per_view == 1 ? "" : fmt::format("x{}", p.frames_per_view);
  return fmt::format("tabletop_{}_s{}_k{}_{}_{}_n{}{}_{:016x}", p.object, p.seed, p.objects, p.sensor, p.resolution,
                     p.views, per_view, hashText(key));
}

// Generates into the cache entry `c.root` unless present: staging folder + rename, under
// a lock file so that concurrent processes generate an entry once.
template <class Generate>
void fillCacheEntry(CachedScene& c, const std::string& what, Generate&& generate) {
  std::error_code ec;
  if (fs::is_directory(c.root, ec)) return;  // complete: entries appear by rename only
  fs::create_directories(cacheRoot(), ec);
  if (ec) throwDataError(cacheRoot().string(), "", "cannot create cache folder: " + ec.message());
  const FileLock lock(c.root.string() + ".lock");
  if (fs::is_directory(c.root, ec)) return;  // another process finished it meanwhile
  spdlog::info("synth: generating {} into {}", what, c.root.string());
  const fs::path staging = c.root.string() + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(staging, ec);
  try {
    fs::create_directories(staging);
    generate(staging);
    fs::rename(staging, c.root);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  c.generated = true;
}

}  // namespace

std::string cacheEntryName(const io::DatasetSpec& spec) {
  if (isTabletop(spec)) return tabletopCacheEntryName(spec);
  requireBin(spec);
  const BinSceneParams p = binParamsFromSpec(spec);
  const std::string config = spec.has("config") ? readFile(spec.get("config")) : "";
  const std::string key =
      canonicalBinSpec(p, spec.has("config") ? "file" : "") + "#v" + std::to_string(kGeneratorVersion) + "#" + config;
  return fmt::format("bin_{}_{}_s{}_{}_{}_{}_n{}_{:016x}", toString(p.fill), toString(p.material), p.seed, p.sensor,
                     p.full_resolution ? "full" : "half", toString(p.settle), p.viewCount(), hashText(key));
}

CachedScene ensureCachedBinScene(const io::DatasetSpec& spec) {
  requireBin(spec);
  const BinSceneParams p = binParamsFromSpec(spec);
  CachedScene c;
  c.root = cacheRoot() / cacheEntryName(spec);
  c.scene_path =
      c.root /
      (std::string(1, static_cast<char>(std::toupper(toString(p.material)[0]))) + toString(p.material).substr(1)) /
      ("Scene_" + std::to_string(p.fill == Fill::Full ? 1 : 2));
  c.sensor_folder = sensorFolder(p.sensor);
  fillCacheEntry(c, canonicalBinSpec(p), [&](const fs::path& staging) {
    const io::RobiSceneData data = generateBinScene(p);
    io::writeRobiScene(data, staging);
    nlohmann::json info = {{"generator", "probgrasp synth:bin"},
                           {"generator_version", kGeneratorVersion},
                           {"spec", canonicalBinSpec(p)},
                           {"parameters", toJson(p)}};
    writeFileAtomically(staging / "synth.json", info.dump(2) + "\n");
  });
  return c;
}

namespace {

nlohmann::json tabletopInfo(const TabletopParams& p, const TabletopLayout& layout) {
  const auto box = [](const Eigen::AlignedBox3d& b) {
    return nlohmann::json::array({b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()});
  };
  nlohmann::json params = toJson(p);
  return {{"generator", "probgrasp synth:tabletop"},
          {"generator_version", kTabletopGeneratorVersion},
          {"spec", canonicalTabletopSpec(p)},
          {"target_mesh", layout.mesh_source},
          {"target_bbox_m", box(layout.target_bounds)},
          {"workspace_bounds_m", box(layout.workspace)},
          {"parameters", params}};
}

}  // namespace

CachedScene ensureCachedTabletopScene(const io::DatasetSpec& spec) {
  if (!isTabletop(spec)) throw UsageError("dataset spec '" + spec.text + "': expected synth:tabletop");
  const TabletopParams p = tabletopParamsFromSpec(spec);
  CachedScene c;
  c.root = cacheRoot() / cacheEntryName(spec);
  c.scene_path = c.root / "Tabletop" / "Scene_1";
  c.sensor_folder = sensorFolder(p.sensor);
  fillCacheEntry(c, canonicalTabletopSpec(p), [&](const fs::path& staging) {
    TabletopLayout layout;
    const io::RobiSceneData data = generateTabletopScene(p, &layout);
    io::writeRobiScene(data, staging);
    writeFileAtomically(staging / "synth.json", tabletopInfo(p, layout).dump(2) + "\n");
  });
  return c;
}

namespace {

std::string boxText(const nlohmann::json& b) {
  return fmt::format("{},{},{},{},{},{}", b.at(0).get<double>(), b.at(1).get<double>(), b.at(2).get<double>(),
                     b.at(3).get<double>(), b.at(4).get<double>(), b.at(5).get<double>());
}

/// The `robi:` spec of a cached scene's sensor (or, gt, ground-truth) recording.
io::DatasetSpec cachedRobiSpec(const CachedScene& c, bool gt) {
  io::DatasetSpec robi;
  robi.kind = "robi";
  robi.path = c.scene_path.string();
  robi.params["sensor"] = c.sensor_folder;
  if (gt) robi.params["gt"] = "1";
  robi.text = robi.canonical();
  return robi;
}

std::unique_ptr<Sequence> openTabletop(const io::DatasetSpec& spec) {
  const TabletopParams p = tabletopParamsFromSpec(spec);
  const CachedScene c = ensureCachedTabletopScene(spec);
  const bool gt = spec.getBool("gt", false);
  const io::DatasetSpec robi = cachedRobiSpec(c, gt);
  auto inner = io::openRobi(robi);
  SequenceMetadata meta = inner->metadata();
  meta.spec = spec.text.empty() ? spec.canonical() : spec.text;
  meta.kind = "synth";
  meta.name = canonicalTabletopSpec(p) + (gt ? " (noise-free ground truth)" : "");
  meta.sensor = p.sensor;
  meta.category = p.object;
  meta.extra["cache_dir"] = c.root.string();
  meta.extra["robi_spec"] = robi.text;
  meta.extra["object"] = p.object;
  meta.extra["recording"] = gt ? "noise-free ground truth" : "sensor";
  const fs::path info_path = c.root / "synth.json";
  nlohmann::json info;
  try {
    info = nlohmann::json::parse(readFile(info_path.string()));
    // Boxes as x0,y0,z0,x1,y1,z1 [m], ready for `fuse --bounds` and `grasp/replay --bbox`
    // (`dataset info` prints them as JSON arrays): the target's world bbox and the Table 9
    // workspace cube around it.
    meta.extra["target_bbox_m"] = boxText(info.at("target_bbox_m"));
    meta.extra["workspace_bounds_m"] = boxText(info.at("workspace_bounds_m"));
    meta.extra["target_mesh"] = info.at("target_mesh").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throwDataError(info_path.string(), "target_bbox_m", std::string("bad cache entry: ") + e.what());
  }
  return std::make_unique<SynthSequence>(std::move(inner), std::move(meta));
}

}  // namespace

std::unique_ptr<Sequence> openSynth(const io::DatasetSpec& spec) {
  if (isTabletop(spec)) return openTabletop(spec);
  requireBin(spec);
  const BinSceneParams p = binParamsFromSpec(spec);
  const CachedScene c = ensureCachedBinScene(spec);
  const bool gt = spec.getBool("gt", false);
  const io::DatasetSpec robi = cachedRobiSpec(c, gt);
  auto inner = io::openRobi(robi);
  SequenceMetadata meta = inner->metadata();
  meta.spec = spec.text.empty() ? spec.canonical() : spec.text;
  meta.kind = "synth";
  meta.name = canonicalBinSpec(p) + (gt ? " (sprayed ground truth)" : "");
  meta.sensor = p.sensor;
  meta.category = toString(p.material);
  meta.extra["cache_dir"] = c.root.string();
  meta.extra["robi_spec"] = robi.text;
  meta.extra["fill"] = toString(p.fill);
  meta.extra["material"] = toString(p.material);
  meta.extra["recording"] = gt ? "sprayed ground truth" : "sensor";
  // The bin's outer box [m] (x0,y0,z0,x1,y1,z1): fusion bounds that ignore flying pixels.
  const double ox = 0.5 * p.bin_outer_m.x(), oy = 0.5 * p.bin_outer_m.y();
  meta.extra["bin_bounds_m"] = fmt::format("{},{},{},{},{},{}", -ox, -oy, 0.0, ox, oy, p.bin_outer_m.z());
  return std::make_unique<SynthSequence>(std::move(inner), std::move(meta), spec.get("poses", "given") == "none");
}

void registerDatasetKind() {
  static std::once_flag once;
  std::call_once(once, [] { io::registerDatasetKind("synth", openSynth); });
}

nlohmann::json writeSynthDataset(const io::DatasetSpec& spec_in, const fs::path& out, bool overwrite) {
  io::DatasetSpec spec = spec_in;
  if (spec.kind.empty()) spec.kind = "synth";
  if (spec.kind != "synth") throw UsageError("dataset spec '" + spec.text + "': expected a synth: name");
  if (isTabletop(spec)) {
    // One scene: Tabletop/Scene_1 with the sensor recording and the noise-free ground truth.
    io::DatasetSpec s = spec;
    s.params.erase("gt");
    const TabletopParams p = tabletopParamsFromSpec(s);
    AtomicDirectory dir(out, overwrite);
    TabletopLayout layout;
    const io::RobiSceneData data = generateTabletopScene(p, &layout);
    io::writeRobiScene(data, dir.staging());
    nlohmann::json info = tabletopInfo(p, layout);
    info["target_mesh"] = p.isYcb() ? fs::path(layout.mesh_source).filename().string() : layout.mesh_source;
    writeFileAtomically(dir.staging() / "synth.json", info.dump(2) + "\n");
    dir.commit();
    const std::string rel = "Tabletop/Scene_1";
    nlohmann::json scene = {{"spec", canonicalTabletopSpec(p)},
                            {"path", rel},
                            {"robi_spec", "robi:" + (out / rel).string() + "?sensor=" + data.sensor},
                            {"robi_gt_spec", "robi:" + (out / rel).string() + "?sensor=" + data.sensor + "&gt=1"},
                            {"object", p.object},
                            {"frames", data.frames.size()},
                            {"gt_frames", data.gt_frames.size()},
                            {"objects", data.scene.objects.size()},
                            {"width", data.intrinsics.width},
                            {"height", data.intrinsics.height},
                            {"target_bbox_m", info["target_bbox_m"]},
                            {"workspace_bounds_m", info["workspace_bounds_m"]}};
    return {{"dataset", "synth:tabletop"},
            {"scenes", nlohmann::json::array({scene})},
            {"frames", data.frames.size() + data.gt_frames.size()},
            {"objects", data.scene.objects.size()},
            {"parameters", info["parameters"]}};
  }
  requireBin(spec);
  (void)binParamsFromSpec(spec);  // validates all keys before anything is written
  const std::vector<std::string> fills =
      spec.has("fill") ? std::vector<std::string>{spec.get("fill")} : std::vector<std::string>{"full", "low"};
  const std::vector<std::string> materials = spec.has("material")
                                                 ? std::vector<std::string>{spec.get("material")}
                                                 : std::vector<std::string>{"matte", "glossy", "chrome"};
  AtomicDirectory dir(out, overwrite);
  nlohmann::json scenes = nlohmann::json::array();
  nlohmann::json scenes_file = nlohmann::json::array();  // without absolute paths: same bytes anywhere
  size_t frames = 0, objects = 0;
  nlohmann::json parameters;
  for (const auto& fill : fills)
    for (const auto& material : materials) {
      io::DatasetSpec s = spec;
      s.params["fill"] = fill;
      s.params["material"] = material;
      s.params.erase("gt");
      const BinSceneParams p = binParamsFromSpec(s);
      const io::RobiSceneData data = generateBinScene(p);
      io::writeRobiScene(data, dir.staging());
      scenes.push_back(sceneSummary(data, p, canonicalBinSpec(p), out));
      nlohmann::json rel = scenes.back();
      rel.erase("robi_spec");
      rel.erase("robi_gt_spec");
      scenes_file.push_back(rel);
      frames += data.frames.size() + data.gt_frames.size();
      objects += data.scene.objects.size();
      if (parameters.is_null()) parameters = toJson(p);
    }
  parameters.erase("fill");
  parameters.erase("material");
  parameters["spec"] = spec.canonical();
  writeFileAtomically(dir.staging() / "synth.json", nlohmann::json({{"generator", "probgrasp synth:bin"},
                                                                    {"generator_version", kGeneratorVersion},
                                                                    {"scenes", scenes_file},
                                                                    {"parameters", parameters}})
                                                            .dump(2) +
                                                        "\n");
  dir.commit();
  return {{"dataset", "synth:bin"},
          {"scenes", scenes},
          {"frames", frames},
          {"objects", objects},
          {"parameters", parameters}};
}

std::vector<std::string> standardBinScenes() {
  std::vector<std::string> specs;
  for (const char* fill : {"full", "low"})
    for (const char* material : {"matte", "glossy", "chrome"})
      specs.push_back(fmt::format("synth:bin?fill={}&material={}&seed=1", fill, material));
  return specs;
}

}  // namespace probgrasp::synth
