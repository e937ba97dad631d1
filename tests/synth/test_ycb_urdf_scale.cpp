// A YCB model.urdf whose mesh scale is NaN: urdfdom cannot parse it and drops the link's
// visual and collision without an error, so the model used to load at scale 1. The scale is
// read from the XML and refused with the file and the element named (issue 19 part 3).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/synth/ycb_model.hpp"

namespace {
namespace fs = std::filesystem;

// A copy of datasets/ycb/YcbFoamBrick whose model.urdf has `from` replaced by `to` everywhere.
fs::path editedObject(const std::string& name, const std::string& from, const std::string& to) {
  const fs::path src = fs::path(PROBGRASP_SOURCE_DIR) / "datasets/ycb/YcbFoamBrick";
  if (!fs::exists(src / "model.urdf")) throw std::runtime_error("repository data missing: " + src.string());
  const fs::path dst = fs::path(PROBGRASP_TEST_TMP) / "ycb_scale" / name / "YcbFoamBrick";
  fs::remove_all(dst);
  fs::create_directories(dst.parent_path());
  fs::copy(src, dst, fs::copy_options::recursive);
  std::ifstream in(dst / "model.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  size_t n = 0;
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()), ++n)
    text.replace(at, from.size(), to);
  if (n == 0) throw std::runtime_error("'" + from + "' not in model.urdf");
  std::ofstream(dst / "model.urdf", std::ios::trunc) << text;
  return dst;
}

void expectScaleRefused(const fs::path& dir, const std::string& part) {
  const std::string urdf = (dir / "model.urdf").string();
  for (int reader = 0; reader < 2; ++reader) {
    try {
      if (reader == 0)
        probgrasp::synth::loadYcbModel(dir);
      else
        probgrasp::synth::listYcbObjects(dir.parent_path());
      ADD_FAILURE() << "accepted " << part;
    } catch (const probgrasp::DataError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(urdf + ": link baseLink visual[0].geometry.mesh.scale"), std::string::npos) << msg;
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
    }
  }
}

TEST(YcbUrdfScale, TheShippedModelLoads) {
  EXPECT_NO_THROW(probgrasp::synth::loadYcbModel(fs::path(PROBGRASP_SOURCE_DIR) / "datasets/ycb/YcbFoamBrick"));
}

TEST(YcbUrdfScale, NanNegativeAndShortScalesAreRefused) {
  expectScaleRefused(editedObject("nan", "scale=\"1 1 1\"", "scale=\"nan 1 1\""), "nan 1 1");
  expectScaleRefused(editedObject("negative", "scale=\"1 1 1\"", "scale=\"1 -1 1\""), "1 -1 1");
  expectScaleRefused(editedObject("two", "scale=\"1 1 1\"", "scale=\"1 1\""), "three numbers");
  expectScaleRefused(editedObject("word", "scale=\"1 1 1\"", "scale=\"1 one 1\""), "'one' is not a number");
}

}  // namespace
