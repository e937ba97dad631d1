// Mesh loading (PLY / OBJ / STL through the project's readers and assimp): geometry::loadMesh.
// The first input byte picks the extension.
#include "fuzz_support.hpp"
#include "probgrasp/geometry/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {".ply", ".obj", ".stl"};
  const std::string path = probgrasp::fuzz::asFile(data + 1, size - 1, kExt[data[0] % 3]);
  probgrasp::fuzz::rejectOrRead([&] { probgrasp::geometry::loadMesh(path); });
  return 0;
}
