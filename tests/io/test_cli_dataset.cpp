// `probgrasp dataset ...` end to end: JSON on stdout, exit codes 0 / 1 (data) / 2 (usage),
// no partial output folder.
#include <cstdio>
#include <filesystem>
#include <string>


#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../common/cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using probgrasp::test_support::CliRun;
CliRun run(const std::string& args) { return probgrasp::test_support::runCli(args, false); }

std::string quote(const std::string& s) { return "'" + s + "'"; }

fs::path fixtureScene() { return fs::path(PROBGRASP_SOURCE_DIR) / "datasets/fixtures/robi_tiny/Tiny/Scene_1"; }

fs::path scratch(const std::string& name) {
  fs::path p = fs::path(PROBGRASP_TEST_TMP) / "io_cli" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST(CliDataset, InfoDescribesTheRobiFixture) {
  const CliRun r = run("dataset info " + quote("robi:" + fixtureScene().string()));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_EQ(j.at("width"), 8);
  EXPECT_EQ(j.at("height"), 6);
  EXPECT_EQ(j.at("intrinsics").at("fx"), 10.0);
  EXPECT_DOUBLE_EQ(j.at("depth_unit_m").get<double>(), 0.03125e-3);
  ASSERT_EQ(j.at("objects").size(), 2u);
  EXPECT_EQ(j.at("objects")[0].at("name"), "Object_1");
  EXPECT_EQ(j.at("objects")[0].at("bbox").size(), 6u);
  // Camera positions (0,0,0.5), (0.1,0,0.48), (0,-0.12,0.45) from the fixture's poses.
  EXPECT_NEAR(j.at("pose_bounds").at("min")[1].get<double>(), -0.12, 1e-12);
  EXPECT_NEAR(j.at("pose_bounds").at("max")[0].get<double>(), 0.1, 1e-12);
  EXPECT_TRUE(j.contains("probgrasp_version"));
  EXPECT_TRUE(j.contains("seed"));
  EXPECT_EQ(j.at("parameters").at("spec"), "robi:" + fixtureScene().string());
}

TEST(CliDataset, ConvertThenInfo) {
  const fs::path out = scratch("convert") / "plain";
  const CliRun c = run("dataset convert " + quote("robi:" + fixtureScene().string()) + " --out " + quote(out.string()));
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_EQ(nlohmann::json::parse(c.out).at("frames"), 3);
  const CliRun i = run("dataset info " + quote(out.string()));
  ASSERT_EQ(i.code, 0);
  EXPECT_EQ(nlohmann::json::parse(i.out).at("frames"), 3);
  // Existing output without --overwrite: usage error; with it: fine.
  EXPECT_EQ(run("dataset convert " + quote("robi:" + fixtureScene().string()) + " --out " + quote(out.string())).code, 2);
  EXPECT_EQ(run("dataset convert " + quote("robi:" + fixtureScene().string()) + " --out " + quote(out.string()) +
                " --overwrite").code, 0);
}

TEST(CliDataset, ExitCodes) {
  EXPECT_EQ(run("dataset info " + quote("robi:/no/such/ROOT/Obj/Scene_1")).code, 1);
  EXPECT_EQ(run("dataset info " + quote("nosuchkind:abc")).code, 2);
  EXPECT_EQ(run("dataset info " + quote("robi:" + fixtureScene().string() + "?bogus=1")).code, 2);
  EXPECT_EQ(run("dataset info").code, 2);
  EXPECT_EQ(run("dataset frobnicate").code, 2);
  EXPECT_EQ(run("dataset info --help").code, 0);
  // Bad data during convert: exit 1 and no output folder.
  const fs::path bad = scratch("bad");
  fs::copy(fixtureScene().parent_path().parent_path(), bad / "robi_tiny", fs::copy_options::recursive);
  {
    FILE* f = fopen((bad / "robi_tiny/Tiny/Scene_1/Ensenso/Depth/DEPTH_view_73.png").c_str(), "wb");
    ASSERT_TRUE(f);
    fputs("broken", f);
    fclose(f);
  }
  const fs::path out = bad / "out";
  EXPECT_EQ(run("dataset convert " + quote("robi:" + (bad / "robi_tiny/Tiny/Scene_1").string()) + " --out " +
                quote(out.string())).code, 1);
  EXPECT_FALSE(fs::exists(out));
}

#if PROBGRASP_TEST_SYNTH
TEST(CliDataset, SynthRejectsBadParametersBeforeWriting) {
  const fs::path out = scratch("synth") / "out";
  EXPECT_EQ(run("dataset synth " + quote("bin?bogus_key=1") + " --out " + quote(out.string())).code, 2);
  EXPECT_EQ(run("dataset synth " + quote("nosuchname") + " --out " + quote(out.string())).code, 2);
  EXPECT_FALSE(fs::exists(out));
}
#endif
