// io::yamlToJson's scalar rules (YAML 1.2 core schema for plain scalars, quoting keeps a
// string), nesting, and yamlFileToJson's errors naming the file.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/yaml_json.hpp"

using nlohmann::json;
using probgrasp::DataError;
using probgrasp::io::yamlFileToJson;
using probgrasp::io::yamlToJson;

namespace {

json scalar(const std::string& text) { return yamlToJson(YAML::Load("v: " + text))["v"]; }

TEST(YamlToJson, Integers) {
  for (auto [text, value] : {std::pair{"0", 0LL}, {"42", 42LL}, {"-7", -7LL}, {"+3", 3LL}, {"007", 7LL}}) {
    const json j = scalar(text);
    EXPECT_TRUE(j.is_number_integer()) << text;
    EXPECT_EQ(j.get<long long>(), value) << text;
  }
  const json big = scalar("123456789012345678901234567890");  // beyond int64: a double
  EXPECT_TRUE(big.is_number_float());
  EXPECT_DOUBLE_EQ(big.get<double>(), 1.2345678901234568e29);
}

TEST(YamlToJson, Floats) {
  for (auto [text, value] : {std::pair{"0.5", 0.5},
                             {"-1.25", -1.25},
                             {".5", 0.5},
                             {"3.", 3.0},
                             {"1e-3", 1e-3},
                             {"2.5E+2", 250.0},
                             {"+0.00375", 0.00375}}) {
    const json j = scalar(text);
    EXPECT_TRUE(j.is_number_float()) << text;
    EXPECT_EQ(j.get<double>(), value) << text;
  }
  EXPECT_TRUE(std::isinf(scalar(".inf").get<double>()));
  EXPECT_LT(scalar("-.inf").get<double>(), 0.0);
  EXPECT_TRUE(std::isnan(scalar(".nan").get<double>()));
  // What std::stod would also take is not a YAML number.
  for (const char* text : {"inf", "nan", "0x10", "1e", "1.2.3", "5 m", "1_000"}) {
    EXPECT_TRUE(scalar(text).is_string()) << text;
  }
}

TEST(YamlToJson, BooleansNullAndStrings) {
  for (const char* t : {"true", "True", "TRUE"}) EXPECT_EQ(scalar(t), json(true)) << t;
  for (const char* f : {"false", "False", "FALSE"}) EXPECT_EQ(scalar(f), json(false)) << f;
  for (const char* n : {"null", "Null", "NULL", "~", ""}) EXPECT_TRUE(scalar(n).is_null()) << n;
  // YAML 1.1's yes/no/on/off are strings in the core schema.
  for (const char* s : {"yes", "no", "on", "off", "d435", "dense"}) EXPECT_EQ(scalar(s), json(s)) << s;
  // Quoted scalars stay strings.
  EXPECT_EQ(scalar("'5'"), json("5"));
  EXPECT_EQ(scalar("\"true\""), json("true"));
  EXPECT_EQ(scalar("'null'"), json("null"));
  EXPECT_EQ(scalar("\"\""), json(""));
}

TEST(YamlToJson, NestedMapsAndSequences) {
  const json j = yamlToJson(YAML::Load(R"(
fusion:
  voxel_size_m: 0.00375
  weight_threshold: 3
  sensor: d435
  bounds: [0, -0.15, 1e-2]
  nested: {flag: false, none: ~, list: [[1, 2], []]}
top: [a, 'b']
)"));
  const json expected = {{"fusion",
                          {{"voxel_size_m", 0.00375},
                           {"weight_threshold", 3},
                           {"sensor", "d435"},
                           {"bounds", {0, -0.15, 0.01}},
                           {"nested", {{"flag", false}, {"none", nullptr}, {"list", {{1, 2}, json::array()}}}}}},
                         {"top", {"a", "b"}}};
  EXPECT_EQ(j, expected);
  EXPECT_TRUE(j["fusion"]["bounds"][0].is_number_integer());
  EXPECT_TRUE(j["fusion"]["bounds"][1].is_number_float());
  EXPECT_TRUE(yamlToJson(YAML::Load("{}")).is_object());
  EXPECT_TRUE(yamlToJson(YAML::Load("[]")).is_array());
}

TEST(YamlToJson, FileErrorsNameTheFile) {
  const std::filesystem::path dir = std::filesystem::path(PROBGRASP_TEST_TMP) / "yaml_json";
  std::filesystem::create_directories(dir);
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "a: [1, 2\nb: 3\n";
  try {
    yamlFileToJson(bad);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
  }
  const std::string missing = (dir / "missing.yaml").string();
  try {
    yamlFileToJson(missing);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string good = (dir / "good.yaml").string();
  std::ofstream(good) << "k: 1.5\n";
  EXPECT_EQ(yamlFileToJson(good), json({{"k", 1.5}}));
}

}  // namespace
