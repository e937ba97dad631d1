#include "probgrasp/sensor/noise_model.hpp"

#include <cmath>
#include <filesystem>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"

namespace probgrasp::sensor {
namespace {
constexpr double kHalfPi = 1.57079632679489661923;

// theta / (pi/2 - theta)^2, the hyperbolic angular growth of stereo error (Ahn et al.).
double ahnAngular(double theta) {
  const double gap = kHalfPi - theta;
  return theta / (gap * gap);
}

// z^{3/2} as z sqrt(z): within an ulp of std::pow(z, 1.5) and several times cheaper (the
// fusion's per-pixel preparation evaluates it ~300k times per 640x480 frame; bench/fusion).
inline double pow15(double z) { return z * std::sqrt(z); }

/// c0 + c1 z + c2 z^2 + k z^{3/2} theta / (pi/2 - theta)^2 for n pixels, each with the
/// operations of the scalar sigma() in its order (IEEE mul, add, div, sqrt; no FMA on the
/// x86-64 baseline), so out[i] equals sigma(z[i], theta[i]) bit for bit. With c1 = 0 the
/// c1 term is left out, as EnsensoModel::sigma does (adding +0 would not change a value
/// anyway). GCC does not vectorize std::sqrt without -fno-math-errno, hence the intrinsics.
template <bool kLinear>
void ahnSigmaBatch(double c0, double c1, double c2, double k, const double* z, const double* theta, size_t n,
                   double* out) {
  size_t i = 0;
#if defined(__SSE2__)
  const __m128d vc0 = _mm_set1_pd(c0), vc1 = _mm_set1_pd(c1), vc2 = _mm_set1_pd(c2), vk = _mm_set1_pd(k),
                half_pi = _mm_set1_pd(kHalfPi);
  for (; i + 2 <= n; i += 2) {
    const __m128d zz = _mm_loadu_pd(z + i), th = _mm_loadu_pd(theta + i);
    __m128d s = vc0;
    if constexpr (kLinear) s = _mm_add_pd(s, _mm_mul_pd(vc1, zz));
    s = _mm_add_pd(s, _mm_mul_pd(_mm_mul_pd(vc2, zz), zz));
    const __m128d gap = _mm_sub_pd(half_pi, th);
    const __m128d ang = _mm_div_pd(th, _mm_mul_pd(gap, gap));
    const __m128d p15 = _mm_mul_pd(zz, _mm_sqrt_pd(zz));
    _mm_storeu_pd(out + i, _mm_add_pd(s, _mm_mul_pd(_mm_mul_pd(vk, p15), ang)));
  }
#endif
  for (; i < n; ++i) {
    const double zz = z[i];
    double s = c0;
    if constexpr (kLinear) s = s + c1 * zz;
    s = s + c2 * zz * zz;
    out[i] = s + k * pow15(zz) * ahnAngular(theta[i]);
  }
}
}  // namespace

void NoiseModel::sigmaBatch(const double* z_m, const double* theta_rad, size_t n, double* out) const {
  for (size_t i = 0; i < n; ++i) out[i] = sigma(z_m[i], theta_rad[i]);
}

double AhnD435Model::sigma(double z, double theta) const {
  return p_.c0_m + p_.c1 * z + p_.c2_per_m * z * z + p_.angular_coeff * pow15(z) * ahnAngular(theta);
}

void AhnD435Model::sigmaBatch(const double* z_m, const double* theta_rad, size_t n, double* out) const {
  ahnSigmaBatch<true>(p_.c0_m, p_.c1, p_.c2_per_m, p_.angular_coeff, z_m, theta_rad, n, out);
}

nlohmann::json AhnD435Model::parameters() const {
  return {{"model", "d435"},         {"source", "Ahn et al. 2019 (thesis eq 41, THESIS-NOTES note 4)"},
          {"c0_m", p_.c0_m},         {"c1", p_.c1},
          {"c2_per_m", p_.c2_per_m}, {"angular_coeff_per_m_sqrt", p_.angular_coeff}};
}

double EnsensoModel::sigma(double z, double theta) const {
  return p_.c0_m + p_.c2_per_m * z * z + p_.angular_coeff * pow15(z) * ahnAngular(theta);
}

void EnsensoModel::sigmaBatch(const double* z_m, const double* theta_rad, size_t n, double* out) const {
  ahnSigmaBatch<false>(p_.c0_m, 0.0, p_.c2_per_m, p_.angular_coeff, z_m, theta_rad, n, out);
}

nlohmann::json EnsensoModel::parameters() const {
  return {{"model", "ensenso"},
          {"source",
           "theoretical, not a fitted Ensenso model: eq 37 with ROBI Ensenso N35 f=1083.097 px, b=0.1011839 m, "
           "sigma_d=0.1 px (assumed); Ahn's D435 angular form rescaled in proportion to the head-on sigma at 0.5 m"},
          {"c0_m", p_.c0_m},
          {"c2_per_m", p_.c2_per_m},
          {"angular_coeff_per_m_sqrt", p_.angular_coeff}};
}

double NguyenKinectModel::sigma(double z, double theta) const {
  const double gap = kHalfPi - theta;
  const double dz = z - p_.z0_m;
  return p_.c0_m + p_.c2_per_m * dz * dz + p_.angular_coeff / std::sqrt(z) * theta * theta / (gap * gap);
}

nlohmann::json NguyenKinectModel::parameters() const {
  return {{"model", "kinect"}, {"source", "Nguyen, Izadi, Lovell 2012"},  {"c0_m", p_.c0_m}, {"c2_per_m", p_.c2_per_m},
          {"z0_m", p_.z0_m},   {"angular_coeff_m_sqrt", p_.angular_coeff}};
}

nlohmann::json ConstantModel::parameters() const { return {{"model", "constant"}, {"sigma_m", sigma_m_}}; }

std::unique_ptr<NoiseModel> makeNoiseModel(const std::string& name) {
  if (name == "d435" || name == "realsense") return std::make_unique<AhnD435Model>();
  if (name == "ensenso") return std::make_unique<EnsensoModel>();
  if (name == "kinect") return std::make_unique<NguyenKinectModel>();
  if (name == "constant") return std::make_unique<ConstantModel>();
  throwUsageError("sensor", "unknown sensor model '" + name + "' (d435, ensenso, kinect, constant, or a YAML file)");
}

std::unique_ptr<NoiseModel> loadNoiseModel(const std::string& path) {
  const YAML::Node y = loadYamlFile(path);
  if (!y.IsMap() || !y["model"]) throwDataError(path, "model", "missing (d435 | ensenso | kinect | constant)");
  const std::string model = y["model"].as<std::string>();
  // Each model's coefficients; max_incidence_deg is the fusion gate read from the same file.
  const auto keys = [&](std::initializer_list<const char*> allowed) { refuseUnknownYamlKeys(y, allowed, path, ""); };
  if (model == "d435") keys({"model", "max_incidence_deg", "c0_m", "c1", "c2_per_m", "angular_coeff_per_m_sqrt"});
  if (model == "ensenso") keys({"model", "max_incidence_deg", "c0_m", "c2_per_m", "angular_coeff_per_m_sqrt"});
  if (model == "kinect") keys({"model", "max_incidence_deg", "c0_m", "c2_per_m", "z0_m", "angular_coeff_m_sqrt"});
  if (model == "constant") keys({"model", "max_incidence_deg", "sigma_m"});
  auto number = [&](const char* key, double fallback) {
    if (!y[key]) return fallback;
    try {
      const double v = y[key].as<double>();
      if (!std::isfinite(v)) throwDataError(path, key, "must be finite");
      // Every coefficient of the models scales a non-negative term of sigma: a negative one
      // would give a negative (or zero) standard deviation somewhere in the depth range.
      if (v < 0) throwDataError(path, key, "must be >= 0");
      return v;
    } catch (const YAML::Exception&) {
      throwDataError(path, key, "must be a number");
    }
  };
  if (model == "d435") {
    AhnD435Model::Params p;
    p.c0_m = number("c0_m", p.c0_m);
    p.c1 = number("c1", p.c1);
    p.c2_per_m = number("c2_per_m", p.c2_per_m);
    p.angular_coeff = number("angular_coeff_per_m_sqrt", p.angular_coeff);
    return std::make_unique<AhnD435Model>(p);
  }
  if (model == "ensenso") {
    EnsensoModel::Params p;
    p.c0_m = number("c0_m", p.c0_m);
    p.c2_per_m = number("c2_per_m", p.c2_per_m);
    p.angular_coeff = number("angular_coeff_per_m_sqrt", p.angular_coeff);
    return std::make_unique<EnsensoModel>(p);
  }
  if (model == "kinect") {
    NguyenKinectModel::Params p;
    p.c0_m = number("c0_m", p.c0_m);
    p.c2_per_m = number("c2_per_m", p.c2_per_m);
    p.z0_m = number("z0_m", p.z0_m);
    p.angular_coeff = number("angular_coeff_m_sqrt", p.angular_coeff);
    return std::make_unique<NguyenKinectModel>(p);
  }
  if (model == "constant") {
    const double s = number("sigma_m", 0.001);
    if (s <= 0) throwDataError(path, "sigma_m", "must be positive");
    return std::make_unique<ConstantModel>(s);
  }
  throwDataError(path, "model", "unknown model '" + model + "'");
}

std::unique_ptr<NoiseModel> resolveNoiseModel(const std::string& name_or_path, const std::string& config_dir) {
  namespace fs = std::filesystem;
  if (name_or_path.find('/') != std::string::npos || fs::path(name_or_path).extension() == ".yaml")
    return loadNoiseModel(name_or_path);
  const fs::path file = fs::path(config_dir) / "sensors" / (name_or_path + ".yaml");
  if (fs::exists(file)) return loadNoiseModel(file.string());
  return makeNoiseModel(name_or_path);
}

}  // namespace probgrasp::sensor
