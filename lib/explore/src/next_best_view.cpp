// The view planner: per-target preparation (eq 61-64, Alg 3) and the per-step evaluation
// (Alg 4, eq 66-71), parallel over candidates with one task per candidate.
#include "probgrasp/explore/next_best_view.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/explore/utility.hpp"
#include "reachability.hpp"

namespace probgrasp::explore {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void checkParams(const PlannerParams& p) {
  if (!(p.resolution_factor > 0 && p.resolution_factor <= 1))
    throwUsageError("resolution_factor", "must lie in (0, 1]");
  if (!(p.gamma >= 0 && p.gamma <= 1)) throwUsageError("gamma", "must lie in [0, 1]");
  if (!(p.step_voxels > 0 && p.step_voxels <= 4)) throwUsageError("step_voxels", "must lie in (0, 4] voxels");
  if (!(p.prior_variance > 0) || !std::isfinite(p.prior_variance))
    throwUsageError("prior_variance", "must be > 0 (normalized t^2)");
  if (!std::isfinite(p.bbox_padding_m)) throwUsageError("bbox_padding_m", "must be finite");
}

void checkPose(const Transform& T, const std::string& field) {
  const Eigen::Matrix3d R = T.linear();
  if (!T.matrix().allFinite()) throwUsageError(field, "not finite");
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-6 || R.determinant() <= 0)
    throwUsageError(field,
                    "the rotation is not orthonormal with det +1 (max |R^T R - I| = " + std::to_string(err) + ")");
}

// Per box voxel what a visible voxel contributes under `gain` (computed once per step, not
// once per candidate).
std::vector<float> regionValues(const fusion::TsdfVolume& vol, const BoxRegion& region, GainKind gain,
                                double prior_variance) {
  std::vector<float> values(static_cast<size_t>(region.voxelCount()), 0.f);
  const Eigen::Vector3i s = region.size();
  const float unknown =
      static_cast<float>(voxelGainValue(gain, fusion::VoxelValue{0.f, 0.f, 0.f, 0.f}, prior_variance));
  parallelForChunks(static_cast<size_t>(s.z()), 1, [&](size_t z0, size_t z1) {
    for (size_t z = z0; z < z1; ++z)
      for (int y = 0; y < s.y(); ++y)
        for (int x = 0; x < s.x(); ++x) {
          const Eigen::Vector3i ijk = region.lo + Eigen::Vector3i(x, y, static_cast<int>(z));
          const auto v = vol.voxel(ijk);
          values[static_cast<size_t>(region.local(ijk))] =
              v ? static_cast<float>(voxelGainValue(gain, *v, prior_variance)) : unknown;
        }
  });
  return values;
}

}  // namespace

Intrinsics defaultSensorIntrinsics() {
  Intrinsics k;  // configs/synth/tabletop.yaml's D435-like camera at 640x480
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 615.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

Intrinsics reducedIntrinsics(const Intrinsics& k, double f) {
  Intrinsics r = k;
  r.width = std::max(1, static_cast<int>(std::lround(k.width * f)));
  r.height = std::max(1, static_cast<int>(std::lround(k.height * f)));
  r.fx = k.fx * f;
  r.fy = k.fy * f;
  r.cx = (k.cx + 0.5) * f - 0.5;
  r.cy = (k.cy + 0.5) * f - 0.5;
  return r;
}

Eigen::Vector3d pixelRay(const Intrinsics& k, double u, double v) {
  return Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0).normalized();  // eq 64
}

ViewPlanner::ViewPlanner(const GridGeometry& grid, const Eigen::AlignedBox3d& bbox, const Intrinsics& sensor,
                         const PlannerParams& params)
    : grid_(grid), bbox_(bbox), params_(params) {
  checkParams(params_);
  sensor.validate("sensor");
  if (!(grid.voxel_size_m > 0) || (grid.dims.array() <= 0).any()) throwUsageError("volume", "empty grid");
  candidates_ = makeCandidates(bbox, params_.candidates);  // checks the box itself
  const Eigen::AlignedBox3d vbox = grid.box();
  if (!bbox.intersects(vbox)) throwUsageError("bbox", "the box does not overlap the volume's bounds");
  const Eigen::AlignedBox3d workspace(vbox.min().array() - grid.voxel_size_m, vbox.max().array() + grid.voxel_size_m);
  if (!workspace.contains(bbox))
    throwUsageError("bbox", "the box reaches outside the volume (the workspace) by more than one voxel");
  const double pad = params_.bbox_padding_m >= 0 ? params_.bbox_padding_m : grid.truncation_m;
  counting_box_ = Eigen::AlignedBox3d(bbox.min().array() - pad, bbox.max().array() + pad);
  region_ = boxRegion(grid, counting_box_);
  if (region_.voxelCount() == 0) throwUsageError("bbox", "the box contains no voxel centre");
  ray_image_ = reducedIntrinsics(sensor, params_.resolution_factor);
  rays_.resize(candidates_.size());
  parallelForChunks(candidates_.size(), 1, [&](size_t c0, size_t c1) {
    for (size_t c = c0; c < c1; ++c) {
      const Transform& T = candidates_[c].T_W_C;
      for (int v = 0; v < ray_image_.height; ++v)
        for (int u = 0; u < ray_image_.width; ++u) {
          const Eigen::Vector3d d = T.linear() * pixelRay(ray_image_, u, v);
          if (auto r = prepareRay(grid_, region_, T.translation(), d, params_.step_voxels)) rays_[c].push_back(*r);
        }
    }
  });
  hull_ = region_;
  for (const auto& rays : rays_) hull_ = rayHull(grid_, rays, hull_);
}

NbvResult ViewPlanner::plan(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Transform& T_W_C,
                            GainKind gain, const RobotState* robot) const {
  if (!(GridGeometry::of(vol) == grid_))
    throwUsageError("volume", "its grid (origin, voxel size, dimensions) differs from the planner's");
  checkPose(T_W_C, "camera_pose");
  const auto t0 = std::chrono::steady_clock::now();
  NbvResult out;
  out.gain = gain;
  out.variant = fp.variant;
  const std::vector<float> values = regionValues(vol, region_, gain, params_.prior_variance);
  const VoxelClassGrid classes = VoxelClassGrid::of(vol, hull_);
  const size_t n = candidates_.size();
  out.candidates.resize(n);
  const Eigen::Vector3d centre = bbox_.center();
  parallelForChunks(n, 1, [&](size_t c0, size_t c1) {
    std::vector<uint8_t> mask(values.size());
    for (size_t c = c0; c < c1; ++c) {
      std::fill(mask.begin(), mask.end(), 0);
      CandidateResult& r = out.candidates[c];
      r.view = candidates_[c];
      r.rays = static_cast<int64_t>(rays_[c].size());
      double sum = 0;
      for (const PreparedRay& ray : rays_[c])
        castRay(classes, region_, ray, mask.data(), values.data(), sum, r.visible_voxels);
      r.gain = combineGain(gain, sum, r.visible_voxels);
      r.cost_rad = greatCircleCost(centre, T_W_C.translation(), r.view.T_W_C.translation());  // eq 71
      r.reachable = true;
    }
  });
  std::vector<double> gains(n), costs(n);
  for (size_t i = 0; i < n; ++i) {
    gains[i] = out.candidates[i].gain;
    costs[i] = out.candidates[i].cost_rad;
  }
  const std::vector<double> u = utilities(gains, costs, params_.gamma);  // eq 69
  for (size_t i = 0; i < n; ++i) out.candidates[i].utility = u[i];
  out.ranking.resize(n);
  std::iota(out.ranking.begin(), out.ranking.end(), 0);
  std::stable_sort(out.ranking.begin(), out.ranking.end(), [&](int a, int b) { return u[size_t(a)] > u[size_t(b)]; });
  out.visibility_seconds = secondsSince(t0);

  const auto t1 = std::chrono::steady_clock::now();
  if (robot && robot->model) {
    auto check = [&](size_t i) {
      CandidateResult& r = out.candidates[i];
      const detail::Reach reach = detail::checkReachability(*robot, r.view.T_W_C, r.view.index);
      r.reach_checked = true;
      r.reachable = reach.reachable;
      r.q = reach.q;
      r.reach_note = reach.note;
    };
    for (CandidateResult& r : out.candidates) r.reachable = false;
    if (params_.check_all_reachability) {
      parallelForChunks(n, 1, [&](size_t c0, size_t c1) {
        for (size_t c = c0; c < c1; ++c) check(c);
      });
    } else {
      for (int i : out.ranking) {
        check(static_cast<size_t>(i));
        if (out.candidates[static_cast<size_t>(i)].reachable) break;
      }
    }
  }
  out.reachability_seconds = secondsSince(t1);
  for (int i : out.ranking)  // eq 70: the maximum over C_reach
    if (out.candidates[static_cast<size_t>(i)].reachable) {
      out.chosen = i;
      break;
    }
  return out;
}

NbvResult nextBestView(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, const Eigen::AlignedBox3d& bbox,
                       const Transform& T_W_C, GainKind gain, const Intrinsics& sensor, const PlannerParams& params,
                       const RobotState* robot) {
  checkPose(T_W_C, "camera_pose");
  const ViewPlanner planner(GridGeometry::of(vol), bbox, sensor, params);
  return planner.plan(vol, fp, T_W_C, gain, robot);
}

}  // namespace probgrasp::explore
