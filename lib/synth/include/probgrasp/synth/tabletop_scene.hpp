#pragma once
// `synth:tabletop`: one target object (procedural, or a YCB mesh) standing on a table,
// optionally with distractors around it, seen by a D435-like camera from views on a
// hemisphere around the target (THESIS-NOTES 9 conventions), 5 Hz timestamps, and two
// recordings of the same poses: the D435 model's noise (Ahn et al. 2019, note 4) and a
// noise-free ground truth (exact renders, quantised to the depth unit).
//
// World = robot base frame: the table top is the plane z = table_top_z_m (0 by default),
// the target stands at target_xy_m. Seeds: layout, cameras and noise use separate streams
// of `seed`, so the same seed with more views keeps the first views' layout.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/scene.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/io/robi.hpp"
#include "probgrasp/sensor/depth_noise.hpp"
#include "probgrasp/synth/bin_scene.hpp"

namespace probgrasp::synth {

/// Everything that defines a tabletop scene; units in the names. Defaults are the values
/// of configs/synth/tabletop.yaml (a test keeps the two equal).
struct TabletopParams {
  // --- what the spec selects ---
  std::string object = "cylinder";  ///< procedural name (box|cylinder|sphere|superquadric) or Ycb*
  int views = 16;                   ///< camera views (Table 9: 16 view candidates)
  std::uint64_t seed = 1;
  int objects = 1;                     ///< target + objects-1 procedural distractors
  std::string sensor = "d435";         ///< noise model name (sensor::makeNoiseModel)
  std::string resolution = "640x480";  ///< 640x480 | 1280x720 (D435 depth/colour modes)
  std::string ycb_root;                ///< spec key ycb_root (empty: env, then the repository / installed datasets/ycb)

  // --- table (a thin box, top at table_top_z_m) ---
  Eigen::Vector2d table_size_m{1.0, 1.0};
  double table_thickness_m = 0.03;
  double table_top_z_m = 0.0;
  Eigen::Vector2d table_centre_xy_m{0.5, 0.0};
  Eigen::Vector2d target_xy_m{0.5, 0.0};

  // --- procedural shapes (object frame: centred, z up; they stand on their bottom face) ---
  Eigen::Vector3d box_size_m{0.05, 0.06, 0.12};
  double cylinder_radius_m = 0.03;
  double cylinder_height_m = 0.12;
  double sphere_radius_m = 0.035;
  Eigen::Vector3d superquadric_half_axes_m{0.03, 0.025, 0.05};
  double superquadric_e1 = 0.4, superquadric_e2 = 0.4;  ///< exponents (1 = ellipsoid, -> 0 = box)

  // --- distractors (procedural, random kind and size, resting upright) ---
  double distractor_scale_min = 0.6;  ///< times the default size of the kind [1]
  double distractor_scale_max = 1.0;
  double distractor_gap_m = 0.02;   ///< minimum clearance between footprint circles
  double distractor_ring_m = 0.12;  ///< distractors within this distance beyond the clearance

  // --- cameras (hemisphere around the target's bbox centre, note 9) ---
  double theta_min_deg = 15.0;  ///< polar angle from the vertical
  double theta_max_deg = 60.0;
  double distance_min_m = 0.40;
  double distance_max_m = 0.60;
  double frame_period_s = 0.2;  ///< timestamps 0.2 s apart (5 Hz) with one frame per view
  /// Sensor frames recorded while the camera dwells at each view (the thesis fuses at the
  /// sensor rate, 30 Hz: several hundred frames before a grasp, thesis 4.3 and 5.4.1). Each
  /// frame gets its own noise draw; 1 = one frame per view (the policy-rate recording).
  int frames_per_view = 1;
  double sensor_rate_hz = 30.0;  ///< spacing of the frames within a view [Hz]
  /// Time at one view [s]: max(frame_period_s, frames_per_view / sensor_rate_hz).
  double dwellTime() const;

  // --- the camera (D435-like) ---
  double focal_vga_px = 615.0;  ///< fx = fy at 640x480; scaled by 1.5 at 1280x720
  double depth_unit_m = 1e-4;   ///< 0.1 mm per count (D435 depth-units option)
  double max_render_depth_m = 3.0;

  // --- workspace suggestion (Table 9: a 0.3 m TSDF cube around the target) ---
  double workspace_size_m = 0.3;
  double workspace_below_table_m = 0.03;  ///< the cube starts this far below the table top

  // --- noise application (materials: 0 table, 1 objects) ---
  sensor::DepthNoiseParams noise = defaultNoise();

  Intrinsics intrinsics() const;
  bool isYcb() const { return object.rfind("Ycb", 0) == 0; }
  /// Throws DataError (naming `source` and the field) for impossible values.
  void validate(const std::string& source) const;
  static sensor::DepthNoiseParams defaultNoise();
};

nlohmann::json toJson(const TabletopParams& p);

/// Reads a YAML file with sections `table`, `target`, `shapes`, `distractors`, `cameras`,
/// `camera`, `workspace`, `noise` (see configs/synth/tabletop.yaml) over `defaults`.
/// Throws DataError naming file/key.
TabletopParams loadTabletopParams(const std::string& yaml_path, const TabletopParams& defaults = {});

/// Spec parameters: object=NAME, views=N, frames_per_view=K, seed=N, objects=K, sensor=
/// d435|..., resolution=640x480|1280x720, ycb_root=DIR, config=FILE.yaml, gt=0|1 (which
/// recording to open).
/// Throws UsageError naming the key for unknown keys or values (also an unknown object).
TabletopParams tabletopParamsFromSpec(const io::DatasetSpec& spec);

/// The canonical spec (selecting parameters, sorted, without gt and ycb_root).
std::string canonicalTabletopSpec(const TabletopParams& p, const std::string& config_file = "");

/// The procedural object names (box, cylinder, sphere, superquadric).
std::vector<std::string> tabletopProceduralObjects();

/// The placed objects and the table, before any camera.
struct TabletopLayout {
  Scene scene;                        ///< objects: target (id 1), distractors (2..K); fixtures: table (id -1)
  std::vector<std::string> kinds;     ///< per object: procedural kind or YCB name
  std::string mesh_source;            ///< target mesh file (YCB) or "procedural"
  Eigen::AlignedBox3d target_bounds;  ///< world bbox of the placed target [m]
  Eigen::Vector3d look_at;            ///< view-hemisphere centre = target bbox centre [m]
  Eigen::AlignedBox3d workspace;      ///< suggested fusion bounds (Table 9 cube) [m]
};

/// Target and distractors (deterministic by seed), each resting on the table.
TabletopLayout makeTabletopLayout(const TabletopParams& p);

/// Camera poses on the hemisphere around `look_at`: theta stratified over
/// [theta_min, theta_max] with jitter, golden-angle phi, distance uniform in
/// [distance_min, distance_max]; p = c + r (sin t cos f, sin t sin f, cos t); optical axis
/// (+z_C) through c, image x along increasing phi (THESIS-NOTES 9).
struct TabletopView {
  Transform T_W_C;
  double theta_rad = 0, phi_rad = 0, distance_m = 0;
};
std::vector<TabletopView> makeTabletopCameraViews(const TabletopParams& p, const Eigen::Vector3d& look_at);

/// The suggested workspace box: x, y centred on the target's bbox centre, z from
/// table_top - workspace_below_table up, edge workspace_size_m (Table 9).
Eigen::AlignedBox3d tabletopWorkspace(const TabletopParams& p, const Eigen::AlignedBox3d& target_bounds);

/// Layout, cameras, rendering and both recordings, ready for io::writeRobiScene (OBJECT
/// folder "Tabletop", Scene_1, sensor folder per sensor). Frame n = view v * frames_per_view
/// + j, at time v * dwellTime() + j / sensor_rate_hz, uses noise stream n; the ground truth
/// is noise-free (the same exact frame at each of a view's times). `exact_depth` (optional)
/// receives one render per view.
io::RobiSceneData generateTabletopScene(const TabletopParams& p, TabletopLayout* layout_out = nullptr,
                                        std::vector<DepthImage>* exact_depth = nullptr);

}  // namespace probgrasp::synth
