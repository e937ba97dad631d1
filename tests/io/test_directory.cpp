#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/io/directory_format.hpp"

using namespace probgrasp;
using namespace probgrasp::io;
using probgrasp::test::expectError;
namespace fs = std::filesystem;

namespace {

InMemorySequence makeSequence(std::uint64_t seed, size_t n = 4) {
  Intrinsics k;
  k.width = 6;
  k.height = 4;
  k.fx = 5.5;
  k.fy = 5.25;
  k.cx = 2.5;
  k.cy = 1.5;
  k.depth_unit_m = 1e-4;
  Rng rng = makeRng(seed);
  std::vector<DepthFrame> frames;
  for (size_t i = 0; i < n; ++i) {
    DepthFrame f;
    f.index = static_cast<int>(i);
    f.timestamp_s = 10.0 + 0.033 * static_cast<double>(i);
    f.depth = DepthImage(6, 4);
    for (float& z : f.depth.pixels()) z = static_cast<float>(std::round(uniform(rng, 2000, 9000)) * k.depth_unit_m);
    f.depth(0, 3) = 0;
    f.T_W_C.linear() = Eigen::AngleAxisd(uniform(rng, -3, 3), Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    f.T_W_C.translation() = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    frames.push_back(f);
  }
  Scene scene;
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}};
  mesh->triangles = {{0, 1, 2}};
  ObjectInstance o;
  o.name = "thing/1";
  o.category = "matte";
  o.id = 4;
  o.mesh = mesh;
  o.T_W_O.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  scene.objects.push_back(o);
  SequenceMetadata meta;
  meta.spec = "test:mem";
  meta.kind = "test";
  meta.name = "memory";
  meta.sensor = "d435";
  meta.category = "matte";
  return InMemorySequence(meta, k, frames, scene);
}

void expectSameFrames(const Sequence& a, const Sequence& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.intrinsics() == b.intrinsics());
  for (size_t i = 0; i < a.size(); ++i) {
    const DepthFrame fa = a.frame(i), fb = b.frame(i);
    EXPECT_TRUE(fa.depth == fb.depth) << "frame " << i;
    EXPECT_LT((fa.T_W_C.matrix() - fb.T_W_C.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
    EXPECT_DOUBLE_EQ(fa.timestamp_s, fb.timestamp_s);
  }
}

class ThrowingSequence : public InMemorySequence {
 public:
  using InMemorySequence::InMemorySequence;
  DepthFrame frame(size_t i) const override {
    if (i == 2) throwDataError("broken.png", "", "cannot decode");
    return InMemorySequence::frame(i);
  }
};

}  // namespace

TEST(PlainDirectory, RoundTripIsExact) {
  const InMemorySequence seq = makeSequence(3);
  const fs::path out = probgrasp::test::scratch() / "plain";
  writeDirectoryDataset(seq, out);
  auto back = openDataset("dir:" + out.string());
  expectSameFrames(seq, *back);
  EXPECT_EQ(back->metadata().kind, "dir");
  EXPECT_EQ(back->metadata().sensor, "d435");
  EXPECT_EQ(back->metadata().category, "matte");
  ASSERT_EQ(back->scene().objects.size(), 1u);
  const auto& o = back->scene().objects[0];
  EXPECT_EQ(o.name, "thing/1");
  EXPECT_EQ(o.id, 4);
  EXPECT_EQ(o.category, "matte");
  ASSERT_TRUE(o.mesh);
  EXPECT_EQ(o.mesh->vertices, seq.scene().objects[0].mesh->vertices);
  EXPECT_LT((o.T_W_O.translation() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
  // A bare folder opens the same way.
  EXPECT_EQ(openDataset(out.string())->size(), seq.size());
}

TEST(PlainDirectory, SameInputSameBytes) {
  const fs::path a = probgrasp::test::scratch("_a") / "out", b = probgrasp::test::scratch("_b") / "out";
  writeDirectoryDataset(makeSequence(8), a);
  writeDirectoryDataset(makeSequence(8), b);
  for (const auto& e : fs::recursive_directory_iterator(a))
    if (e.is_regular_file()) {
      EXPECT_EQ(probgrasp::test::readBytes(e.path()), probgrasp::test::readBytes(b / fs::relative(e.path(), a)));
    }
  const fs::path c = probgrasp::test::scratch("_c") / "out";
  writeDirectoryDataset(makeSequence(9), c);
  EXPECT_NE(probgrasp::test::readBytes(a / "depth/000001.png"), probgrasp::test::readBytes(c / "depth/000001.png"));
}

TEST(PlainDirectory, ConvertsTheRobiFixture) {
  const std::string spec = "robi:" + (probgrasp::test::fixtureRoot() / "Tiny" / "Scene_1").string();
  auto robi = openDataset(spec);
  const fs::path out = probgrasp::test::scratch() / "converted";
  writeDirectoryDataset(*robi, out);
  auto back = openDataset("dir:" + out.string());
  expectSameFrames(*robi, *back);
  ASSERT_EQ(back->scene().objects.size(), 2u);
  EXPECT_TRUE(back->scene().objects[1].mesh);
  EXPECT_EQ(back->metadata().extra.at("source_spec"), spec);
}

TEST(PlainDirectory, NoPartialOutputAndNoSilentOverwrite) {
  const fs::path out = probgrasp::test::scratch() / "out";
  const InMemorySequence good = makeSequence(1);
  const ThrowingSequence bad(
      good.metadata(), good.intrinsics(),
      [&] {
        std::vector<DepthFrame> f;
        for (size_t i = 0; i < good.size(); ++i) f.push_back(good.frame(i));
        return f;
      }(),
      good.scene());
  expectError<DataError>([&] { writeDirectoryDataset(bad, out); }, {"broken.png"});
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path())) ADD_FAILURE() << "left behind: " << e.path();
  writeDirectoryDataset(good, out);
  expectError<UsageError>([&] { writeDirectoryDataset(good, out); }, {"AtomicDirectory::overwrite", "not empty"});
  const InMemorySequence other = makeSequence(2, 2);
  writeDirectoryDataset(other, out, true);
  EXPECT_EQ(openDataset("dir:" + out.string())->size(), 2u);
}

TEST(PlainDirectory, BadDatasetJson) {
  const fs::path out = probgrasp::test::scratch() / "d";
  writeDirectoryDataset(makeSequence(1), out);
  const fs::path j = out / "dataset.json";
  nlohmann::json good = nlohmann::json::parse(probgrasp::test::readBytes(j));
  auto edit = [&](const std::function<void(nlohmann::json&)>& f) {
    nlohmann::json e = good;
    f(e);
    probgrasp::test::writeText(j, e.dump());
  };
  probgrasp::test::writeText(j, "{\"format\": ");
  expectError<DataError>([&] { openDataset("dir:" + out.string()); }, {"dataset.json", "invalid JSON"});
  edit([](nlohmann::json& e) { e["frames"][1]["T_W_C"][0][0] = 3.0; });
  expectError<DataError>([&] { openDataset("dir:" + out.string()); }, {"dataset.json", "frames[1].T_W_C"});
  edit([](nlohmann::json& e) { e["frames"][0].erase("timestamp_s"); });
  expectError<DataError>([&] { openDataset("dir:" + out.string()); },
                         {"dataset.json", "frames[0].timestamp_s", "missing"});
  edit([](nlohmann::json& e) { e["intrinsics"]["fx"] = 0; });
  expectError<DataError>([&] { openDataset("dir:" + out.string()); }, {"dataset.json", "fx"});
  edit([](nlohmann::json& e) { e["intrinsics"]["fy"] = -2; });
  expectError<DataError>([&] { openDataset("dir:" + out.string()); }, {"dataset.json", "fy"});
  edit([](nlohmann::json& e) { e["version"] = 99; });
  expectError<DataError>([&] { openDataset("dir:" + out.string()); }, {"dataset.json", "version"});
  edit([](nlohmann::json& e) { e["intrinsics"]["width"] = 5; });
  auto seq = openDataset("dir:" + out.string());
  expectError<DataError>([&] { seq->frame(0); }, {"000000.png", "size"});
  edit([](nlohmann::json&) {});
  expectError<UsageError>([&] { openDataset("dir:" + out.string() + "?fx=3"); }, {"fx"});
  const fs::path empty = probgrasp::test::scratch("_empty");
  expectError<DataError>([&] { openDataset("dir:" + empty.string()); },
                         {empty.string(), "dataset.json", "groundtruth.txt"});
  expectError<DataError>([&] { openDataset("dir:" + (empty / "nope").string()); }, {"nope", "not found"});
}
