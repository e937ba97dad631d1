// Mesh loading (OBJ with polygons and groups, STL ascii/binary, PLY, DAE with node
// transforms), PLY writing, bad files, and the repository's YCB banana.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "mesh_checks.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "repo_data.hpp"

namespace probgrasp::geometry {
namespace {

namespace fs = std::filesystem;
using test::closedOrientedProblem;

fs::path tmpDir() {
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "geometry_mesh_io";
  fs::create_directories(dir);
  return dir;
}

fs::path writeText(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// Triangles as position triples, rotated so the lexicographically smallest vertex comes
/// first (orientation preserved): equal sets mean the same surface, any vertex order.
std::multiset<std::array<float, 9>> canonical(const TriangleMesh& m) {
  std::multiset<std::array<float, 9>> out;
  for (const auto& t : m.triangles) {
    std::array<std::array<float, 3>, 3> p;
    for (int c = 0; c < 3; ++c) p[c] = {m.vertices[t[c]].x(), m.vertices[t[c]].y(), m.vertices[t[c]].z()};
    const int first = static_cast<int>(std::min_element(p.begin(), p.end()) - p.begin());
    std::array<float, 9> key;
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) key[3 * c + d] = p[(first + c) % 3][d];
    out.insert(key);
  }
  return out;
}

// A unit cube as six quads in two groups and two objects, 1-based indices, some negative
// (relative) indices and vertex/texture/normal triplets, as CAD exporters write them.
const char* kCubeObj = R"(# cube
o cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vt 0 0
vn 0 0 1
g bottom_and_top
f 1 4 3 2
f 5/1/1 6/1/1 7/1/1 8/1/1
g sides
f 1 2 6 5
f 2 3 7 6
o more
f 3 4 8 7
f -8 -4 -1 -5
)";

TEST(MeshIo, ObjQuadsGroupsAndObjectsAreTriangulatedAndMerged) {
  const fs::path p = writeText("cube.obj", kCubeObj);
  const TriangleMesh m = loadMesh(p.string());
  EXPECT_EQ(m.vertexCount(), 8u);  // welded across groups
  EXPECT_EQ(m.triangleCount(), 12u);
  EXPECT_EQ(closedOrientedProblem(m), "");
  EXPECT_NEAR(m.signedVolume(), 1.0, 1e-9);
  EXPECT_NEAR(m.surfaceArea(), 6.0, 1e-9);
  // scale_to_m (ROBI CAD models are in millimetres).
  const TriangleMesh mm = loadMesh(p.string(), 0.001);
  EXPECT_NEAR(mm.signedVolume(), 1e-9, 1e-15);
  EXPECT_NEAR(mm.bounds().max().x(), 0.001, 1e-9);
}

TEST(MeshIo, ObjConcavePolygonsTriangulateToTheirArea) {
  // An L-shaped prism (three unit squares, height 0.5) with hexagonal, concave caps.
  const fs::path p = writeText("ell.obj", R"(v 0 0 0
v 2 0 0
v 2 1 0
v 1 1 0
v 1 2 0
v 0 2 0
v 0 0 0.5
v 2 0 0.5
v 2 1 0.5
v 1 1 0.5
v 1 2 0.5
v 0 2 0.5
g caps
f 6 5 4 3 2 1
f 7 8 9 10 11 12
g walls
f 1 2 8 7
f 2 3 9 8
f 3 4 10 9
f 4 5 11 10
f 5 6 12 11
f 6 1 7 12
)");
  const TriangleMesh m = loadMesh(p.string());
  EXPECT_EQ(m.triangleCount(), 2u * 4 + 6u * 2);
  EXPECT_EQ(closedOrientedProblem(m), "");
  EXPECT_NEAR(m.signedVolume(), 1.5, 1e-9);
  EXPECT_NEAR(m.surfaceArea(), 2 * 3 + 8 * 0.5, 1e-9);
}

std::string asciiStl(const TriangleMesh& m) {
  std::ostringstream s;
  s.precision(9);
  s << "solid box\n";
  for (size_t i = 0; i < m.triangleCount(); ++i) {
    const auto n = m.faceNormal(i);
    s << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int c = 0; c < 3; ++c) {
      const auto& v = m.vertices[m.triangles[i][c]];
      s << "   vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid box\n";
  return s.str();
}

std::string binaryStl(const TriangleMesh& m) {
  std::string s(80, ' ');
  s.replace(0, 10, "probgrasp ");
  auto put = [&](const void* p, size_t n) { s.append(static_cast<const char*>(p), n); };
  const std::uint32_t count = static_cast<std::uint32_t>(m.triangleCount());
  put(&count, 4);  // x86: little-endian as STL requires
  for (size_t i = 0; i < m.triangleCount(); ++i) {
    const Eigen::Vector3f n = m.faceNormal(i);
    put(n.data(), 12);
    for (int c = 0; c < 3; ++c) put(m.vertices[m.triangles[i][c]].data(), 12);
    const std::uint16_t attr = 0;
    put(&attr, 2);
  }
  return s;
}

TEST(MeshIo, StlAsciiAndBinaryGiveTheSameClosedMesh) {
  const TriangleMesh box = makeBox({0.25, 0.5, 0.125});  // exactly representable
  const TriangleMesh a = loadMesh(writeText("box_ascii.stl", asciiStl(box)).string());
  const TriangleMesh b = loadMesh(writeText("box_binary.stl", binaryStl(box)).string());
  for (const TriangleMesh* m : {&a, &b}) {
    EXPECT_EQ(m->vertexCount(), 8u);  // STL repeats vertices per facet: welded
    EXPECT_EQ(closedOrientedProblem(*m), "");
    EXPECT_EQ(canonical(*m), canonical(box));
  }
}

TEST(MeshIo, PlyRoundTripBinaryAndAsciiIsLossless) {
  const TriangleMesh gear = makeGear(0.03, 0.037, 0.01, 9, 0.007);  // irrational coordinates
  for (bool ascii : {false, true}) {
    const fs::path p = tmpDir() / (ascii ? "gear_ascii.ply" : "gear_binary.ply");
    writeMeshPly(gear, p.string(), ascii);
    const TriangleMesh back = loadMesh(p.string());
    EXPECT_EQ(back.vertexCount(), gear.vertexCount()) << ascii;
    EXPECT_EQ(canonical(back), canonical(gear)) << ascii;
    EXPECT_EQ(closedOrientedProblem(back), "") << ascii;
  }
}

TEST(MeshIo, BinaryPlyLayoutIsLittleEndianFloatsAndIntLists) {
  TriangleMesh m;
  m.vertices = {{1.5f, -2.0f, 0.1f}, {0, 0, 0}, {3, 4, 5}};
  m.triangles = {{0, 1, 2}};
  const fs::path p = tmpDir() / "tiny.ply";
  writeMeshPly(m, p.string());
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string end = "end_header\n";
  const size_t body = bytes.find(end) + end.size();
  ASSERT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
  ASSERT_NE(bytes.find("element vertex 3\n"), std::string::npos);
  ASSERT_NE(bytes.find("element face 1\n"), std::string::npos);
  ASSERT_EQ(bytes.size(), body + 3 * 12 + 1 + 3 * 4);
  auto le32 = [&](size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    return v;
  };
  std::uint32_t expected;
  const float first = 1.5f, z0 = 0.1f;
  std::memcpy(&expected, &first, 4);
  EXPECT_EQ(le32(body), expected);
  std::memcpy(&expected, &z0, 4);
  EXPECT_EQ(le32(body + 8), expected);
  EXPECT_EQ(static_cast<unsigned char>(bytes[body + 36]), 3u);
  EXPECT_EQ(le32(body + 37), 0u);
  EXPECT_EQ(le32(body + 45), 2u);
}

TEST(MeshIo, PlyWriteIsAtomicAndValidates) {
  TriangleMesh bad = makePlane(1.0);
  bad.triangles.emplace_back(0, 1, 7);
  const fs::path p = tmpDir() / "bad.ply";
  fs::remove(p);
  EXPECT_THROW(writeMeshPly(bad, p.string()), DataError);
  EXPECT_FALSE(fs::exists(p));
  EXPECT_THROW(writeMeshPly(makePlane(1.0), (tmpDir() / "no_such_dir" / "x.ply").string()), DataError);
  EXPECT_FALSE(fs::exists(tmpDir() / "no_such_dir"));
  for (const auto& entry : fs::directory_iterator(tmpDir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

// A triangle pair (unit square in x-y) under a node that translates by (10, 20, 30) and
// a child node rotating 90 deg about z, in a file whose unit is millimetres.
const char* kDae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="sq" name="sq"><mesh>
      <source id="sq-pos"><float_array id="sq-pos-array" count="12">0 0 0 1 0 0 1 1 0 0 1 0</float_array>
        <technique_common><accessor source="#sq-pos-array" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="sq-vtx"><input semantic="POSITION" source="#sq-pos"/></vertices>
      <polylist count="1"><input semantic="VERTEX" source="#sq-vtx" offset="0"/><vcount>4</vcount><p>0 1 2 3</p></polylist>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="a" name="a"><translate>10 20 30</translate>
        <node id="b" name="b"><rotate>0 0 1 90</rotate><instance_geometry url="#sq"/></node>
      </node>
      <node id="c" name="c"><instance_geometry url="#sq"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";

TEST(MeshIo, DaeAppliesNodeTransformsAndUnit) {
  const fs::path p = writeText("square.dae", kDae);
  const TriangleMesh m = loadMesh(p.string());
  ASSERT_EQ(m.triangleCount(), 4u);
  EXPECT_NEAR(m.surfaceArea(), 2 * 1e-6, 1e-12);  // two unit squares in mm
  // Expected: node c: the square itself; node a/b: rotated by 90 deg about z, then moved.
  std::set<std::array<long, 3>> expected, got;
  for (auto [x, y] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
    expected.insert({x, y, 0});
    expected.insert({-y + 10, x + 20, 30});
  }
  for (const auto& v : m.vertices)
    got.insert({std::lround(v.x() * 1000), std::lround(v.y() * 1000), std::lround(v.z() * 1000)});
  EXPECT_EQ(got, expected);
  for (const auto& v : m.vertices) EXPECT_NEAR(v.z() * 1000, std::round(v.z() * 1000), 1e-4);  // not rotated into y-up
}

// A closed, outward tetrahedron (volume 1/6) under a mirroring node (scale -1 1 1).
const char* kMirroredTetraDae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="t" name="t"><mesh>
      <source id="t-pos"><float_array id="t-pos-array" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
        <technique_common><accessor source="#t-pos-array" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="t-vtx"><input semantic="POSITION" source="#t-pos"/></vertices>
      <triangles count="4"><input semantic="VERTEX" source="#t-vtx" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="plain" name="plain"><instance_geometry url="#t"/></node>
      <node id="mirror" name="mirror"><scale>-1 1 1</scale><instance_geometry url="#t"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";

TEST(MeshIo, MirroringNodeTransformKeepsFacesOutward) {
  const TriangleMesh m = loadMesh(writeText("tetra.dae", kMirroredTetraDae).string());
  ASSERT_EQ(m.triangleCount(), 8u);
  // Both copies outward: the total signed volume is twice 1/6 (an inside-out copy would cancel it).
  EXPECT_NEAR(m.signedVolume(), 2.0 / 6.0, 1e-9);
  EXPECT_NEAR(m.bounds().min().x(), -1.0, 1e-9);
}

void expectDataErrorNaming(const fs::path& p, const std::string& what) {
  try {
    loadMesh(p.string());
    ADD_FAILURE() << "no error for " << what;
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(MeshIo, BadFilesGiveDataErrorsNamingTheFile) {
  expectDataErrorNaming(tmpDir() / "missing.obj", "missing file");
  expectDataErrorNaming(tmpDir(), "a folder");
  expectDataErrorNaming(writeText("empty.obj", ""), "empty obj");
  expectDataErrorNaming(writeText("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "no faces");
  expectDataErrorNaming(writeText("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"), "only lines");
  expectDataErrorNaming(writeText("garbage.stl", std::string("\x01\x02\x03", 3) + " not an stl"), "garbage stl");
  std::string truncated = binaryStl(makeBox({1, 1, 1}));
  truncated.resize(84 + 50 * 5);  // header promises 12 facets, 5 present
  expectDataErrorNaming(writeText("truncated.stl", truncated), "truncated stl");
  expectDataErrorNaming(writeText("bad.ply",
                                  "ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
                                  "property float x\nproperty float y\nproperty float z\n"
                                  "element face 10\nproperty list uchar int vertex_indices\n"
                                  "end_header\nabc"),
                        "truncated ply");
  expectDataErrorNaming(writeText("bad.dae", "<COLLADA><library_geometries>"), "broken xml");
  expectDataErrorNaming(writeText("mesh.xyz", "whatever"), "unknown format");
  EXPECT_THROW(loadMesh(writeText("ok.obj", kCubeObj).string(), 0.0), UsageError);
}

/// Independent reading of an OBJ: vertex bounds and the triangle count after fan
/// triangulation of every face line.
struct ObjStats {
  Eigen::AlignedBox3d bounds;
  size_t triangles = 0;
  size_t objects = 0;
};
ObjStats scanObj(const fs::path& p) {
  ObjStats s;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d v;
      ls >> v.x() >> v.y() >> v.z();
      s.bounds.extend(v);
    } else if (tag == "f") {
      size_t n = 0;
      for (std::string tok; ls >> tok;) ++n;
      s.triangles += n - 2;
    } else if (tag == "o") {
      ++s.objects;
    }
  }
  return s;
}

TEST(MeshIo, YcbBananaMeshes) {
  for (const char* name : {"textured_simple_reoriented.obj", "collision_vhacd.obj"}) {
    const fs::path p = probgrasp::test_support::repoPath(std::string("datasets/ycb/YcbBanana/") + name);
    const ObjStats stats = scanObj(p);
    const TriangleMesh m = loadMesh(p.string());
    EXPECT_EQ(m.triangleCount(), stats.triangles) << name;  // nothing lost or duplicated
    const auto b = m.bounds();
    EXPECT_TRUE(b.min().isApprox(stats.bounds.min(), 1e-5)) << name;
    EXPECT_TRUE(b.max().isApprox(stats.bounds.max(), 1e-5)) << name;
    // A banana: about 0.2 m long, positive volume of the order of 1e-4 m^3.
    EXPECT_GT(b.sizes().maxCoeff(), 0.1) << name;
    EXPECT_LT(b.sizes().maxCoeff(), 0.3) << name;
    EXPECT_GT(m.signedVolume(), 2e-5) << name;
    EXPECT_LT(m.signedVolume(), b.volume()) << name;
    if (std::string(name) == "collision_vhacd.obj") {
      EXPECT_GT(stats.objects, 1u);  // several hulls ('o' groups), all merged
    }
  }
}

}  // namespace
}  // namespace probgrasp::geometry
