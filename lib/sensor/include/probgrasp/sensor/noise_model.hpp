#pragma once
// Depth sensor noise models sigma_z(z, theta): the standard deviation [m] of a depth
// measurement at depth z [m] on a surface seen at incidence angle theta [rad] (angle
// between the viewing ray and the surface normal). Sources:
//  - d435:     Ahn et al. 2019, thesis eq 41 with the z of THESIS-NOTES note 4
//  - ensenso:  stereo error of eq 37 (quadratic in z) with ROBI's Ensenso N35 camera
//              file, plus Ahn's angular form (coefficient scaled, see EnsensoModel)
//  - kinect:   Nguyen, Izadi, Lovell 2012 (axial noise of Kinect-type sensors)
//  - constant: one sigma everywhere (a baseline, and Bylow-style assumptions)
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace probgrasp::sensor {

/// Measurements beyond this incidence angle are rejected (thesis 3.3.2: 85 deg).
inline constexpr double kMaxIncidenceRad = 85.0 * 3.14159265358979323846 / 180.0;

/// The working range and incidence cut a sensor config states (configs/sensors/*.yaml keys
/// min_depth_m, max_depth_m, max_incidence_deg); unset = the file does not say. The fusion
/// takes them as its defaults (fusion::withSensorLimits) unless its own config says otherwise.
struct SensorLimits {
  std::optional<double> min_depth_m, max_depth_m;  ///< [m]
  std::optional<double> max_incidence_rad;         ///< [rad]
  /// {"min_depth_m", "max_depth_m", "max_incidence_deg"}: the stated ones, null otherwise.
  nlohmann::json toJson() const;
};

class NoiseModel {
 public:
  virtual ~NoiseModel() = default;
  /// The limits of the config the model was loaded from (none for the built-in models).
  const SensorLimits& limits() const { return limits_; }
  void setLimits(const SensorLimits& l) { limits_ = l; }
  /// sigma_z [m] at depth z [m] and incidence theta [rad], theta in [0, pi/2).
  virtual double sigma(double z_m, double theta_rad) const = 0;
  /// out[i] = sigma(z_m[i], theta_rad[i]) for i < n, bit for bit: one virtual call per
  /// batch instead of per pixel, and the built-in models evaluate 2 pixels per SSE2
  /// instruction (the fusion's per-frame preparation, bench/fusion). The default loops sigma().
  virtual void sigmaBatch(const double* z_m, const double* theta_rad, size_t n, double* out) const;
  virtual std::string name() const = 0;
  /// Parameters with units, for JSON results.
  virtual nlohmann::json parameters() const = 0;

 private:
  SensorLimits limits_;
};

/// sigma = c0 + c1 z + c2 z^2 + k z^{3/2} theta / (pi/2 - theta)^2 (eq 41 / note 4).
class AhnD435Model : public NoiseModel {
 public:
  struct Params {
    double c0_m = 0.001063, c1 = 0.0007278, c2_per_m = 0.003949, angular_coeff = 0.022;
  };
  AhnD435Model() = default;
  explicit AhnD435Model(Params p) : p_(p) {}
  double sigma(double z_m, double theta_rad) const override;
  void sigmaBatch(const double* z_m, const double* theta_rad, size_t n, double* out) const override;
  std::string name() const override { return "d435"; }
  nlohmann::json parameters() const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

/// Ensenso N35 (ROBI). Eq 37: sigma_z = z^2 sigma_d / (f b). With ROBI's camera file
/// (f = 1083.097 px, b = 0.1011839 m) and a sub-pixel disparity precision sigma_d =
/// 0.1 px this is c2 = 9.125e-4 per m (0.23 mm at 0.5 m), plus a constant c0 = 0 and
/// Ahn's angular form. The angular coefficient keeps Ahn's proportion between the angular
/// term and the head-on sigma at 0.5 m: 0.022 * sigma_ensenso(0.5, 0) / sigma_d435(0.5, 0)
/// = 0.022 * 2.2813e-4 / 2.4142e-3 = 0.002079 (at 45 deg the noise is then 5x the head-on
/// value, as for the D435). Scaling by the quadratic coefficients alone (0.005083) would make
/// the angular term 10x the head-on noise at 45 deg, since the Ensenso has no constant term.
class EnsensoModel : public NoiseModel {
 public:
  struct Params {
    double c0_m = 0.0, c2_per_m = 9.125e-4, angular_coeff = 0.002079;
  };
  EnsensoModel() = default;
  explicit EnsensoModel(Params p) : p_(p) {}
  double sigma(double z_m, double theta_rad) const override;
  void sigmaBatch(const double* z_m, const double* theta_rad, size_t n, double* out) const override;
  std::string name() const override { return "ensenso"; }
  nlohmann::json parameters() const override;

 private:
  Params p_;
};

/// Nguyen et al. 2012: sigma = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001/sqrt(z) theta^2/(pi/2 - theta)^2.
class NguyenKinectModel : public NoiseModel {
 public:
  struct Params {
    double c0_m = 0.0012, c2_per_m = 0.0019, z0_m = 0.4, angular_coeff = 0.0001;
  };
  NguyenKinectModel() = default;
  explicit NguyenKinectModel(Params p) : p_(p) {}
  double sigma(double z_m, double theta_rad) const override;
  std::string name() const override { return "kinect"; }
  nlohmann::json parameters() const override;

 private:
  Params p_;
};

class ConstantModel : public NoiseModel {
 public:
  explicit ConstantModel(double sigma_m = 0.001) : sigma_m_(sigma_m) {}
  double sigma(double, double) const override { return sigma_m_; }
  void sigmaBatch(const double*, const double*, size_t n, double* out) const override {
    for (size_t i = 0; i < n; ++i) out[i] = sigma_m_;
  }
  std::string name() const override { return "constant"; }
  nlohmann::json parameters() const override;

 private:
  double sigma_m_;
};

/// Built-in model by name (d435 | ensenso | kinect | constant) with default parameters.
/// Throws UsageError for an unknown name.
std::unique_ptr<NoiseModel> makeNoiseModel(const std::string& name);

/// Model from a YAML file (configs/sensors/NAME.yaml): `model: d435|ensenso|kinect|constant`,
/// the model's parameter keys with units (see the files) and the optional limits
/// min_depth_m, max_depth_m, max_incidence_deg (SensorLimits). Throws DataError naming file
/// and key, also for a key the model does not know (a misspelt key must not fall back to a default).
std::unique_ptr<NoiseModel> loadNoiseModel(const std::string& yaml_path);

/// `--sensor` value: a built-in name, a name found as `config_dir/sensors/NAME.yaml`, or a
/// path to a YAML file.
std::unique_ptr<NoiseModel> resolveNoiseModel(const std::string& name_or_path, const std::string& config_dir);

}  // namespace probgrasp::sensor
