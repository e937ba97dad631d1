// The gripper model: configs/grippers/panda_hand.yaml against the xacro's numbers, volume
// points against box volumes, finger motion, the mesh's topology, and YAML errors.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/grasp/gripper.hpp"

namespace fs = std::filesystem;
using probgrasp::DataError;
using probgrasp::UsageError;
using namespace probgrasp::grasp;

namespace {

std::string configDir() { return std::string(PROBGRASP_SOURCE_DIR) + "/configs"; }
GripperModel panda() { return loadGripperByName("panda_hand", configDir()); }

const GripperBox& byName(const std::vector<GripperBox>& boxes, const std::string& name, int finger) {
  for (const GripperBox& b : boxes)
    if (b.name == name && b.finger == finger) return b;
  throw std::runtime_error("no box " + name);
}

// A YAML file written from a string, for the error tests.
std::string writeYaml(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "grasp_gripper";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

const char* kMinimal =
    "name: tiny\n"
    "max_opening_m: 0.08\n"
    "finger_contact_length_m: 0.02\n"
    "finger_pad_width_m: 0.02\n"
    "finger_thickness_m: 0.01\n"
    "T_flange_tcp: {xyz_m: [0, 0, 0.1], rpy_rad: [0, 0, 0]}\n"
    "palm:\n"
    "  - {name: p, centre_m: [0, 0, -0.05], rpy_rad: [0, 0, 0], size_m: [0.04, 0.12, 0.02]}\n"
    "fingers:\n"
    "  - {name: f, centre_m: [0, 0.005, 0], rpy_rad: [0, 0, 0], size_m: [0.02, 0.01, 0.02]}\n";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error("fixture text not found: " + from);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(Gripper, PandaHandMatchesTheXacro) {
  const GripperModel g = panda();
  EXPECT_EQ(g.name, "panda_hand");
  EXPECT_DOUBLE_EQ(g.max_opening_m, 0.08);
  // 1 palm box + 4 boxes per finger.
  ASSERT_EQ(g.boxes.size(), 9u);
  // Mount: Rz(-pi/4) then 0.1034 m along z, the robot config's "tool" frame.
  const Eigen::Isometry3d expected =
      Eigen::Translation3d(0, 0, 0.1034) * Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(g.T_flange_tcp.matrix().isApprox(expected.matrix(), 1e-12));
  // Rubber tip at the TCP height: hand z 0.0584 + 0.04525 = 0.10365, TCP at 0.1034.
  const GripperBox& tip = byName(g.boxes, "rubber_tip", +1);
  EXPECT_NEAR(tip.T_tcp_box.translation().z(), 0.0584 + 0.04525 - 0.1034, 1e-12);
  // Its contact face is (within 0.02 mm) at y = 0 when closed.
  EXPECT_NEAR(tip.T_tcp_box.translation().y() - tip.size_m.y() / 2, 0.0, 3e-5);
  // The palm covers the 0.04 m capsule: z_hand in [0, 0.08], x in +-0.04, y in +-0.09.
  const GripperBox& palm = byName(g.boxes, "hand_body", 0);
  EXPECT_LE(palm.T_tcp_box.translation().z() - palm.size_m.z() / 2, -0.1034);
  EXPECT_NEAR(palm.T_tcp_box.translation().z() + palm.size_m.z() / 2, 0.08 - 0.1034, 1e-12);
  EXPECT_GE(palm.size_m.x() / 2, 0.04);
  EXPECT_GE(palm.size_m.y() / 2, 0.09);
  // The right finger mirrors the left: the diagonal box rolled by -pi/6.
  const GripperBox& dl = byName(g.boxes, "diagonal_finger", +1);
  const GripperBox& dr = byName(g.boxes, "diagonal_finger", -1);
  EXPECT_NEAR(dr.T_tcp_box.translation().y(), -dl.T_tcp_box.translation().y(), 1e-15);
  const Eigen::Matrix3d Rr = Eigen::AngleAxisd(-M_PI / 6, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(dr.T_tcp_box.linear().isApprox(Rr, 1e-12));
  EXPECT_NEAR(dr.T_tcp_box.linear().determinant(), 1.0, 1e-12);
}

// Issue 14 defect 7: the checked volume must contain the hand's collision mesh
// (datasets/robots/panda/meshes/collision/hand.stl, franka_description), which is in the
// hand frame (the TCP frame + 0.1034 m along z, same axes). Every vertex must lie inside
// the palm box.
TEST(Gripper, PandaPalmBoxCoversTheHandMesh) {
  const GripperModel g = panda();
  const std::string file = std::string(PROBGRASP_SOURCE_DIR) + "/datasets/robots/panda/meshes/collision/hand.stl";
  const Eigen::Isometry3d T_tcp_hand(Eigen::Translation3d(0, 0, -0.1034));
  // The mount agrees: the hand frame is the flange turned Rz(-pi/4), the TCP 0.1034 m along it.
  EXPECT_TRUE((g.T_flange_tcp * T_tcp_hand)
                  .matrix()
                  .isApprox(Eigen::Isometry3d(Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ())).matrix(), 1e-12));
  auto inside = [&](const Eigen::Vector3d& p) {
    for (const GripperBox& b : g.boxes) {
      if (b.finger != 0) continue;
      const Eigen::Vector3d l = b.T_tcp_box.inverse() * p;
      if ((l.cwiseAbs().array() <= 0.5 * b.size_m.array() + 1e-9).all()) return true;
    }
    return false;
  };
  const probgrasp::TriangleMesh m = probgrasp::geometry::loadMesh(file);
  ASSERT_GE(m.vertexCount(), 100u) << file;
  size_t outside = 0;
  double y_max = 0;
  for (const Eigen::Vector3f& v : m.vertices) {
    const Eigen::Vector3d p = T_tcp_hand * v.cast<double>();
    y_max = std::max(y_max, std::abs(p.y()));
    if (!inside(p)) ++outside;
  }
  EXPECT_EQ(outside, 0u);
  EXPECT_GT(y_max, 0.1);  // the mesh reaches y +-0.104 (the old box stopped at 0.09)
}

TEST(Gripper, PandaHandAndWristBoxesCoverTheMeshesNearTheFlange) {
  // Every vertex of the hand's and link 7's collision meshes within 0.1 m of the flange lies
  // in the checked volume: the palm boxes (eq 108) or the wrist boxes (plane and occupied
  // voxels).
  const GripperModel g = panda();
  ASSERT_FALSE(g.wrist.empty());
  const std::string dir = std::string(PROBGRASP_SOURCE_DIR) + "/datasets/robots/panda/meshes/collision/";
  const Eigen::Isometry3d T_tcp_flange = g.T_flange_tcp.inverse();
  // hand.stl is in the hand frame (the TCP 0.1034 m back along z); link7.stl in link 7's
  // frame, 0.107 m before the flange along z (robots_fer_kinematics.yaml joint8).
  const Eigen::Isometry3d T_tcp_hand(Eigen::Translation3d(0, 0, -0.1034));
  const Eigen::Isometry3d T_tcp_link7 = T_tcp_flange * Eigen::Translation3d(0, 0, -0.107);
  auto inside = [&](const Eigen::Vector3d& p) {
    for (const std::vector<GripperBox>* set : {&g.boxes, &g.wrist})
      for (const GripperBox& b : *set) {
        if (b.finger != 0) continue;
        const Eigen::Vector3d l = b.T_tcp_box.inverse() * p;
        if ((l.cwiseAbs().array() <= 0.5 * b.size_m.array() + 1e-9).all()) return true;
      }
    return false;
  };
  for (const auto& [name, T] :
       {std::make_pair(std::string("hand.stl"), T_tcp_hand), std::make_pair(std::string("link7.stl"), T_tcp_link7)}) {
    const probgrasp::TriangleMesh m = probgrasp::geometry::loadMesh(dir + name);
    ASSERT_GE(m.vertexCount(), 100u) << name;
    size_t near = 0, outside = 0;
    for (const Eigen::Vector3f& v : m.vertices) {
      const Eigen::Vector3d p = T * v.cast<double>();
      if ((T_tcp_flange.inverse() * p).norm() > 0.1) continue;
      ++near;
      if (!inside(p)) ++outside;
    }
    EXPECT_GT(near, 40u) << name;
    EXPECT_EQ(outside, 0u) << name;
  }
}

TEST(Gripper, FingersMoveByHalfTheOpening) {
  const GripperModel g = panda();
  for (double w : {0.0, 0.03, 0.08}) {
    const auto boxes = g.boxesAt(w);
    for (size_t i = 0; i < boxes.size(); ++i) {
      const Eigen::Vector3d d = boxes[i].T_tcp_box.translation() - g.boxes[i].T_tcp_box.translation();
      EXPECT_NEAR(d.y(), boxes[i].finger * w / 2, 1e-15) << boxes[i].name;
      EXPECT_NEAR(d.x(), 0, 1e-15);
      EXPECT_NEAR(d.z(), 0, 1e-15);
      EXPECT_TRUE(boxes[i].T_tcp_box.linear().isApprox(g.boxes[i].T_tcp_box.linear()));
    }
    // The pads' contact faces sit at +-w/2 (within the xacro's 0.02 mm).
    const GripperBox& l = byName(boxes, "rubber_tip", +1);
    const GripperBox& r = byName(boxes, "rubber_tip", -1);
    EXPECT_NEAR(l.T_tcp_box.translation().y() - l.size_m.y() / 2, w / 2, 3e-5);
    EXPECT_NEAR(r.T_tcp_box.translation().y() + r.size_m.y() / 2, -w / 2, 3e-5);
  }
  EXPECT_THROW(g.boxesAt(-0.01), UsageError);
  EXPECT_THROW(g.boxesAt(0.09), UsageError);
}

TEST(Gripper, VolumePointsFillEachBoxAtTheSpacing) {
  const GripperModel g = panda();
  const double h = 0.00375;
  const auto pts = g.volumePoints(0.08, h);
  // Expected count from the box sizes: n = max(1, round(size / h)) per axis.
  size_t expected = 0;
  double volume = 0;
  for (const GripperBox& b : g.boxes) {
    size_t n = 1;
    for (int a = 0; a < 3; ++a) n *= static_cast<size_t>(std::max(1L, std::lround(b.size_m[a] / h)));
    expected += n;
    volume += b.size_m.prod();
  }
  EXPECT_EQ(pts.size(), expected);
  // The points stand for cells of about h^3: their count times h^3 is the boxes' volume
  // (within the rounding of thin boxes: the sledge is 3.8 mm thick, one layer).
  EXPECT_NEAR(pts.size() * h * h * h / volume, 1.0, 0.05);
  // Every point lies inside its box; the palm's extent is its size minus one cell.
  const auto boxes = g.boxesAt(0.08);
  size_t at = 0;
  for (const GripperBox& b : boxes) {
    int n[3];
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::lround(b.size_m[a] / h)));
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int i = 0; i < n[0] * n[1] * n[2]; ++i, ++at) {
      const Eigen::Vector3d local = b.T_tcp_box.inverse() * pts[at];
      EXPECT_TRUE((local.array().abs() <= b.size_m.array() / 2 + 1e-12).all()) << b.name;
      lo = lo.cwiseMin(local);
      hi = hi.cwiseMax(local);
    }
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(hi[a] - lo[a], b.size_m[a] * (n[a] - 1) / n[a], 1e-12) << b.name;
  }
  EXPECT_EQ(at, pts.size());
  // One point per axis at least, even for a spacing larger than every box.
  EXPECT_EQ(g.volumePoints(0.0, 1.0).size(), g.boxes.size());
  EXPECT_THROW(g.volumePoints(0.08, 0.0), UsageError);
}

TEST(Gripper, MeshIsClosedAndEnclosesTheBoxVolume) {
  const GripperModel g = panda();
  for (double w : {0.0, 0.08}) {
    const probgrasp::TriangleMesh m = g.mesh(w);
    ASSERT_EQ(m.triangleCount(), 12 * g.boxes.size());
    ASSERT_EQ(m.vertexCount(), 8 * g.boxes.size());
    // Every undirected edge is shared by exactly two triangles, once in each direction
    // (closed, consistently oriented), and V - E + F = 2 per box (each box a sphere).
    std::map<std::pair<int, int>, int> directed;
    for (const auto& t : m.triangles)
      for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
    std::set<std::pair<int, int>> undirected;
    for (const auto& [e, count] : directed) {
      EXPECT_EQ(count, 1);
      EXPECT_EQ(directed.count({e.second, e.first}), 1u);
      undirected.insert({std::min(e.first, e.second), std::max(e.first, e.second)});
    }
    const long chi = static_cast<long>(m.vertexCount()) - static_cast<long>(undirected.size()) +
                     static_cast<long>(m.triangleCount());
    EXPECT_EQ(chi, 2 * static_cast<long>(g.boxes.size()));
    // Outward orientation: the signed volume is the sum of the box volumes.
    double volume = 0;
    for (const GripperBox& b : g.boxes) volume += b.size_m.prod();
    EXPECT_NEAR(m.signedVolume(), volume, 1e-9);
  }
}

TEST(Gripper, JsonListsEveryBox) {
  const nlohmann::json j = panda().toJson();
  EXPECT_EQ(j.at("name"), "panda_hand");
  EXPECT_EQ(j.at("boxes").size(), 9u);
  EXPECT_EQ(j.at("T_flange_tcp").at("rotation").size(), 9u);
}

TEST(Gripper, YamlErrorsNameFileAndKey) {
  const std::string ok = writeYaml("ok.yaml", kMinimal);
  const GripperModel g = loadGripper(ok);
  EXPECT_EQ(g.boxes.size(), 3u);  // palm + mirrored finger pair
  auto expectError = [](const std::string& path, const std::string& key) {
    try {
      loadGripper(path);
      ADD_FAILURE() << "no error for " << key;
    } catch (const DataError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  };
  expectError(writeYaml("neg.yaml", replaced(kMinimal, "max_opening_m: 0.08", "max_opening_m: -1")), "max_opening_m");
  expectError(writeYaml("nan.yaml", replaced(kMinimal, "max_opening_m: 0.08", "max_opening_m: abc")), "max_opening_m");
  expectError(writeYaml("size.yaml", replaced(kMinimal, "size_m: [0.02, 0.01, 0.02]", "size_m: [0.02, 0, 0.02]")),
              "fingers[0].size_m");
  expectError(writeYaml("short.yaml", replaced(kMinimal, "size_m: [0.04, 0.12, 0.02]", "size_m: [0.04, 0.12]")),
              "palm[0].size_m");
  expectError(writeYaml("unknown.yaml", std::string(kMinimal) + "max_opening: 0.1\n"), "max_opening");
  expectError(writeYaml("nopalm.yaml", replaced(kMinimal, "palm:", "palmx:")), "palmx");
  expectError(writeYaml("mount.yaml", replaced(kMinimal, "rpy_rad: [0, 0, 0]}\npalm", "rpy: [0, 0, 0]}\npalm")),
              "T_flange_tcp");
  expectError(writeYaml("bad.yaml", "name: [unclosed\n"), "invalid YAML");
  expectError((fs::path(PROBGRASP_TEST_TMP) / "grasp_gripper" / "missing.yaml").string(), "not found");
  EXPECT_THROW(loadGripperByName("no_such_gripper", configDir()), UsageError);
}
