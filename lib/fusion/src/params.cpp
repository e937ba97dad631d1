// Variant names, parameter (de)serialization and the default extraction threshold.
#include <cmath>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::fusion {
namespace {
const std::pair<Variant, const char*> kNames[] = {
    {Variant::Proposed, "proposed"},      {Variant::SensorModel, "sensor-model"},
    {Variant::BylowExp, "bylow-exp"},     {Variant::BylowLin, "bylow-lin"},
    {Variant::BylowConst, "bylow-const"}, {Variant::Traditional, "traditional"},
    {Variant::Open3D, "open3d"},          {Variant::Open3DScalable, "open3d-scalable"},
};
}  // namespace

Variant parseVariant(const std::string& name) {
  for (const auto& [v, n] : kNames)
    if (name == n) return v;
  std::string all;
  for (const auto& [v, n] : kNames) all += std::string(all.empty() ? "" : ", ") + n;
  throwUsageError("FusionParams::variant", "unknown variant '" + name + "' (expected one of " + all + ")");
}

std::string variantName(Variant v) {
  for (const auto& [vv, n] : kNames)
    if (vv == v) return n;
  return "unknown";
}

bool variantAvailable(Variant v) {
#ifdef PROBGRASP_FUSION_WITH_OPEN3D
  (void)v;
  return true;
#else
  return v != Variant::Open3D && v != Variant::Open3DScalable;
#endif
}

std::vector<Variant> allVariants() {
  std::vector<Variant> out = {Variant::Proposed, Variant::SensorModel, Variant::BylowExp,
                              Variant::BylowLin, Variant::BylowConst,  Variant::Traditional};
  if (variantAvailable(Variant::Open3D)) out.push_back(Variant::Open3D);
  return out;
}

bool usesSigmaThreshold(Variant v) { return v == Variant::Proposed || v == Variant::SensorModel; }

nlohmann::json FusionParams::toJson() const {
  nlohmann::json j;
  j["variant"] = variantName(variant);
  j["voxel_size_m"] = voxel_size_m;
  j["truncation_m"] = truncation_m;
  if (bounds) {
    j["bounds_m"] = {bounds->min().x(), bounds->min().y(), bounds->min().z(),
                     bounds->max().x(), bounds->max().y(), bounds->max().z()};
  } else {
    j["bounds_m"] = "auto";
  }
  j["tau0_sq_normalized"] = tau0_sq;
  j["v0_normalized"] = v0;
  j["max_incidence_deg"] = max_incidence_rad * 180.0 / M_PI;
  j["sigma_threshold_normalized"] = sigma_threshold;
  j["weight_threshold"] = weight_threshold;
  j["memory_limit_gb"] = memory_limit_bytes / double(1ull << 30);
  j["min_depth_m"] = min_depth_m;
  j["max_depth_m"] = max_depth_m;
  const auto src = [](const std::string& s) { return s.empty() ? std::string("default") : s; };
  j["limit_sources"] = {{"min_depth_m", src(limit_sources.min_depth)},
                        {"max_depth_m", src(limit_sources.max_depth)},
                        {"max_incidence_deg", src(limit_sources.max_incidence)}};
  j["pixel_mask"] = pixelMaskName(pixel_mask);
  j["sensor"] = sensor;
  j["allocation"] = allocation;
  j["reference_depth_m"] = reference_depth_m;
  j["reference_incidence_deg"] = reference_incidence_rad * 180.0 / M_PI;
  j["normal_max_depth_jump_rel"] = normal_max_depth_jump_rel;
  j["normal_radius_px"] = normal_radius_px;
  j["refine_poses"] = poseRefinementName(refine_poses);
  if (refine_poses != PoseRefinement::None) {
    j["icp_iterations"] = icp.iterations;
    j["icp_max_distance_m"] = icp.max_distance_m;
    j["icp_max_normal_angle_deg"] = icp.max_normal_angle_rad * 180.0 / M_PI;
    j["icp_min_inliers"] = icp.min_inliers;
    j["icp_pixel_stride"] = icp.pixel_stride;
    j["icp_normal_radius_px"] = icp.normal_radius_px;
    j["icp_max_step_m"] = icp.max_step_m;
    j["icp_max_step_deg"] = icp.max_step_rad * 180.0 / M_PI;
  }
  return j;
}

void applyFusionConfig(FusionParams& p, const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throwDataError(source, "", "expected a map of fusion parameters");
  for (const auto& item : j.items()) {
    // Not a structured binding: clang 15 (the fuzz build) cannot capture those in lambdas.
    const std::string& key = item.key();
    const nlohmann::json& value = item.value();
    auto num = [&]() -> double {
      if (!value.is_number()) throwDataError(source, key, "expected a number");
      const double v = value.get<double>();
      if (!std::isfinite(v)) throwDataError(source, key, "must be a finite number");
      return v;
    };
    auto nonNegative = [&]() -> double {
      const double v = num();
      if (v < 0) throwDataError(source, key, "must be >= 0");
      return v;
    };
    // One name per prior in every config (Table 3's and Table 9's): the squared value,
    // in truncation units. The older spellings still read, with a warning.
    auto deprecated = [&](const char* use) {
      spdlog::warn("{}: {}: deprecated key, write {} (normalized by truncation_m, THESIS-NOTES note 2)", source, key,
                   use);
    };
    if (key == "voxel_size_m")
      p.voxel_size_m = num();
    else if (key == "truncation_m")
      p.truncation_m = num();
    else if (key == "tau0_sq_normalized")
      p.tau0_sq = nonNegative();
    else if (key == "tau0_sq") {
      deprecated("tau0_sq_normalized");
      p.tau0_sq = nonNegative();
    } else if (key == "tau0_normalized") {
      deprecated("tau0_sq_normalized (the square of tau0_normalized)");
      const double t = nonNegative();
      p.tau0_sq = t * t;
    } else if (key == "v0_normalized")
      p.v0 = nonNegative();
    else if (key == "v0") {
      deprecated("v0_normalized");
      p.v0 = nonNegative();
    } else if (key == "sigma_threshold" || key == "sigma_threshold_normalized")
      p.sigma_threshold = num();
    else if (key == "weight_threshold")
      p.weight_threshold = num();
    else if (key == "memory_limit_gb") {
      const double gb = num();
      if (!(gb > 0)) throwDataError(source, key, "must be > 0");
      p.memory_limit_bytes = gb * double(1ull << 30);
    } else if (key == "min_depth_m") {
      p.min_depth_m = nonNegative();
      p.limit_sources.min_depth = source;
    } else if (key == "max_depth_m") {
      p.max_depth_m = num();
      p.limit_sources.max_depth = source;
    } else if (key == "max_incidence_deg") {
      const double deg = num();
      if (!(deg > 0 && deg <= 90)) throwDataError(source, key, "must be in (0, 90] degrees");
      p.max_incidence_rad = deg * M_PI / 180.0;
      p.limit_sources.max_incidence = source;
    } else if (key == "limit_sources") {
      // as toJson writes it (volume files): where each limit came from
      if (!value.is_object()) throwDataError(source, key, "expected a map of strings");
      const auto text = [&](const char* k, std::string& out) {
        if (value.contains(k) && value[k].is_string()) out = value[k].get<std::string>();
      };
      text("min_depth_m", p.limit_sources.min_depth);
      text("max_depth_m", p.limit_sources.max_depth);
      text("max_incidence_deg", p.limit_sources.max_incidence);
    } else if (key == "pixel_mask") {
      if (!value.is_string()) throwDataError(source, key, "expected common or own");
      try {
        p.pixel_mask = parsePixelMask(value.get<std::string>(), key);
      } catch (const UsageError&) {
        throwDataError(source, key, "expected common or own, got '" + value.get<std::string>() + "'");
      }
    } else if (key == "reference_depth_m")
      p.reference_depth_m = num();
    else if (key == "reference_incidence_deg")
      p.reference_incidence_rad = num() * M_PI / 180.0;
    else if (key == "normal_max_depth_jump_rel")
      p.normal_max_depth_jump_rel = num();
    else if (key == "normal_radius_px") {
      const double r = num();
      if (r < 1 || r > 16 || r != std::floor(r))
        throwDataError(source, key, "expected a whole number of pixels in [1, 16]");
      p.normal_radius_px = static_cast<int>(r);
    } else if (key == "refine_poses") {
      if (!value.is_string()) throwDataError(source, key, "expected none or icp");
      try {
        p.refine_poses = parsePoseRefinement(value.get<std::string>(), key);
      } catch (const UsageError&) {
        throwDataError(source, key, "expected none or icp, got '" + value.get<std::string>() + "'");
      }
    } else if (key.rfind("icp_", 0) == 0) {
      const auto whole = [&]() {
        const double v = num();
        if (v != std::floor(v) || std::abs(v) > 1e9) throwDataError(source, key, "expected a whole number");
        return static_cast<int>(v);
      };
      if (key == "icp_iterations")
        p.icp.iterations = whole();
      else if (key == "icp_max_distance_m")
        p.icp.max_distance_m = num();
      else if (key == "icp_max_normal_angle_deg")
        p.icp.max_normal_angle_rad = num() * M_PI / 180.0;
      else if (key == "icp_min_inliers")
        p.icp.min_inliers = whole();
      else if (key == "icp_pixel_stride")
        p.icp.pixel_stride = whole();
      else if (key == "icp_normal_radius_px")
        p.icp.normal_radius_px = whole();
      else if (key == "icp_max_step_m")
        p.icp.max_step_m = num();
      else if (key == "icp_max_step_deg")
        p.icp.max_step_rad = num() * M_PI / 180.0;
      else
        throwDataError(source, key, "unknown fusion parameter");
    } else if (key == "dense_auto_max_voxels")
      p.dense_auto_max_voxels = num();
    else if (key == "open3d_block_count")
      p.open3d_block_count = static_cast<int>(num());
    else if (key == "sensor") {
      if (!value.is_string()) throwDataError(source, key, "expected a string");
      p.sensor = value.get<std::string>();
    } else if (key == "allocation") {
      if (!value.is_string()) throwDataError(source, key, "expected auto, sparse or dense");
      p.allocation = value.get<std::string>();
      if (p.allocation != "auto" && p.allocation != "sparse" && p.allocation != "dense")
        throwDataError(source, key, "expected auto, sparse or dense");
    } else if (key == "variant") {
      if (!value.is_string()) throwDataError(source, key, "expected a string");
      try {
        p.variant = parseVariant(value.get<std::string>());
      } catch (const UsageError& e) {
        throwDataError(source, key, e.what());
      }
    } else if (key == "bounds_m") {
      if (value.is_string() && value.get<std::string>() == "auto") {
        p.bounds.reset();
      } else {
        if (!value.is_array() || value.size() != 6) throwDataError(source, key, "expected [x0,y0,z0,x1,y1,z1] or auto");
        Eigen::Vector3d lo, hi;
        for (int a = 0; a < 3; ++a) {
          if (!value[a].is_number() || !value[a + 3].is_number()) throwDataError(source, key, "expected numbers");
          lo[a] = value[a].get<double>();
          hi[a] = value[a + 3].get<double>();
        }
        if ((hi.array() <= lo.array()).any()) throwDataError(source, key, "max corner must exceed min corner");
        p.bounds = Eigen::AlignedBox3d(lo, hi);
      }
    } else if (key == "description" || key == "source" || key == "units") {
      // documentation keys
    } else {
      throwDataError(source, key, "unknown fusion parameter");
    }
  }
  if (!(p.voxel_size_m > 0)) throwDataError(source, "voxel_size_m", "must be > 0");
  if (!(p.truncation_m > 0)) throwDataError(source, "truncation_m", "must be > 0");
  // Only when both ends were given: the other may still come from the sensor (withSensorLimits checks then).
  if (!p.limit_sources.min_depth.empty() && !p.limit_sources.max_depth.empty() && !(p.max_depth_m > p.min_depth_m))
    throwDataError(source, "max_depth_m", "must exceed min_depth_m");
  p.icp.validate(source);
}

FusionParams withSensorLimits(FusionParams p, const sensor::NoiseModel& noise) {
  const sensor::SensorLimits& l = noise.limits();
  const std::string by_sensor = "sensor " + noise.name();
  const auto take = [&](std::string& source, const std::optional<double>& value, double& field) {
    if (!source.empty()) return;
    if (value) {
      field = *value;
      source = by_sensor;
    } else {
      source = "default";
    }
  };
  take(p.limit_sources.min_depth, l.min_depth_m, p.min_depth_m);
  take(p.limit_sources.max_depth, l.max_depth_m, p.max_depth_m);
  take(p.limit_sources.max_incidence, l.max_incidence_rad, p.max_incidence_rad);
  if (!(p.max_depth_m > p.min_depth_m))
    throwUsageError("FusionParams::max_depth_m", "the depth range [" + std::to_string(p.min_depth_m) + ", " +
                                                     std::to_string(p.max_depth_m) + "] m is empty (min from " +
                                                     p.limit_sources.min_depth + ", max from " +
                                                     p.limit_sources.max_depth + ")");
  return p;
}

double resolveSigmaThreshold(const FusionParams& p, const sensor::NoiseModel& noise) {
  if (p.sigma_threshold >= 0) return p.sigma_threshold;
  const double s = noise.sigma(p.reference_depth_m, p.reference_incidence_rad) / p.truncation_m;
  const double var1 = (p.variant == Variant::Proposed ? std::max(p.tau0_sq, 0.0) : 0.0) + s * s;
  return std::sqrt(var1 / 3.0);
}

}  // namespace probgrasp::fusion
