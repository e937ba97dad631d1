// `probgrasp dataset ...` end to end: JSON on stdout, exit codes 0 / 1 (data) / 2 (usage),
// no partial output folder.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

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
  // extra: numbers as JSON numbers (counts as integers), text as text, the model unit stated.
  const auto& extra = j.at("extra");
  EXPECT_TRUE(extra.at("scene_number").is_number_integer()) << extra.dump();
  EXPECT_EQ(extra.at("scene_number"), 1);
  EXPECT_EQ(extra.at("pose_unit"), "mm (auto)");
  EXPECT_EQ(extra.at("model_unit"), "mm");
  EXPECT_TRUE(extra.at("camera_file").is_string());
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
  EXPECT_EQ(run("dataset convert " + quote("robi:" + fixtureScene().string()) + " --out " + quote(out.string())).code,
            2);
  EXPECT_EQ(run("dataset convert " + quote("robi:" + fixtureScene().string()) + " --out " + quote(out.string()) +
                " --overwrite")
                .code,
            0);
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
                quote(out.string()))
                .code,
            1);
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

#if PROBGRASP_TEST_SYNTH
// `dataset objects` lists the repository's YCB folder: every NAME/model.urdf, sorted, with
// the URDF mass and which mesh synth:tabletop will use.
// The boxes a tabletop scene suggests are JSON arrays of 6 numbers in `dataset info`.
TEST(CliDataset, InfoGivesBoxesAsArrays) {
  const CliRun r = run("dataset info " + quote("synth:tabletop?object=cylinder&views=2&seed=3"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto extra = nlohmann::json::parse(r.out).at("extra");
  for (const char* key : {"workspace_bounds_m", "target_bbox_m"}) {
    ASSERT_TRUE(extra.at(key).is_array()) << extra.dump();
    ASSERT_EQ(extra.at(key).size(), 6u) << key;
    for (const auto& v : extra.at(key)) EXPECT_TRUE(v.is_number()) << key;
  }
  // Table 9's cube: 0.3 m wide, from 0.03 m below the table top (z = 0).
  EXPECT_NEAR(extra.at("workspace_bounds_m")[3].get<double>() - extra.at("workspace_bounds_m")[0].get<double>(), 0.3,
              1e-9);
  EXPECT_NEAR(extra.at("workspace_bounds_m")[2].get<double>(), -0.03, 1e-9);
  EXPECT_EQ(extra.at("object"), "cylinder");
  EXPECT_EQ(extra.at("model_unit"), "mm");
}

TEST(CliDataset, ObjectsListsTheRepositorysYcbFolder) {
  const fs::path root = fs::path(PROBGRASP_SOURCE_DIR) / "datasets/ycb";
  std::vector<std::string> expect;
  for (const auto& e : fs::directory_iterator(root))
    if (fs::exists(e.path() / "model.urdf")) expect.push_back(e.path().filename().string());
  std::sort(expect.begin(), expect.end());
  ASSERT_EQ(expect.size(), 16u) << "the repository holds 16 YCB objects";
  const CliRun r = run("dataset objects --ycb-root " + quote(root.string()));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("count"), 16);
  EXPECT_EQ(j.at("mesh_unit"), "m");
  ASSERT_EQ(j.at("objects").size(), expect.size());
  for (size_t i = 0; i < expect.size(); ++i) {
    const auto& o = j.at("objects")[i];
    EXPECT_EQ(o.at("name"), expect[i]);
    const bool visual = fs::exists(root / expect[i] / "textured_simple_reoriented.obj");
    EXPECT_EQ(o.at("visual_mesh"), visual) << expect[i];
    EXPECT_EQ(o.at("mesh"), visual ? "textured_simple_reoriented.obj" : "collision_vhacd.obj") << expect[i];
    EXPECT_GT(o.at("mass_kg").get<double>(), 0.0) << expect[i];
  }
  // Values from the URDFs: <mass value=".066"/> (banana), ".205" (chips can, no visual mesh).
  const auto find = [&](const std::string& name) {
    for (const auto& o : j.at("objects"))
      if (o.at("name") == name) return o;
    return nlohmann::json();
  };
  EXPECT_DOUBLE_EQ(find("YcbBanana").at("mass_kg").get<double>(), 0.066);
  EXPECT_EQ(find("YcbBanana").at("visual_mesh"), true);
  EXPECT_DOUBLE_EQ(find("YcbChipsCan").at("mass_kg").get<double>(), 0.205);
  EXPECT_EQ(find("YcbChipsCan").at("visual_mesh"), false);
  // Without --ycb-root (and without PROBGRASP_YCB_DIR) the compiled-in source folder is used.
  unsetenv("PROBGRASP_YCB_DIR");
  const CliRun d = run("dataset objects");
  ASSERT_EQ(d.code, 0) << d.out;
  EXPECT_EQ(nlohmann::json::parse(d.out).at("objects"), j.at("objects"));
}

TEST(CliDataset, ObjectsHonoursTheEnvironmentAndRejectsAMissingFolder) {
  const fs::path root = scratch("ycb_env");
  fs::create_directories(root / "YcbOnly");
  fs::copy_file(fs::path(PROBGRASP_SOURCE_DIR) / "datasets/ycb/YcbBanana/model.urdf", root / "YcbOnly/model.urdf");
  fs::create_directories(root / "not_an_object");  // no model.urdf: not listed
  setenv("PROBGRASP_YCB_DIR", root.c_str(), 1);
  const CliRun r = run("dataset objects");
  unsetenv("PROBGRASP_YCB_DIR");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("ycb_root"), root.string());
  ASSERT_EQ(j.at("objects").size(), 1u);
  EXPECT_EQ(j.at("objects")[0].at("name"), "YcbOnly");
  EXPECT_EQ(j.at("objects")[0].at("visual_mesh"), false);

  const CliRun missing = probgrasp::test_support::runCli("dataset objects --ycb-root /nonexistent/ycb", true);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("/nonexistent/ycb"), std::string::npos) << missing.out;
  const CliRun help = run("dataset objects --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--ycb-root"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("mass [kg]"), std::string::npos) << help.out;
}
#endif
