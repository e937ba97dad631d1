// Table-driven hostile-input tests of the CLI contract (CLI.md, issue 19 item 3): every row
// of cases.txt is one test. A row gives the exit code, the texts the message must contain
// (the flag, file or key to blame) and the files that must not exist afterwards; every
// failing row must also carry the "probgrasp: error:" prefix. The fixtures a row names
// (${VOL}, ${K_HUGE}, ...) are written on first use into one shared folder, each by
// temporary file + rename, so the parallel test processes can share them.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "../common/cli_run.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/fusion/volume_file.hpp"

namespace fs = std::filesystem;
using probgrasp::test_support::CliRun;
using probgrasp::test_support::runCli;

namespace {

struct Row {
  std::string name;
  int exit_code = 0;
  std::vector<std::string> must_name, must_not_exist;
  std::string command;
  int line = 0;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  if (trim(s) == "-") return out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ';'))
    if (!trim(item).empty()) out.push_back(trim(item));
  return out;
}

/// `name | exit | must name (a;b) | must not exist (a;b or -) | command`, '#' comments.
std::vector<Row> readRows() {
  std::vector<Row> rows;
  std::ifstream in(PROBGRASP_HOSTILE_CASES);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    std::vector<std::string> cols;
    size_t pos = 0;
    for (int c = 0; c < 4; ++c) {
      const size_t bar = line.find(" | ", pos);
      if (bar == std::string::npos) break;
      cols.push_back(line.substr(pos, bar - pos));
      pos = bar + 3;
    }
    cols.push_back(line.substr(pos));
    Row r;
    r.line = n;
    if (cols.size() != 5) {
      r.name = "malformed_line_" + std::to_string(n);  // fails in the test body
      rows.push_back(r);
      continue;
    }
    r.name = trim(cols[0]);
    r.exit_code = std::stoi(trim(cols[1]));
    r.must_name = splitList(cols[2]);
    r.must_not_exist = splitList(cols[3]);
    r.command = trim(cols[4]);
    rows.push_back(r);
  }
  return rows;
}

const fs::path& fixtureDir() {
  static const fs::path d = [] {
    const fs::path p = fs::path(PROBGRASP_TEST_TMP) / "cli_hostile-fixtures";
    fs::create_directories(p);
    return p;
  }();
  return d;
}

/// Writes `file` once (temporary + rename) with `make(tmp_path)`.
fs::path fixture(const std::string& file, const std::function<void(const fs::path&)>& make) {
  const fs::path target = fixtureDir() / file;
  if (fs::exists(target)) return target;
  const fs::path tmp = fixtureDir() / (file + ".tmp-" + std::to_string(::getpid()));
  make(tmp);
  std::error_code ec;
  fs::rename(tmp, target, ec);  // a folder another process renamed first stays: drop ours
  if (ec) fs::remove_all(tmp);
  return target;
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// A .pgv whose header says `header_json` and holds no blocks (the header is checked first).
void writeVolumeHeader(const fs::path& p, const std::string& header_json) {
  std::ofstream out(p, std::ios::binary);
  out.write("PGVOLUME", 8);
  const std::uint32_t version = probgrasp::fusion::kVolumeFileVersion,
                      n = static_cast<std::uint32_t>(header_json.size());
  out.write(reinterpret_cast<const char*>(&version), 4);
  out.write(reinterpret_cast<const char*>(&n), 4);
  out << header_json;
}

std::string volumeHeader(const std::string& box, double voxel) {
  return R"({"box_m":)" + box + R"(,"voxel_size_m":)" + std::to_string(voxel) +
         R"(,"truncation_m":0.015,"block_side":8,"block_dims":[1,1,1],"channels":2,)"
         R"("channel_names":["mu_normalized","weight"],"initial":[0,0],"dense":false,"blocks":0,"metadata":{}})";
}

std::string intrinsicsYaml(const std::string& width) {
  return "width: " + width + "\nheight: 48\nfx: 50\nfy: 50\ncx: 32\ncy: 24\n";
}

std::string replaceFirst(std::string text, const std::string& what, const std::string& with) {
  const size_t at = text.find(what);
  if (at != std::string::npos) text.replace(at, what.size(), with);
  return text;
}

std::string slurpFile(const fs::path& p) { return probgrasp::test_support::slurp(p); }

/// The fixture behind each ${NAME} of the table.
std::map<std::string, std::function<fs::path()>> fixtures() {
  return {
      {"VOL",
       [] {
         return fixture("v.pgv", [](const fs::path& p) {
           const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-0.04), Eigen::Vector3d::Constant(0.04));
           probgrasp::fusion::TsdfVolume vol(box, 0.005, 0.015, {0.f, 0.f}, 1e9, false);
           probgrasp::fusion::saveVolume(vol, p);
         });
       }},
      {"PGV_INVERTED",
       [] {
         return fixture("inverted.pgv",
                        [](const fs::path& p) { writeVolumeHeader(p, volumeHeader("[0.1,0,0,0,0.1,0.1]", 0.005)); });
       }},
      {"PGV_VOXEL0",
       [] {
         return fixture("voxel0.pgv",
                        [](const fs::path& p) { writeVolumeHeader(p, volumeHeader("[0,0,0,0.1,0.1,0.1]", 0.0)); });
       }},
      {"K", [] { return fixture("K.yaml", [](const fs::path& p) { writeText(p, intrinsicsYaml("64")); }); }},
      {"K_FRAC",
       [] { return fixture("K_frac.yaml", [](const fs::path& p) { writeText(p, intrinsicsYaml("64.5")); }); }},
      {"K_HUGE",
       [] { return fixture("K_huge.yaml", [](const fs::path& p) { writeText(p, intrinsicsYaml("100000")); }); }},
      {"K_4E9", [] { return fixture("K_4e9.yaml", [](const fs::path& p) { writeText(p, intrinsicsYaml("4e9")); }); }},
      {"POSE", [] { return fixture("pose.txt", [](const fs::path& p) { writeText(p, "0 0 -0.5 0 0 0 1\n"); }); }},
      {"CFG_DUP",
       [] {
         return fixture("cfg_dup.yaml", [](const fs::path& p) {
           writeText(p, "fusion:\n  voxel_size_m: 0.001\n  truncation_m: 0.003\n  voxel_size_m: 0.002\n");
         });
       }},
      {"CFG_TYPO",
       [] {
         return fixture("cfg_typo.yaml", [](const fs::path& p) { writeText(p, "fusoin:\n  voxel_size_m: 0.001\n"); });
       }},
      {"MC_BAD",
       [] {
         return fixture("mc_bad.yaml",
                        [](const fs::path& p) { writeText(p, "montecarlo:\n  z_min_m: 2.0\n  z_max_m: 1.0\n"); });
       }},
      {"NOISE_NEG",
       [] {
         return fixture("noise_neg.yaml",
                        [](const fs::path& p) { writeText(p, "model: d435\nc0_m: -0.001\nc1: 0\nc2_per_m: 0.002\n"); });
       }},
      {"ROBOT_NEGCAP",
       [] {
         return fixture("panda_negcap.yaml", [](const fs::path& p) {
           const std::string panda = slurpFile(fs::path(PROBGRASP_SOURCE_DIR) / "configs/robots/panda.yaml");
           writeText(p, replaceFirst(panda, "radius_m: 0.06}", "radius_m: -0.06}"));
         });
       }},
      {"MAP_JACO6",
       [] {
         return fixture("jaco6.pgcmap", [](const fs::path& p) {
           // Built straight into the temporary name; its KD-tree sidecar moves first, so the
           // map's final name appears last (with its sidecar already in place).
           const CliRun r = runCli("robot collision-map build --robot jaco6 --step-deg 45 --leaf-size 10 --map " +
                                       p.string() + " --out " + p.string() + ".json",
                                   true);
           ASSERT_EQ(r.code, 0) << r.out;
           fs::remove(p.string() + ".json");
           if (fs::exists(p.string() + ".kdtree"))
             fs::rename(p.string() + ".kdtree", (fixtureDir() / "jaco6.pgcmap.kdtree").string());
         });
       }},
      {"YCB_NAN_SCALE",
       [] {
         return fixture("ycb_nan_scale", [](const fs::path& p) {
           const fs::path src = fs::path(PROBGRASP_SOURCE_DIR) / "datasets/ycb/YcbBanana";
           fs::create_directories(p / "YcbBanana");
           writeText(p / "YcbBanana/model.urdf",
                     replaceFirst(slurpFile(src / "model.urdf"), "scale=\"1 1 1\"", "scale=\"nan 1 1\""));
         });
       }},
      {"TUM",
       [] {
         return fixture("tum", [](const fs::path& p) {
           fs::create_directories(p);
           writeText(p / "depth.txt", "# depth\n1.0 depth/1.png\n");
           writeText(p / "groundtruth.txt", "# gt\n1.0 0 0 0 0 0 0 1\n");
         });
       }},
  };
}

/// ${S}: the source tree, ${T}: this process's scratch folder, ${NAME}: a fixture.
std::string expand(const std::string& text, const fs::path& scratch) {
  static const auto makers = fixtures();
  std::string out;
  static const std::regex var(R"(\$\{([A-Z0-9_]+)\})");
  std::sregex_iterator it(text.begin(), text.end(), var), end;
  size_t last = 0;
  for (; it != end; ++it) {
    out += text.substr(last, static_cast<size_t>(it->position()) - last);
    const std::string name = (*it)[1].str();
    if (name == "S") {
      out += PROBGRASP_SOURCE_DIR;
    } else if (name == "T") {
      out += scratch.string();
    } else {
      const auto m = makers.find(name);
      if (m == makers.end()) {
        ADD_FAILURE() << "unknown fixture ${" << name << "}";
      } else {
        out += m->second().string();
      }
    }
    last = static_cast<size_t>(it->position() + it->length());
  }
  return out + text.substr(last);
}

/// gtest prints a failing parameter with this (instead of its bytes).
void PrintTo(const Row& r, std::ostream* os) { *os << r.name << " (cases.txt line " << r.line << ")"; }

class CliHostile : public ::testing::TestWithParam<Row> {};

TEST_P(CliHostile, ExitCodeBlameAndNoFileLeft) {
  const Row& row = GetParam();
  ASSERT_FALSE(row.command.empty()) << "cases.txt line " << row.line << " is not 'name | exit | names | absent | cmd'";
  const fs::path scratch = probgrasp::test_support::makeScratchDir("cli_hostile-" + row.name);
  const std::string command = expand(row.command, scratch);
  const CliRun r = runCli(command, /*with_stderr=*/true);
  SCOPED_TRACE("cases.txt line " + std::to_string(row.line) + ": probgrasp " + command + "\n" + r.out);
  EXPECT_EQ(r.code, row.exit_code);
  if (row.exit_code != 0) {
    EXPECT_NE(r.out.find("probgrasp: error:"), std::string::npos) << "no error prefix";
  }
  for (const std::string& needle : row.must_name) {
    const std::string want = expand(needle, scratch);
    EXPECT_NE(r.out.find(want), std::string::npos) << "the message does not name '" << want << "'";
  }
  for (const std::string& file : row.must_not_exist) {
    const fs::path f = expand(file, scratch);
    EXPECT_FALSE(fs::exists(f)) << f << " was left behind";
  }
  fs::remove_all(scratch);
}

std::string rowName(const ::testing::TestParamInfo<Row>& info) {
  std::string n = info.param.name;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Cases, CliHostile, ::testing::ValuesIn(readRows()), rowName);

TEST(CliHostileTable, HasRows) { EXPECT_GE(readRows().size(), 30u) << PROBGRASP_HOSTILE_CASES; }

}  // namespace
