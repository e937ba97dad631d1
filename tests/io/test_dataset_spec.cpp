#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "probgrasp/io/dataset_spec.hpp"

using namespace probgrasp;
using namespace probgrasp::io;
using probgrasp::test::expectError;

TEST(DatasetSpec, ParsesKindPathAndParameters) {
  const DatasetSpec s = parseDatasetSpec("robi:/data/Zigzag/Scene_1?sensor=RealSense&gt=1");
  EXPECT_EQ(s.kind, "robi");
  EXPECT_EQ(s.path, "/data/Zigzag/Scene_1");
  ASSERT_EQ(s.params.size(), 2u);
  EXPECT_EQ(s.get("sensor"), "RealSense");
  EXPECT_TRUE(s.getBool("gt", false));
  EXPECT_EQ(s.get("missing", "fb"), "fb");
  EXPECT_EQ(s.text, "robi:/data/Zigzag/Scene_1?sensor=RealSense&gt=1");
}

TEST(DatasetSpec, CanonicalSortsKeys) {
  EXPECT_EQ(parseDatasetSpec("synth:bin?seed=3&fill=low").canonical(), "synth:bin?fill=low&seed=3");
  EXPECT_EQ(parseDatasetSpec("dir:/x").canonical(), "dir:/x");
}

TEST(DatasetSpec, BareExistingFolderIsDir) {
  const auto dir = probgrasp::test::scratch();
  const DatasetSpec s = parseDatasetSpec(dir.string());
  EXPECT_EQ(s.kind, "dir");
  EXPECT_EQ(s.path, dir.string());
  const DatasetSpec q = parseDatasetSpec(dir.string() + "?fx=5");
  EXPECT_EQ(q.kind, "dir");
  EXPECT_EQ(q.get("fx"), "5");
}

TEST(DatasetSpec, BadSyntaxIsUsageError) {
  expectError<UsageError>([] { parseDatasetSpec(""); }, {"empty"});
  expectError<UsageError>([] { parseDatasetSpec(":x"); }, {"empty kind"});
  expectError<UsageError>([] { parseDatasetSpec("/no/such/folder/anywhere"); },
                          {"/no/such/folder/anywhere", "KIND:PATH"});
  expectError<UsageError>([] { parseDatasetSpec("robi:x?gt"); }, {"'gt'", "key=value"});
  expectError<UsageError>([] { parseDatasetSpec("robi:x?a=1&&b=2"); }, {"key=value"});
  expectError<UsageError>([] { parseDatasetSpec("robi:x?a="); }, {"'a='"});
  expectError<UsageError>([] { parseDatasetSpec("robi:x?gt=1&gt=0"); }, {"'gt'", "twice"});
}

TEST(DatasetSpec, TypedGettersNameTheKey) {
  const DatasetSpec s = parseDatasetSpec("synth:bin?seed=x1&scale=1.5e&on=maybe&n=12&d=-0.25");
  EXPECT_EQ(s.getInt("n", 0), 12);
  EXPECT_DOUBLE_EQ(s.getDouble("d", 0), -0.25);
  EXPECT_EQ(s.getInt("absent", 7), 7);
  expectError<UsageError>([&] { s.getInt("seed", 0); }, {"seed", "x1"});
  expectError<UsageError>([&] { s.getDouble("scale", 0); }, {"scale", "1.5e"});
  expectError<UsageError>([&] { s.getBool("on", false); }, {"on", "maybe"});
}

TEST(DatasetSpec, AllowOnlyRejectsUnknownParameters) {
  const DatasetSpec s = parseDatasetSpec("robi:x?sensro=Ensenso");
  expectError<UsageError>([&] { s.allowOnly({"sensor", "gt"}); }, {"sensro", "sensor, gt"});
  EXPECT_NO_THROW(parseDatasetSpec("robi:x?gt=1").allowOnly({"sensor", "gt"}));
}

TEST(DatasetSpec, UnknownKindAndUnknownParameterAreUsageErrors) {
  expectError<UsageError>([] { openDataset("nosuchkind:abc"); }, {"nosuchkind", "robi", "dir"});
  const std::string scene = (probgrasp::test::fixtureRoot() / "Tiny" / "Scene_1").string();
  expectError<UsageError>([&] { openDataset("robi:" + scene + "?bogus=1"); }, {"bogus"});
  expectError<UsageError>([] { openDataset("robi:"); }, {"empty path"});
}

TEST(DatasetSpec, RegisteredKindsOpen) {
  registerDatasetKind("testkind", [](const DatasetSpec& spec) -> std::unique_ptr<Sequence> {
    SequenceMetadata meta;
    meta.spec = spec.text;
    meta.name = spec.path;
    Intrinsics k;
    k.width = 2;
    k.height = 1;
    k.fx = k.fy = 1;
    return std::make_unique<InMemorySequence>(meta, k,
                                              std::vector<DepthFrame>(static_cast<size_t>(spec.getInt("n", 0))));
  });
  auto seq = openDataset("testkind:abc?n=3");
  EXPECT_EQ(seq->size(), 3u);
  EXPECT_EQ(seq->metadata().name, "abc");
  expectError<UsageError>([] { registerDatasetKind("Bad Kind", nullptr); }, {"Bad Kind"});
}
