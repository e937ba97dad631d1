// synth: as a dataset kind: cache, ROBI-layout output and the round trip through the ROBI
// reader (needs lib/io and lib/geometry).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "probgrasp/synth/synth.hpp"
#include "synth_test_cache.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;
using namespace probgrasp::synth;

namespace {

const char* kSpec = "synth:bin?fill=low&material=glossy&seed=3&views=2";

// Each test gets its own cache folder.
class SynthDataset : public test_support::SynthCacheTest {};

using test_support::readTree;

}  // namespace

TEST_F(SynthDataset, SameSeedWritesIdenticalBytes) {
  const fs::path a = cache_ / "a", b = cache_ / "b", c = cache_ / "c";
  const nlohmann::json summary = writeSynthDataset(io::parseDatasetSpec(kSpec), a, false);
  writeSynthDataset(io::parseDatasetSpec(kSpec), b, false);
  writeSynthDataset(io::parseDatasetSpec("synth:bin?fill=low&material=glossy&seed=4&views=2"), c, false);
  const auto ta = readTree(a), tb = readTree(b), tc = readTree(c);
  EXPECT_GT(ta.size(), 8u);
  EXPECT_TRUE(ta == tb);
  EXPECT_FALSE(ta == tc);
  ASSERT_EQ(summary["scenes"].size(), 1u);
  EXPECT_EQ(summary["scenes"][0]["path"], "Glossy/Scene_2");
  EXPECT_TRUE(fs::exists(a / "Glossy" / "Scene_2" / "GT_Depth_Raw" / "DEPTH_view_1.png"));
  EXPECT_TRUE(fs::exists(a / "Glossy" / "Scene_2" / "Ensenso" / "Depth" / "DEPTH_view_1.png"));
  // Refuses to overwrite without the flag, leaves the folder as it was.
  EXPECT_THROW(writeSynthDataset(io::parseDatasetSpec(kSpec), a, false), UsageError);
  EXPECT_TRUE(readTree(a) == ta);
}

TEST_F(SynthDataset, RoundTripThroughRobiLayoutMatchesMemory) {
  const io::DatasetSpec spec = io::parseDatasetSpec(kSpec);
  const io::RobiSceneData mem = generateBinScene(binParamsFromSpec(spec));
  for (bool gt : {false, true}) {
    SCOPED_TRACE(gt);
    const auto seq = io::openDataset(std::string(kSpec) + (gt ? "&gt=1" : ""));
    const auto& frames = gt ? mem.gt_frames : mem.frames;
    ASSERT_EQ(seq->size(), frames.size());
    EXPECT_EQ(seq->metadata().kind, "synth");
    EXPECT_EQ(seq->metadata().category, "glossy");
    EXPECT_EQ(seq->metadata().sensor, "ensenso");
    EXPECT_TRUE(seq->intrinsics() == mem.intrinsics);
    EXPECT_EQ(seq->metadata().extra.at("bin_bounds_m"), "-0.1,-0.075,0,0.1,0.075,0.05");
    for (size_t i = 0; i < frames.size(); ++i) {
      const DepthFrame f = seq->frame(i);
      ASSERT_EQ(f.depth.size(), frames[i].depth.size());
      for (size_t j = 0; j < f.depth.size(); ++j)
        ASSERT_EQ(std::llround(f.depth.pixels()[j] / mem.intrinsics.depth_unit_m),
                  std::llround(frames[i].depth.pixels()[j] / mem.intrinsics.depth_unit_m))
            << "frame " << i << " pixel " << j;
      EXPECT_LT((f.T_W_C.matrix() - frames[i].T_W_C.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    }
    const Scene& scene = seq->scene();
    ASSERT_EQ(scene.objects.size(), mem.scene.objects.size());
    ASSERT_EQ(scene.fixtures.size(), 1u);
    EXPECT_EQ(scene.fixtures[0].name, "bin");
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& o = scene.objects[i];
      const auto it = std::find_if(mem.scene.objects.begin(), mem.scene.objects.end(),
                                   [&](const ObjectInstance& m) { return m.name == o.name; });
      ASSERT_NE(it, mem.scene.objects.end()) << o.name;
      EXPECT_LT((o.T_W_O.matrix() - it->T_W_O.matrix()).cwiseAbs().maxCoeff(), 1e-9) << o.name;
      ASSERT_TRUE(o.mesh);
      ASSERT_EQ(o.mesh->vertices.size(), it->mesh->vertices.size());
      for (size_t v = 0; v < o.mesh->vertices.size(); ++v)
        EXPECT_LT((o.mesh->vertices[v] - it->mesh->vertices[v]).norm(), 1e-7f);
    }
  }
}

TEST_F(SynthDataset, CacheIsReusedAndKeyedWithoutGt) {
  const CachedScene first = ensureCachedBinScene(io::parseDatasetSpec(kSpec));
  EXPECT_TRUE(first.generated);
  EXPECT_EQ(first.root.parent_path(), cache_ / "synth");
  const auto before = readTree(first.root);
  const auto stamp = fs::last_write_time(first.scene_path / "GT_world2obj.json");
  const CachedScene again = ensureCachedBinScene(io::parseDatasetSpec(std::string(kSpec) + "&gt=1"));
  EXPECT_FALSE(again.generated);
  EXPECT_EQ(again.root, first.root);
  EXPECT_EQ(fs::last_write_time(first.scene_path / "GT_world2obj.json"), stamp);
  EXPECT_TRUE(readTree(first.root) == before);
  // No staging leftovers next to the entry.
  for (const auto& e : fs::directory_iterator(cache_ / "synth"))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(SynthDataset, ConcurrentOpenersGenerateOnce) {
  std::vector<CachedScene> results(3);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < results.size(); ++i)
    threads.emplace_back([&, i] { results[i] = ensureCachedBinScene(io::parseDatasetSpec(kSpec)); });
  for (auto& t : threads) t.join();
  int generated = 0;
  for (const auto& r : results) generated += r.generated;
  EXPECT_EQ(generated, 1);
  EXPECT_EQ(io::openDataset(kSpec)->size(), 2u);
}

TEST_F(SynthDataset, WritesAllSixScenesWhenFillAndMaterialAreOpen) {
  const fs::path out = cache_ / "all";
  const nlohmann::json s = writeSynthDataset(io::parseDatasetSpec("synth:bin?views=1&seed=2"), out, false);
  ASSERT_EQ(s["scenes"].size(), 6u);
  for (const char* obj : {"Matte", "Glossy", "Chrome"})
    for (const char* scene : {"Scene_1", "Scene_2"}) EXPECT_TRUE(fs::is_directory(out / obj / scene)) << obj << scene;
  // Each scene opens with the ROBI reader from the summary's spec.
  for (const auto& sc : s["scenes"]) EXPECT_EQ(io::openDataset(sc["robi_spec"].get<std::string>())->size(), 1u);
}

TEST_F(SynthDataset, BadSpecsAreUsageErrors) {
  EXPECT_THROW(io::openDataset("synth:nosuch?views=2"), UsageError);
  EXPECT_THROW(io::openDataset("synth:bin?fill=half"), UsageError);
  EXPECT_THROW(writeSynthDataset(io::parseDatasetSpec("synth:bin?material=gold"), cache_ / "x", false), UsageError);
  EXPECT_FALSE(fs::exists(cache_ / "x"));
}
