// lib/report: input detection by content, the PLY reader, base64, bad input and the
// written folder (its data files decoded back and compared with the inputs).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/surface_io.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/report/base64.hpp"
#include "probgrasp/report/inputs.hpp"
#include "probgrasp/report/ply_reader.hpp"
#include "probgrasp/report/report.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;
using namespace probgrasp::report;

namespace {

fs::path tmpDir(const std::string& name) {
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / "report" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path writeFile(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The message of the DataError / UsageError `f` throws ("" when it does not throw).
template <class E, class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

// An independent base64 decoder (RFC 4648 alphabet), to read the report's buffers back.
std::string unbase64(const std::string& s) {
  static const std::string abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : s) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<unsigned>(abc.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return out;
}

/// PG.report of a written report (data/report.js is "PG.report = {...};").
nlohmann::json pageJson(const fs::path& dir) {
  std::string js = readFile(dir / "data" / "report.js");
  const size_t a = js.find('{'), b = js.rfind('}');
  return nlohmann::json::parse(js.substr(a, b - a + 1));
}

/// The bytes of buffer `id` of a written report.
std::string bufferBytes(const fs::path& dir, const std::string& id) {
  const std::string js = readFile(dir / "data" / (id + ".js"));
  const size_t a = js.find("b64: '") + 6, b = js.rfind('\'');
  return unbase64(js.substr(a, b - a));
}

ReportParams params(const fs::path& out, std::vector<std::string> inputs) {
  ReportParams p;
  p.inputs = std::move(inputs);
  p.out_dir = out;
  p.config_dir = std::string(PROBGRASP_SOURCE_DIR) + "/configs";
  return p;
}

}  // namespace

TEST(ReportBase64, Rfc4648Vectors) {
  // RFC 4648 section 10.
  const std::pair<const char*, const char*> v[] = {{"", ""},
                                                   {"f", "Zg=="},
                                                   {"fo", "Zm8="},
                                                   {"foo", "Zm9v"},
                                                   {"foob", "Zm9vYg=="},
                                                   {"fooba", "Zm9vYmE="},
                                                   {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : v) EXPECT_EQ(base64(in, std::strlen(in)), out) << in;
  const unsigned char bytes[] = {0x00, 0xff, 0xfe, 0x80, 0x7f};
  EXPECT_EQ(unbase64(base64(bytes, 5)), std::string(reinterpret_cast<const char*>(bytes), 5));
}

TEST(ReportInputs, DetectsEveryKindByContent) {
  const fs::path d = tmpDir("detect");
  // The file names say nothing: only the content decides.
  EXPECT_EQ(detectInput(writeFile(d / "a", R"({"kind": "probgrasp-eval-results", "results": []})").string()).kind,
            InputKind::EvalResults);
  const std::pair<const char*, InputKind> commands[] = {{"montecarlo", InputKind::MonteCarlo},
                                                        {"control fig41", InputKind::Fig41},
                                                        {"robot collision-map bench", InputKind::CollisionBench},
                                                        {"grasp", InputKind::Grasp},
                                                        {"replay", InputKind::Replay},
                                                        {"nbv", InputKind::Nbv},
                                                        {"fuse", InputKind::Fuse}};
  for (const auto& [c, k] : commands)
    EXPECT_EQ(detectInput(writeFile(d / "b", std::string(R"({"command": ")") + c + "\"}").string()).kind, k) << c;
  const auto sim =
      detectInput(writeFile(d / "c", "{\"outcome\": \"success\", \"ST\": 1}\n\n{\"outcome\": \"abort\"}\n").string());
  EXPECT_EQ(sim.kind, InputKind::SimTrials);
  ASSERT_EQ(sim.json.size(), 2u);
  EXPECT_EQ(sim.json[1]["outcome"], "abort");
  EXPECT_EQ(detectInput(writeFile(d / "d.json", "ply\nformat ascii 1.0\nend_header\n").string()).kind, InputKind::Ply);
  EXPECT_EQ(detectInput(writeFile(d / "e.ply", std::string("PGVOLUME\x01\0\0\0", 12)).string()).kind,
            InputKind::Volume);
  EXPECT_EQ(detectInput("synth:bin?fill=low&material=matte").kind, InputKind::Dataset);
}

TEST(ReportInputs, BadInputNamesTheFileAndTheField) {
  const fs::path d = tmpDir("bad");
  const std::string unknown = writeFile(d / "u.json", R"({"command": "frobnicate"})").string();
  std::string e = errorOf<DataError>([&] { detectInput(unknown); });
  EXPECT_NE(e.find(unknown), std::string::npos) << e;
  EXPECT_NE(e.find("command"), std::string::npos) << e;
  EXPECT_NE(e.find("frobnicate"), std::string::npos) << e;
  e = errorOf<DataError>([&] { detectInput(writeFile(d / "k.json", R"({"kind": "other"})").string()); });
  EXPECT_NE(e.find("kind"), std::string::npos) << e;
  e = errorOf<DataError>([&] { detectInput(writeFile(d / "n.json", R"({"x": 1})").string()); });
  EXPECT_NE(e.find("command: missing"), std::string::npos) << e;
  e = errorOf<DataError>([&] { detectInput(writeFile(d / "l.jsonl", "{\"outcome\": 1}\n{oops\n").string()); });
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  e = errorOf<DataError>([&] { detectInput(writeFile(d / "t.txt", "hello").string()); });
  EXPECT_NE(e.find("not JSON"), std::string::npos) << e;
  e = errorOf<DataError>([&] { detectInput((d / "missing.json").string()); });
  EXPECT_NE(e.find("file not found"), std::string::npos) << e;
  e = errorOf<DataError>([&] { detectInput(writeFile(d / "empty", "").string()); });
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
}

TEST(ReportPly, ReadsAsciiFacesAndBinaryMixedTypes) {
  const fs::path d = tmpDir("ply");
  // A quad and a triangle: fan triangulation gives (0,1,2), (0,2,3), (1,2,3).
  const PlyData a = readPly(writeFile(d / "a.ply",
                                      "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\n"
                                      "property float y\nproperty float z\nproperty uchar red\nelement face 2\n"
                                      "property list uchar int vertex_indices\nend_header\n"
                                      "0 0 0 10\n1 0 0 20\n1 1 0 30\n0 1 0.5 255\n4 0 1 2 3\n3 1 2 3\n"));
  ASSERT_EQ(a.vertex_count, 4u);
  EXPECT_FLOAT_EQ(a.vertex.at("z")[3], 0.5f);
  EXPECT_FLOAT_EQ(a.vertex.at("red")[3], 255.f);
  const std::vector<std::uint32_t> tris = {0, 1, 2, 0, 2, 3, 1, 2, 3};
  EXPECT_EQ(a.triangles, tris);

  // Binary: double x, float y, short z, uchar q per vertex.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty float y\n"
      "property short z\nproperty uchar q\nend_header\n";
  auto put = [&bin](const auto v) { bin.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put(1.25);
  put(-2.5f);
  put(static_cast<std::int16_t>(-7));
  put(static_cast<std::uint8_t>(200));
  put(3.0);
  put(4.0f);
  put(static_cast<std::int16_t>(9));
  put(static_cast<std::uint8_t>(1));
  const PlyData b = readPly(writeFile(d / "b.ply", bin));
  EXPECT_EQ(b.vertex_properties, (std::vector<std::string>{"x", "y", "z", "q"}));
  EXPECT_FLOAT_EQ(b.vertex.at("x")[0], 1.25f);
  EXPECT_FLOAT_EQ(b.vertex.at("y")[0], -2.5f);
  EXPECT_FLOAT_EQ(b.vertex.at("z")[0], -7.f);
  EXPECT_FLOAT_EQ(b.vertex.at("q")[0], 200.f);
  EXPECT_FLOAT_EQ(b.vertex.at("z")[1], 9.f);
  EXPECT_TRUE(b.triangles.empty());

  // Truncated: the error names the file and the vertex.
  const std::string cut = bin.substr(0, bin.size() - 3);
  const std::string e = errorOf<DataError>([&] { readPly(writeFile(d / "c.ply", cut)); });
  EXPECT_NE(e.find("c.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 1"), std::string::npos) << e;
  EXPECT_NE(errorOf<DataError>([&] {
              readPly(writeFile(d / "e.ply", "ply\nformat binary_big_endian 1.0\nend_header\n"));
            }).find("binary_big_endian"),
            std::string::npos);
  EXPECT_NE(errorOf<DataError>([&] {
              readPly(writeFile(d / "f.ply",
                                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement face 1\n"
                                "property list uchar int vertex_indices\nend_header\n0\n3 0 1 2\n"));
            }).find("out of range"),
            std::string::npos);
}

TEST(ReportPly, ReadsTheSurfaceClouds) {
  const fs::path d = tmpDir("surface");
  std::vector<fusion::SurfacePoint> pts(3);
  for (int i = 0; i < 3; ++i) {
    pts[static_cast<size_t>(i)].position = {0.1f * i, 0.2f, -0.3f * i};
    pts[static_cast<size_t>(i)].normal = {0, 0, 1};
    pts[static_cast<size_t>(i)].sigma = 0.5f + i;
    pts[static_cast<size_t>(i)].weight = 2.f * i;
  }
  for (bool ascii : {false, true}) {
    const fs::path f = d / (ascii ? "a.ply" : "b.ply");
    fusion::writeSurfacePly(f, pts, ascii);
    const PlyData p = readPly(f);
    ASSERT_EQ(p.vertex_count, 3u);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_FLOAT_EQ(p.vertex.at("x")[i], pts[i].position.x());
      EXPECT_FLOAT_EQ(p.vertex.at("z")[i], pts[i].position.z());
      EXPECT_FLOAT_EQ(p.vertex.at("sigma")[i], pts[i].sigma);
      EXPECT_FLOAT_EQ(p.vertex.at("weight")[i], pts[i].weight);
    }
  }
}

TEST(ReportWrite, CloudBuffersRoundTripAndDecimate) {
  const fs::path d = tmpDir("write");
  std::vector<fusion::SurfacePoint> pts(1000);
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i].position = {0.001f * static_cast<float>(i), 0.f, 0.5f};
    pts[i].normal = {0, 0, 1};
    pts[i].sigma = static_cast<float>(i % 17);
    pts[i].weight = 1;
  }
  fusion::writeSurfacePly(d / "c.ply", pts);
  ReportParams p = params(d / "rep", {(d / "c.ply").string()});
  p.max_points = 300;  // every ceil(1000/300) = 4th point: 250 remain
  const nlohmann::json summary = writeReport(p);
  EXPECT_TRUE(fs::exists(d / "rep" / "index.html"));
  EXPECT_TRUE(fs::exists(d / "rep" / "assets" / "three.min.js"));
  EXPECT_TRUE(fs::exists(d / "rep" / "assets" / "OrbitControls.js"));
  EXPECT_TRUE(fs::exists(d / "rep" / "assets" / "report.js"));
  const nlohmann::json page = pageJson(d / "rep");
  ASSERT_EQ(page["layers"].size(), 1u);
  const auto& layer = page["layers"][0];
  EXPECT_EQ(layer["count"], 250);
  EXPECT_EQ(layer["decimated_from"], 1000);
  const std::string xyz = bufferBytes(d / "rep", layer["position"]);
  const std::string sigma = bufferBytes(d / "rep", layer["sigma"]);
  ASSERT_EQ(xyz.size(), 250u * 12);
  ASSERT_EQ(sigma.size(), 250u * 4);
  for (size_t k = 0; k < 250; ++k) {
    float v[3], s;
    std::memcpy(v, xyz.data() + 12 * k, 12);
    std::memcpy(&s, sigma.data() + 4 * k, 4);
    EXPECT_EQ(v[0], pts[4 * k].position.x());
    EXPECT_EQ(v[2], 0.5f);
    EXPECT_EQ(s, pts[4 * k].sigma);
  }
  // The index loads every buffer's script and the page script last.
  const std::string html = readFile(d / "rep" / "index.html");
  EXPECT_NE(html.find("data/" + layer["sigma"].get<std::string>() + ".js"), std::string::npos);
  EXPECT_LT(html.find("data/report.js"), html.find("assets/report.js"));
  EXPECT_EQ(html.find("http"), std::string::npos) << "no network at view time";
  EXPECT_EQ(summary["layers"], 1);
}

TEST(ReportWrite, PlyWithoutSigmaIsASectionSayingSo) {
  const fs::path d = tmpDir("nosigma");
  writeFile(d / "p.ply",
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
            "end_header\n0 0 0\n1 1 1\n");
  writeReport(params(d / "rep", {(d / "p.ply").string()}));
  const nlohmann::json page = pageJson(d / "rep");
  ASSERT_EQ(page["sections"].size(), 1u);
  const std::string notes = page["sections"][0]["notes"].dump();
  EXPECT_NE(notes.find("no 'sigma' vertex property"), std::string::npos) << notes;
  EXPECT_FALSE(page["layers"][0].contains("sigma"));
}

TEST(ReportWrite, BadInputLeavesNoFolder) {
  const fs::path d = tmpDir("noout");
  writeFile(d / "u.json", R"({"command": "frobnicate"})");
  writeFile(d / "p.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n");
  EXPECT_THROW(writeReport(params(d / "rep", {(d / "u.json").string()})), DataError);
  EXPECT_FALSE(fs::exists(d / "rep"));
  const std::string e = errorOf<DataError>([&] { writeReport(params(d / "rep", {(d / "p.ply").string()})); });
  EXPECT_NE(e.find("vertex.y"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(d / "rep"));
  // A folder that is not a report is never replaced.
  writeFile(d / "precious.txt", "keep");
  writeFile(d / "ok.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
            "end_header\n0 0 0\n");
  EXPECT_THROW(writeReport(params(d, {(d / "ok.ply").string()})), UsageError);
  EXPECT_EQ(readFile(d / "precious.txt"), "keep");
  EXPECT_THROW(writeReport(params(d / "rep", {})), UsageError);
  ReportParams p = params(d / "rep", {(d / "ok.ply").string()});
  p.three_dir = (d / "nothree").string();
  EXPECT_NE(errorOf<DataError>([&] { writeReport(p); }).find("libjs-three"), std::string::npos);
}

TEST(ReportWrite, EvalTablesAreTheTableCommandsCells) {
  const fs::path d = tmpDir("eval");
  // One scene, one variant: 8 of 10 points inliers (distance sum 8 mm), 9 of 12 GT points
  // covered; ME = 3 mm / 10 points, WE = 2 mm / 4.
  const nlohmann::json r = {{"scene", "s1"},
                            {"variant", "proposed"},
                            {"category", "matte"},
                            {"bin", "low"},
                            {"n_points", 10},
                            {"n_gt_points", 12},
                            {"counts",
                             {{"n_inliers", 8},
                              {"n_outliers", 2},
                              {"n_gt_inliers", 9},
                              {"inlier_distance_sum_mm", 8.0},
                              {"me_n", 10},
                              {"error_sum_mm", 3.0},
                              {"weighted_error_sum_mm", 2.0},
                              {"weight_sum", 4.0}}}};
  writeFile(d / "r.json", nlohmann::json({{"kind", "probgrasp-eval-results"}, {"results", {r}}}).dump());
  writeReport(params(d / "rep", {(d / "r.json").string()}));
  const nlohmann::json s = pageJson(d / "rep")["sections"][0];
  EXPECT_EQ(s["type"], "eval");
  // Table 4 row: point distance 8/8 = 1.00 mm, outliers 2/12 = 16.7 % (THESIS-NOTES note 7:
  // relative to |S|, the GT points), completeness 9/12 = 75.0 %, F = 2 (1 - o) sc / (1 - o + sc)
  // = 2 (5/6)(3/4) / (19/12) = 78.9 % (eq 56).
  const auto& row = s["table4"]["rows"][0];
  EXPECT_EQ(row[0], "Low");
  EXPECT_EQ(row[2], "1.00");
  EXPECT_EQ(row[3], "16.7");
  EXPECT_EQ(row[4], "75.0");
  EXPECT_EQ(row[5], "78.9");
  // Table 5: ME 0.300 mm, WE 0.500 mm, WE/ME 1.667.
  EXPECT_EQ(s["table5"]["rows"][0], (nlohmann::json{"proposed", "0.300", "0.500", "1.667"}));
}

namespace {
/// The first layer of `kind` whose name contains `needle`.
const nlohmann::json* layerNamed(const nlohmann::json& page, const std::string& needle, const std::string& kind = "") {
  for (const auto& l : page["layers"])
    if (l["name"].get<std::string>().find(needle) != std::string::npos && (kind.empty() || l["kind"] == kind))
      return &l;
  return nullptr;
}
std::vector<float> floatsOf(const fs::path& rep, const nlohmann::json& id) {
  const std::string b = bufferBytes(rep, id.get<std::string>());
  std::vector<float> v(b.size() / 4);
  std::memcpy(v.data(), b.data(), b.size());
  return v;
}
}  // namespace

TEST(ReportWrite, GraspsAreGripperWireframesColouredByPfc) {
  const fs::path d = tmpDir("grasp");
  const auto makeGrasp = [](double x, double p) {
    return nlohmann::json{{"pose", {{"position_m", {x, 0.0, 0.1}}, {"rotation", {1, 0, 0, 0, 1, 0, 0, 0, 1}}}},
                          {"approach", {0, 0, 1}},
                          {"width_m", 0.04},
                          {"p_fc", p},
                          {"feasible", true},
                          {"contacts", {{{"position_m", {x, 0.02, 0.1}}}, {{"position_m", {x, -0.02, 0.1}}}}}};
  };
  const nlohmann::json g = {{"command", "grasp"},
                            {"gripper", "panda_hand"},
                            {"bbox_m", {0, -0.1, 0, 0.2, 0.1, 0.2}},
                            {"grasps", {makeGrasp(0.05, 0.9), makeGrasp(0.15, 0.4)}},
                            {"parameters", {{"poses", {{"opening_margin_m", 0.005}, {"open_to_max", false}}}}}};
  writeFile(d / "g.json", g.dump());
  writeReport(params(d / "rep", {(d / "g.json").string()}));
  const nlohmann::json page = pageJson(d / "rep");
  const auto* lines = layerNamed(page, "(grippers)", "lines");
  ASSERT_NE(lines, nullptr);
  const grasp::GripperModel hand =
      grasp::loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  // Per grasp: 12 edges per box, 2 vertices each, and the contact segment.
  const size_t per = hand.boxes.size() * 24 + 2;
  EXPECT_EQ((*lines)["count"], 2 * per);
  const auto values = floatsOf(d / "rep", (*lines)["value"]);
  const auto xyz = floatsOf(d / "rep", (*lines)["position"]);
  ASSERT_EQ(values.size(), 2 * per);
  EXPECT_FLOAT_EQ(values.front(), 0.9f);
  EXPECT_FLOAT_EQ(values.back(), 0.4f);
  // The contact segment closes each grasp's block: (x, +-0.02, 0.1).
  EXPECT_FLOAT_EQ(xyz[3 * (per - 2) + 1], 0.02f);
  EXPECT_FLOAT_EQ(xyz[3 * (per - 1) + 1], -0.02f);
  // Every gripper vertex of the first grasp lies within the hand's reach of its TCP.
  for (size_t k = 0; k < per; ++k) EXPECT_LT(std::abs(xyz[3 * k] - 0.05f), 0.15f);
  const auto* labels = layerNamed(page, "(labels)", "labels");
  ASSERT_NE(labels, nullptr);
  EXPECT_EQ((*labels)["labels"][0]["text"], "#1 0.900");
  EXPECT_EQ((*labels)["labels"][1]["text"], "#2 0.400");
  EXPECT_EQ(pageJson(d / "rep")["sections"][0]["grasps"]["rows"][1][1], 0.4);
}

TEST(ReportWrite, ViewCandidatesAreFrustaColouredByUtility) {
  const fs::path d = tmpDir("nbv");
  const nlohmann::json n = {
      {"command", "nbv"},
      {"candidates",
       {{{"pose", {{"position_m", {0, 0, 1}}, {"rotation", {1, 0, 0, 0, 1, 0, 0, 0, 1}}}}, {"utility", 1.0}},
        {{"T_W_C", {1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1}}, {"utility", 3.0}},
        {{"utility", 2.0}}}},
      {"chosen", 1}};
  writeFile(d / "n.json", n.dump());
  writeReport(params(d / "rep", {(d / "n.json").string()}));
  const nlohmann::json page = pageJson(d / "rep");
  const auto* v = layerNamed(page, "view candidates");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ((*v)["count"], 2 * 16);  // 8 segments per frustum, the pose-less one skipped
  EXPECT_EQ((*v)["range"], (nlohmann::json{1.0, 3.0}));
  const auto xyz = floatsOf(d / "rep", (*v)["position"]);
  EXPECT_FLOAT_EQ(xyz[16 * 3 + 0], 0.5f);  // the second frustum's apex: T_W_C's translation
  EXPECT_FLOAT_EQ(xyz[16 * 3 + 2], 1.0f);
  EXPECT_NE(page["sections"][0]["notes"].dump().find("1 candidates without a readable pose"), std::string::npos);
  EXPECT_NE(layerNamed(page, "chosen view"), nullptr);
}

TEST(ReportWrite, VolumeSurfaceStartsAtItsSigmaThreshold) {
  const fs::path d = tmpDir("volume");
  // A plane z = 5.5 voxels: mu changes sign between k = 5 and 6 in every column.
  fusion::TsdfVolume vol(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.008)), 0.001, 0.003,
                         {0.f, 0.f, 0.f, 0.f}, 1e8, true);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) vol.setVoxel({i, j, k}, {static_cast<float>(5.5 - k) / 3.f, 4.f + i, 0.f, 0.f});
  vol.metadata = {{"variant", "proposed"}, {"parameters", {{"sigma_threshold_normalized", 0.45}}}};
  fusion::saveVolume(vol, d / "v.pgv");
  writeReport(params(d / "rep", {(d / "v.pgv").string()}));
  const nlohmann::json page = pageJson(d / "rep");
  const auto* cloud = layerNamed(page, "v.pgv", "points");
  ASSERT_NE(cloud, nullptr);
  EXPECT_EQ((*cloud)["count"], 64);  // one crossing per (i, j) column
  EXPECT_DOUBLE_EQ((*cloud)["sigma_threshold"].get<double>(), 0.45);
  // sigma = sqrt(1 / min(W1, W2)) with W = 4 + i: 0.5 ... 0.302.
  const auto sigma = floatsOf(d / "rep", (*cloud)["sigma"]);
  const float lo = *std::min_element(sigma.begin(), sigma.end()), hi = *std::max_element(sigma.begin(), sigma.end());
  EXPECT_NEAR(hi, 0.5f, 1e-6);
  EXPECT_NEAR(lo, 1.0f / std::sqrt(11.f), 1e-6);
  EXPECT_NE(layerNamed(page, "volume bounds"), nullptr);
}

// The real shapes: tests/data/report holds trimmed outputs of `probgrasp nbv` and
// `probgrasp sim` (see its README). A missing fixture fails the test.
namespace {
fs::path realFixture(const std::string& name) {
  const fs::path p = fs::path(PROBGRASP_SOURCE_DIR) / "tests" / "data" / "report" / name;
  EXPECT_TRUE(fs::exists(p)) << p;
  return p;
}
const nlohmann::json& sectionOfType(const nlohmann::json& page, const std::string& type) {
  for (const auto& s : page["sections"])
    if (s["type"] == type) return s;
  ADD_FAILURE() << "no section of type " << type;
  static const nlohmann::json none = nlohmann::json::object();
  return none;
}
}  // namespace

TEST(ReportRealOutputs, NbvJsonShowsCostRankAndTheCurrentView) {
  const fs::path src = realFixture("nbv_real.json");
  EXPECT_EQ(detectInput(src.string()).kind, InputKind::Nbv);
  const nlohmann::json n = nlohmann::json::parse(readFile(src));
  const fs::path d = tmpDir("real_nbv");
  writeReport(params(d / "rep", {src.string()}));
  const nlohmann::json page = pageJson(d / "rep");
  const auto& s = sectionOfType(page, "nbv");
  const auto& cols = s["candidates"]["columns"];
  const auto col = [&cols](const std::string& c) {
    return static_cast<size_t>(std::find(cols.begin(), cols.end(), c) - cols.begin());
  };
  ASSERT_LT(col("cost_rad"), cols.size());
  ASSERT_EQ(s["candidates"]["rows"].size(), n["candidates"].size());
  for (size_t i = 0; i < n["candidates"].size(); ++i) {
    const auto& row = s["candidates"]["rows"][i];
    const auto& c = n["candidates"][i];
    EXPECT_EQ(row[col("cost_rad")], c["cost_rad"]);
    EXPECT_EQ(row[col("utility")], c["utility"]);
    EXPECT_EQ(row[col("theta_deg")], c["theta_deg"]);
    // rank = 1 + the position of the candidate's index in `ranking`
    const auto& rk = n["ranking"];
    const size_t pos = static_cast<size_t>(std::find(rk.begin(), rk.end(), c["index"]) - rk.begin());
    EXPECT_EQ(row[col("rank")], pos + 1);
  }
  const auto* cands = layerNamed(page, "view candidates");
  ASSERT_NE(cands, nullptr);
  EXPECT_EQ((*cands)["count"], 16 * n["candidates"].size());
  // The real poses are 4x4 row arrays: each frustum's apex is the candidate's position_m.
  const auto xyz = floatsOf(d / "rep", (*cands)["position"]);
  for (size_t i = 0; i < n["candidates"].size(); ++i)
    for (size_t a = 0; a < 3; ++a)
      EXPECT_FLOAT_EQ(xyz[16 * 3 * i + a], n["candidates"][i]["position_m"][a].get<float>()) << i;
  EXPECT_NE(layerNamed(page, "current view"), nullptr);
  EXPECT_NE(layerNamed(page, "chosen view"), nullptr);
  EXPECT_NE(layerNamed(page, "target box"), nullptr);
  EXPECT_NE(s["notes"].dump().find("candidate " + n["chosen"].dump()), std::string::npos) << s["notes"];
}

TEST(ReportRealOutputs, SimTrialsGiveTable10AndFig50Boxes) {
  const fs::path src = realFixture("sim_trials_real.jsonl");
  EXPECT_EQ(detectInput(src.string()).kind, InputKind::SimTrials);
  std::vector<nlohmann::json> trials;
  std::istringstream lines(readFile(src));
  for (std::string l; std::getline(lines, l);)
    if (!l.empty()) trials.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(trials.size(), 4u);
  const fs::path d = tmpDir("real_sim");
  writeReport(params(d / "rep", {src.string()}));
  const nlohmann::json page = pageJson(d / "rep");
  const auto& s = sectionOfType(page, "sim");
  EXPECT_EQ(s["table10"]["rows"].size(), 2u);  // (single, circular), (single, initial-view)
  EXPECT_EQ(s["table10"]["columns"].dump().find("seed"), std::string::npos) << s["table10"]["columns"];
  // Fig 50: every (policy, stage) of the trials, with two trials each: min, max, median =
  // the mean, q25 = min + (max - min) / 4, q75 = min + 3 (max - min) / 4.
  size_t boxes = 0;
  for (const auto& b : s["fig50"]) {
    std::vector<double> v;
    for (const auto& t : trials)
      if (t["policy"] == b["policy"])
        v.push_back(t["wall"]["stage_total_ms"][b["stage"].get<std::string>()].get<double>());
    ASSERT_EQ(v.size(), 2u);
    const double lo = std::min(v[0], v[1]), hi = std::max(v[0], v[1]);
    EXPECT_DOUBLE_EQ(b["min_ms"].get<double>(), lo);
    EXPECT_DOUBLE_EQ(b["max_ms"].get<double>(), hi);
    EXPECT_NEAR(b["median_ms"].get<double>(), 0.5 * (lo + hi), 1e-9);
    EXPECT_NEAR(b["q25_ms"].get<double>(), lo + 0.25 * (hi - lo), 1e-9);
    EXPECT_NEAR(b["q75_ms"].get<double>(), lo + 0.75 * (hi - lo), 1e-9);
    ++boxes;
  }
  size_t expected = 0;
  for (const char* p : {"circular", "initial-view"})
    for (const auto& t : trials)
      if (t["policy"] == p) {
        expected += t["wall"]["stage_total_ms"].size();
        break;
      }
  EXPECT_EQ(boxes, expected);
  // Without wall times (--no-wall-times) the section says why Fig 50 is missing.
  nlohmann::json no_wall = trials[0];
  no_wall.erase("wall");
  writeFile(d / "nw.jsonl", no_wall.dump() + "\n");
  writeReport(params(d / "rep2", {(d / "nw.jsonl").string()}));
  const nlohmann::json page2 = pageJson(d / "rep2");
  const auto& s2 = sectionOfType(page2, "sim");
  EXPECT_TRUE(s2["fig50"].empty());
  EXPECT_NE(s2["notes"].dump().find("--no-wall-times"), std::string::npos);
}
