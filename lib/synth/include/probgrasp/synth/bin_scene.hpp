#pragma once
// `synth:bin`: a ROBI-like bin-picking scene generated from a seed. A bin
// (geometry::makeBin) filled with procedural parts (gears, hex screws, superquadrics,
// cylinders, boxes of 1-4 cm) dropped in and settled with Bullet, an Ensenso-like depth
// camera on a view sphere from 45 to 90 deg elevation at 0.4-0.6 m, and two recordings
// of the same poses: the noisy sensor (sensor model + the material's surface noise and
// dropouts) and a "sprayed" ground truth (the sensor model alone), like ROBI's GT_Depth_Raw.
//
// Seeds: the layout depends on (fill, seed) only, cameras and noise on (fill, seed) too,
// so the three material variants of one fill and seed show the same parts from the same
// poses and differ only in surface noise.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/scene.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/io/robi.hpp"
#include "probgrasp/sensor/depth_noise.hpp"

namespace probgrasp::synth {

enum class Fill { Full, Low };
/// Material classes; the values index DepthNoiseParams::materials (0 is the bin itself).
enum class MaterialClass : int { Matte = 1, Glossy = 2, Chrome = 3 };
enum class SettleMethod { Bullet, Reject };

std::string toString(Fill f);
std::string toString(MaterialClass m);
std::string toString(SettleMethod s);

/// Everything that defines a bin scene; units in the names. Defaults are the values of
/// configs/synth/bin.yaml (a test keeps the two equal).
struct BinSceneParams {
  // --- what the spec selects ---
  Fill fill = Fill::Full;
  MaterialClass material = MaterialClass::Matte;
  std::uint64_t seed = 1;
  int views = 0;                   ///< camera views; 0 = views_full / views_low
  std::string sensor = "ensenso";  ///< noise model name (sensor::makeNoiseModel)
  bool full_resolution = false;    ///< 1280x1024 instead of the 640x512 default
  SettleMethod settle = SettleMethod::Bullet;
  /// Systematic pose error of the noisy recording (pose_drift.hpp): camera-centre shift [mm]
  /// and rotation [deg] reached at the last view; 0 = exact poses. Kept in the spec's units
  /// so that the canonical spec prints the given decimals.
  double pose_error_mm = 0;
  double pose_error_deg = 0;
  /// Camera path: false = the view sphere (ROBI-like still views, 1 s apart); true = a
  /// hand-held sweep (`path=handheld`, makeHandheldCameraPath): frames at path_rate_hz,
  /// the camera centre moving at path_speed_mps around the bin.
  bool handheld = false;
  double path_speed_mps = 0.5;   ///< camera-centre speed of the hand-held path [m/s]
  double path_rate_hz = 30.0;    ///< frame rate of the hand-held path [Hz]
  double path_distance_m = 0.5;  ///< camera distance from the look-at point [m]

  // --- bin and parts ---
  Eigen::Vector3d bin_outer_m{0.20, 0.15, 0.05};
  double bin_wall_m = 0.005;
  int parts_full = 60;
  int parts_low = 12;
  double part_min_size_m = 0.01;  ///< smallest characteristic part size (extent)
  double part_max_size_m = 0.04;  ///< largest

  // --- settling (Bullet, fixed time step) ---
  double settle_time_s = 2.5;
  double time_step_s = 1.0 / 240.0;
  double friction = 0.5;
  double restitution = 0.1;

  // --- cameras (view sphere around the bin centre) ---
  int views_full = 16;
  int views_low = 10;
  double elevation_min_deg = 45.0;
  double elevation_max_deg = 90.0;
  double distance_min_m = 0.40;
  double distance_max_m = 0.60;
  double look_at_height_m = 0.015;  ///< look-at point above the bin floor

  // --- the camera (Ensenso N35 of ROBI: 1280x1024, f = 1083.097 px, 0.03125 mm units) ---
  double focal_full_px = 1083.097046;
  double depth_unit_m = 3.125e-5;
  double max_render_depth_m = 2.0;

  // --- noise application (materials: 0 bin, 1 matte, 2 glossy, 3 chrome) ---
  sensor::DepthNoiseParams noise = defaultNoise();

  int viewCount() const { return views > 0 ? views : handheld ? 90 : (fill == Fill::Full ? views_full : views_low); }
  int partCount() const { return fill == Fill::Full ? parts_full : parts_low; }
  Intrinsics intrinsics() const;
  /// Throws DataError (naming `source` and the field) for impossible values.
  void validate(const std::string& source) const;

  /// The documented default material table and noise settings.
  static sensor::DepthNoiseParams defaultNoise();
};

nlohmann::json toJson(const BinSceneParams& p);

/// Reads a YAML file with sections `bin`, `parts`, `settling`, `cameras`, `camera`,
/// `noise` (see configs/synth/bin.yaml) over `defaults`. Throws DataError naming file/key.
BinSceneParams loadBinSceneParams(const std::string& yaml_path, const BinSceneParams& defaults = {});

/// Spec parameters: fill=full|low, material=matte|glossy|chrome, seed=N, views=N,
/// sensor=ensenso|d435|kinect|constant, resolution=half|full, settle=bullet|reject,
/// config=FILE.yaml (base parameters), gt=0|1 (ignored here: which recording to open),
/// pose_error_mm=X, pose_error_deg=Y (systematic drift of the noisy recording's reported
/// poses, >= 0; default 0 = exact poses and the same canonical spec / cache entry as before).
/// Throws UsageError naming the key for unknown keys or values.
BinSceneParams binParamsFromSpec(const io::DatasetSpec& spec);

/// The canonical spec of the scene (all selecting parameters, sorted, without gt), e.g.
/// "synth:bin?fill=full&material=matte&resolution=half&seed=1&sensor=ensenso&settle=bullet&views=16";
/// pose_error_deg / pose_error_mm appear (after material) only when non-zero.
std::string canonicalBinSpec(const BinSceneParams& p, const std::string& config_file = "");

/// The placed parts and the bin, before any camera.
struct BinLayout {
  Scene scene;                          ///< objects = parts (ids 1..n), fixtures = {bin (id -1)}
  std::vector<std::string> part_types;  ///< per object: gear | hex_screw | superquadric | cylinder | box
  Eigen::AlignedBox3d bin_inner;        ///< inside of the bin: floor top to rim, inside the walls [m]
  Eigen::Vector3d look_at;              ///< view-sphere centre [m]
  int dropped = 0;                      ///< parts generated
  int escaped = 0;                      ///< parts that ended outside the bin and were removed
};

/// Random parts (deterministic by fill and seed), settled into the bin.
BinLayout makeBinLayout(const BinSceneParams& p);

struct CameraView {
  Transform T_W_C;
  double elevation_rad = 0;  ///< above the horizontal plane through the look-at point
  double azimuth_rad = 0;
  double distance_m = 0;
};

/// Camera poses on the view sphere around `look_at`: elevation stratified over
/// [elevation_min, elevation_max] with jitter, golden-angle azimuths, distance uniform in
/// [distance_min, distance_max]; optical axis (+z_C) through `look_at`, image x-axis along
/// increasing azimuth.
std::vector<CameraView> makeBinCameraViews(const BinSceneParams& p, const Eigen::Vector3d& look_at);

/// The hand-held path (issue 18): a person walking around the bin with the camera pointed
/// at it. Frame i at t = i / path_rate_hz: the centre orbits the look-at point at
/// path_distance_m, elevation 60 deg + 8 deg sin(2 pi t / 3 s), azimuth advancing so that
/// the centre moves at path_speed_mps; hand shake: per axis, three sinusoids (1-4 Hz,
/// 1.5 mm each, seeded phases) on the centre and on the aim point. Seed stream of (seed, fill).
std::vector<CameraView> makeHandheldCameraPath(const BinSceneParams& p, const Eigen::Vector3d& look_at);

/// Layout, cameras, rendering and both recordings, in memory, ready for io::writeRobiScene.
/// OBJECT folder = material name capitalised ("Matte"), Scene_1 = full, Scene_2 = low
/// (scene_info.json declares the identity GT view mapping); sensor folder per sensor
/// (Ensenso, RealSense for d435, Kinect, Constant). Noisy frame i uses noise stream 2i,
/// its sprayed twin 2i + 1. With a pose error, the noisy recording reports the drifted poses
/// (synth::driftPoses, seeded by (seed, fill)); the images, objects and the sprayed
/// ground-truth recording keep the exact poses. `exact_depth` (optional) receives the noise-free renders.
io::RobiSceneData generateBinScene(const BinSceneParams& p);
io::RobiSceneData generateBinScene(const BinSceneParams& p, std::vector<DepthImage>* exact_depth);

/// ROBI sensor folder for a noise model name.
std::string sensorFolder(const std::string& sensor);

}  // namespace probgrasp::synth
