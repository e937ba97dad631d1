// `probgrasp replay ...` end to end through the binary on a small synth:tabletop scene
// (a cylinder, 4 views at 5 Hz): the policy schedule (ticks, skipped frames) against a
// hand computation, monotone frames_fused, the JSON schema, the same JSON twice apart
// from timings, and exit code 2 with no output file for bad specs and flags.
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using probgrasp::test_support::CliRun;
CliRun run(const std::string& args) { return probgrasp::test_support::runCli(args, true); }

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

fs::path scratch() {
  static const fs::path p = [] {
    const fs::path d = probgrasp::test_support::makeScratchDir("replay_cli");
    // The scene cache and the default force-closure table stay inside the test folder.
    ::setenv("PROBGRASP_CACHE_DIR", (d / "cache").c_str(), 1);
    return d;
  }();
  return p;
}

// A small force-closure table (the default one takes minutes to build).
const fs::path& table() {
  static const fs::path t = [] {
    const fs::path f = scratch() / "fc_small.bin";
    const CliRun r = run("fc-lut --out " + f.string() + " --trials 4000 --angles 46 --ratios 100");
    EXPECT_EQ(r.code, 0) << r.out;
    return f;
  }();
  return t;
}

const char* kSpec = "'synth:tabletop?object=cylinder&views=4&seed=1'";
// The cylinder (r 3 cm, h 12 cm) at (0.5, 0) on z = 0, without the table top.
const char* kBox = " --bbox 0.46,-0.04,0.005,0.54,0.04,0.13";

std::string replay(const std::string& extra, const fs::path& out) {
  return std::string("replay ") + kSpec + kBox + " --fc-lut " + table().string() + " --out " + out.string() + extra;
}

// The timeline without wall-clock numbers.
nlohmann::json withoutTimings(nlohmann::json j) {
  j.erase("timing");
  for (auto& s : j.at("steps")) s.erase("timing_ms");
  return j;
}

}  // namespace

TEST(CliReplay, TimelineFollowsThePolicyRate) {
  const fs::path out = scratch() / "t5.json";
  const CliRun r = run(replay("", out));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  EXPECT_EQ(j.at("command"), "replay");
  EXPECT_EQ(j.at("variant"), "proposed");
  EXPECT_EQ(j.at("fusion_bounds_source"), "dataset workspace_bounds_m");
  // Frames at 0, 0.2, 0.4, 0.6 s, policy at 5 Hz: one tick per frame, nothing skipped.
  const auto& steps = j.at("steps");
  ASSERT_EQ(steps.size(), 4u);
  size_t prev = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    const auto& s = steps[i];
    EXPECT_EQ(s.at("step"), i);
    EXPECT_NEAR(s.at("time_s").get<double>(), 0.2 * i, 1e-9);
    EXPECT_EQ(s.at("frame_index"), static_cast<int>(i));
    EXPECT_EQ(s.at("frames_fused"), i + 1);
    EXPECT_GE(s.at("frames_fused").get<size_t>(), prev);
    prev = s.at("frames_fused").get<size_t>();
    for (const char* key : {"best_p_fc", "candidates", "grasp_available", "top_grasp", "evaluated"})
      EXPECT_TRUE(s.contains(key)) << key;
    for (const char* key : {"pairs", "collision_free", "grasps"}) EXPECT_TRUE(s.at("candidates").contains(key)) << key;
    for (const char* key : {"integrate", "contacts", "pairs", "poses", "ik"})
      EXPECT_TRUE(s.at("timing_ms").contains(key));
    const double p = s.at("best_p_fc").get<double>();
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
    if (s.at("grasp_available").get<bool>()) {
      ASSERT_TRUE(s.at("top_grasp").is_object());
      EXPECT_GT(s.at("top_grasp").at("p_fc").get<double>(), 0.85);
    }
  }
  const auto& sum = j.at("summary");
  EXPECT_EQ(sum.at("steps"), 4);
  EXPECT_EQ(sum.at("frames_fused"), 4);
  EXPECT_EQ(sum.at("frames_skipped"), 0);
  // The summary's first grasp is the first step that says grasp_available.
  nlohmann::json first = nullptr;
  for (const auto& s : steps)
    if (s.at("grasp_available").get<bool>()) {
      first = s.at("step");
      break;
    }
  EXPECT_EQ(sum.at("first_grasp_step"), first);
}

TEST(CliReplay, SlowerPolicySkipsFramesUnlessIntegratingAll) {
  // 2.5 Hz: ticks at 0, 0.4, 0.8 s. Tick 0.4 sees frames 1 and 2 (fuses 2, skips 1);
  // tick 0.8 sees frame 3.
  const fs::path a = scratch() / "t25.json";
  CliRun r = run(replay(" --rate 2.5 --integrate latest", a));
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json j = readJson(a);
  ASSERT_EQ(j.at("steps").size(), 3u);
  EXPECT_EQ(j["steps"][0]["frames_fused"], 1);
  EXPECT_EQ(j["steps"][1]["frames_fused"], 2);
  EXPECT_EQ(j["steps"][1]["frame_index"], 2);
  EXPECT_EQ(j["steps"][1]["frames_integrated"], nlohmann::json::array({2}));
  EXPECT_EQ(j["steps"][2]["frames_fused"], 3);
  EXPECT_EQ(j["summary"]["frames_skipped"], 1);

  const fs::path b = scratch() / "t25all.json";
  r = run(replay(" --rate 2.5 --integrate all", b));
  ASSERT_EQ(r.code, 0) << r.out;
  j = readJson(b);
  ASSERT_EQ(j.at("steps").size(), 3u);
  EXPECT_EQ(j["steps"][1]["frames_integrated"], nlohmann::json::array({1, 2}));
  EXPECT_EQ(j["steps"][2]["frames_fused"], 4);
  EXPECT_EQ(j["summary"]["frames_skipped"], 0);

  // 10 Hz: a tick between frames has nothing new; the previous evaluation holds.
  const fs::path c = scratch() / "t10.json";
  r = run(replay(" --rate 10", c));
  ASSERT_EQ(r.code, 0) << r.out;
  j = readJson(c);
  ASSERT_EQ(j.at("steps").size(), 7u);
  EXPECT_FALSE(j["steps"][1]["evaluated"].get<bool>());
  EXPECT_EQ(j["steps"][1]["frames_fused"], 1);
  EXPECT_EQ(j["steps"][1]["best_p_fc"], j["steps"][0]["best_p_fc"]);
  EXPECT_EQ(j["steps"][6]["frames_fused"], 4);
}

TEST(CliReplay, SameJsonTwiceApartFromTimings) {
  const fs::path a = scratch() / "d1.json", b = scratch() / "d2.json";
  ASSERT_EQ(run(replay(" --timing", a)).code, 0);
  ASSERT_EQ(run(replay(" --timing", b)).code, 0);
  const nlohmann::json ja = readJson(a), jb = readJson(b);
  EXPECT_TRUE(ja.contains("timing"));
  EXPECT_EQ(withoutTimings(ja), withoutTimings(jb));
}

TEST(CliReplay, BadInputExitsWithUsageErrorAndNoFile) {
  const fs::path out = scratch() / "bad.json";
  const std::string lut = " --fc-lut " + table().string() + " --out " + out.string();
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {"replay 'nosuch:x'" + std::string(kBox) + lut, "nosuch"},
      {"replay 'synth:tabletop?object=pyramid&views=2'" + std::string(kBox) + lut, "pyramid"},
      {"replay 'synth:tabletop?views=2&colour=red'" + std::string(kBox) + lut, "colour"},
      {std::string("replay ") + kSpec + " --bbox 1,2,3" + lut, "--bbox"},
      {std::string("replay ") + kSpec + " --bbox 0.5,0,0,0.4,0.1,0.1" + lut, "--bbox"},
      {std::string("replay ") + kSpec + kBox + " --rate 0" + lut, "--rate"},
      {std::string("replay ") + kSpec + kBox + " --integrate some" + lut, "--integrate"},
      {std::string("replay ") + kSpec + kBox + " --evaluator magic" + lut, "magic"},
  };
  for (const auto& c : cases) {
    fs::remove(out);
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A missing --bbox is a CLI11 usage error too.
  EXPECT_EQ(run(std::string("replay ") + kSpec + lut).code, 2);
}

TEST(CliReplay, AGraspAppearsOnceTheWallsAreSeen) {
  // Low views (theta 45-80 deg from the vertical) of the noise-free recording see the
  // cylinder's wall; the deterministic antipodal evaluator then finds grasps across its
  // 6 cm diameter. The summary points at the first step that has one.
  const fs::path cfg = scratch() / "low_views.yaml";
  std::ofstream(cfg) << "cameras:\n  theta_min_deg: 45\n  theta_max_deg: 80\n";
  const fs::path out = scratch() / "walls.json";
  const std::string spec = "'synth:tabletop?object=cylinder&views=16&seed=1&gt=1&config=" + cfg.string() + "'";
  const CliRun r = run("replay " + spec + kBox + " --evaluator antipodal-energy --fc-lut " + table().string() +
                       " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  ASSERT_EQ(j.at("steps").size(), 16u);
  ASSERT_TRUE(j.at("summary").at("grasp_available").get<bool>());
  const size_t first = j["summary"]["first_grasp_step"].get<size_t>();
  for (size_t i = 0; i < first; ++i) EXPECT_FALSE(j["steps"][i]["grasp_available"].get<bool>()) << i;
  const auto& s = j["steps"][first];
  EXPECT_TRUE(s.at("grasp_available").get<bool>());
  EXPECT_EQ(j["summary"]["first_grasp_frames_fused"], s.at("frames_fused"));
  EXPECT_NEAR(j["summary"]["first_grasp_time_s"].get<double>(), 0.2 * first, 1e-9);
  const auto& g = s.at("top_grasp");
  EXPECT_TRUE(g.at("feasible").get<bool>());
  EXPECT_NEAR(g.at("width_m").get<double>(), 0.06, 0.01);  // across the diameter
  for (const auto& c : g.at("contacts")) {
    const auto& p = c.at("position_m");
    EXPECT_NEAR(std::hypot(p[0].get<double>() - 0.5, p[1].get<double>()), 0.03, 0.006);  // on the wall
  }
  EXPECT_GT(s.at("candidates").at("pairs").get<size_t>(), 0u);
}

TEST(CliReplay, SensorRateFusionReachesTheDefaultThreshold) {
  // The thesis fuses at the sensor rate (30 Hz): hundreds of frames before a grasp. Eight
  // low views of the noise-free recording, 30 frames each, all integrated: the proposed
  // variant's weights grow until a probabilistic pair passes the default P_thr = 0.85
  // across the cylinder's 6 cm diameter; before that step no grasp is offered.
  const fs::path cfg = scratch() / "low_views_rate.yaml";
  std::ofstream(cfg) << "cameras:\n  theta_min_deg: 45\n  theta_max_deg: 80\n";
  const fs::path out = scratch() / "rate.json";
  const std::string spec =
      "'synth:tabletop?object=cylinder&views=8&frames_per_view=30&seed=1&gt=1&config=" + cfg.string() + "'";
  const CliRun r =
      run("replay " + spec + kBox + " --integrate all --fc-lut " + table().string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  EXPECT_EQ(j["summary"]["sequence_frames"], 240);
  EXPECT_EQ(j["summary"]["frames_fused"], 240);
  ASSERT_TRUE(j["summary"]["grasp_available"].get<bool>());
  const size_t first = j["summary"]["first_grasp_step"].get<size_t>();
  EXPECT_GT(j["summary"]["first_grasp_frames_fused"].get<size_t>(), 60u);  // not from the first views
  for (size_t i = 0; i < first; ++i) {
    EXPECT_FALSE(j["steps"][i]["grasp_available"].get<bool>()) << i;
    EXPECT_LT(j["steps"][i]["best_p_fc"].get<double>(), 0.85) << i;
  }
  const auto& g = j["steps"][first].at("top_grasp");
  EXPECT_GT(g.at("p_fc").get<double>(), 0.85);
  EXPECT_NEAR(g.at("width_m").get<double>(), 0.06, 0.01);
  for (const auto& c : g.at("contacts")) {
    const auto& p = c.at("position_m");
    EXPECT_NEAR(std::hypot(p[0].get<double>() - 0.5, p[1].get<double>()), 0.03, 0.006);
  }
}
