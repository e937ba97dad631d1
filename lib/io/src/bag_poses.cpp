// Timestamped camera poses for `bag:?poses=FILE` (4x4, quaternion, or joint angles through a
// registered robot resolver) and nearest-time matching.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/bag.hpp"

namespace probgrasp::io {

namespace {

struct NumberRow {
  int line = 0;
  std::vector<double> v;
};

/// The numeric rows of a pose / joint file: '#' comments, commas or spaces, a non-numeric
/// first line (CSV header) ignored, anything else non-numeric a DataError naming the line.
std::vector<NumberRow> readNumberRows(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throwDataError(path, "", std::string("cannot open ") + what);
  std::vector<NumberRow> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::vector<double> v;
    std::string tok;
    bool numeric = true;
    while (ls >> tok) {
      try {
        size_t used = 0;
        v.push_back(std::stod(tok, &used));
        if (used != tok.size()) numeric = false;
      } catch (const std::exception&) {
        numeric = false;
      }
    }
    const std::string field = "line " + std::to_string(line_no);
    if (!numeric) {
      if (rows.empty() && line_no == 1) continue;  // CSV header
      throwDataError(path, field, "not a list of numbers");
    }
    if (v.empty()) continue;
    for (double x : v)
      if (!std::isfinite(x)) throwDataError(path, field, "non-finite number");
    rows.push_back({line_no, std::move(v)});
  }
  return rows;
}

std::mutex& resolverMutex() {
  static std::mutex m;
  return m;
}
JointPoseResolver& resolverSlot() {
  static JointPoseResolver r;
  return r;
}

}  // namespace

std::vector<TimedPose> readTimedPoses(const std::string& path) {
  std::vector<TimedPose> poses;
  for (const NumberRow& row : readNumberRows(path, "pose file")) {
    const std::vector<double>& v = row.v;
    const std::string field = "line " + std::to_string(row.line);
    TimedPose p;
    p.t_s = v[0];
    if (v.size() == 17) {
      Eigen::Matrix4d m;
      for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[static_cast<size_t>(i + 1)];
      p.T_W_C = makeRigidTransform(m, path, field);
    } else if (v.size() == 8) {
      p.T_W_C = transformFromXyzQuat({v[1], v[2], v[3]}, {v[4], v[5], v[6], v[7]}, path, field);
    } else {
      throwDataError(path, field,
                     "expected 17 numbers (t m00..m33) or 8 (t x y z qx qy qz qw), got " + std::to_string(v.size()) +
                         " (joint angles need pose_format=joints)");
    }
    poses.push_back(p);
  }
  if (poses.empty()) throwDataError(path, "", "no poses");
  std::stable_sort(poses.begin(), poses.end(), [](const TimedPose& a, const TimedPose& b) { return a.t_s < b.t_s; });
  return poses;
}

std::vector<TimedJoints> readTimedJoints(const std::string& path) {
  std::vector<TimedJoints> out;
  for (const NumberRow& row : readNumberRows(path, "joint-angle file")) {
    const std::string field = "line " + std::to_string(row.line);
    if (row.v.size() < 2) throwDataError(path, field, "expected t q1 .. qn (time [s], joint angles [rad])");
    if (!out.empty() && row.v.size() != static_cast<size_t>(out.front().q_rad.size()) + 1)
      throwDataError(path, field,
                     fmt::format("{} joint angles, the first row has {}", row.v.size() - 1, out.front().q_rad.size()));
    TimedJoints j;
    j.t_s = row.v[0];
    j.q_rad = Eigen::Map<const Eigen::VectorXd>(row.v.data() + 1, static_cast<Eigen::Index>(row.v.size() - 1));
    j.line = row.line;
    out.push_back(std::move(j));
  }
  if (out.empty()) throwDataError(path, "", "no joint angles");
  std::stable_sort(out.begin(), out.end(), [](const TimedJoints& a, const TimedJoints& b) { return a.t_s < b.t_s; });
  return out;
}

void setJointPoseResolver(JointPoseResolver resolver) {
  std::lock_guard<std::mutex> lock(resolverMutex());
  resolverSlot() = std::move(resolver);
}

std::vector<TimedPose> resolveJointPoses(const std::string& path, const DatasetSpec& spec) {
  JointPoseResolver r;
  {
    std::lock_guard<std::mutex> lock(resolverMutex());
    r = resolverSlot();
  }
  if (!r)
    throwUsageError("bag: pose_format",
                    "joints needs a robot model, and none is registered in this program "
                    "(the probgrasp CLI registers lib/robot's)");
  const std::vector<TimedJoints> joints = readTimedJoints(path);
  const std::function<Transform(const Eigen::VectorXd&, const std::string&)> map = r(spec);
  std::vector<TimedPose> poses;
  poses.reserve(joints.size());
  for (const TimedJoints& j : joints) poses.push_back({j.t_s, map(j.q_rad, path + ": line " + std::to_string(j.line))});
  return poses;
}

long nearestPose(const std::vector<TimedPose>& poses, double t, double tolerance_s) {
  const auto it =
      std::lower_bound(poses.begin(), poses.end(), t, [](const TimedPose& p, double x) { return p.t_s < x; });
  long best = -1;
  double best_d = tolerance_s;
  for (auto c : {it, it == poses.begin() ? poses.end() : std::prev(it)}) {
    if (c == poses.end()) continue;
    const double d = std::abs(c->t_s - t);
    if (d <= best_d) best_d = d, best = static_cast<long>(c - poses.begin());
  }
  return best;
}

}  // namespace probgrasp::io
