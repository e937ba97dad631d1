#pragma once
// The two setups of thesis 5.4 on a table in front of the robot (world = robot base frame,
// table top z = table_top_z_m):
//  - `single`: one YCB object (pybullet-object-models subset, lib/synth ycb_model) at a
//    random yaw and position, mass and centre of mass from its URDF, inertia computed
//    from the mesh (mass_properties.hpp), settled by Bullet;
//  - `clutter`: four upright procedural boxes / cylinders placed one after another at
//    random positions, rejected and resampled on overlap of their footprint circles
//    (Breyer et al. 2022's procedure, sizes below); the target is the one least visible
//    from the start view.
// Deterministic by seed: layout, object choice and start-view jitter use separate streams.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/transform.hpp"
#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::sim {

enum class Setup { Single, Clutter };
/// "single" | "clutter"; UsageError naming `field` otherwise.
Setup parseSetup(const std::string& name, const std::string& field = "setup");
std::string setupName(Setup s);

struct SimObject {
  std::string kind;                          ///< YCB name or "box" / "cylinder"
  int id = 1;                                ///< renderer object id (1..n)
  std::shared_ptr<const TriangleMesh> mesh;  ///< object frame [m]
  Transform T_W_O = Transform::Identity();
  double mass_kg = 0.1;
  Eigen::Vector3d com_O_m = Eigen::Vector3d::Zero();            ///< centre of mass, object frame
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Identity();  ///< about com_O_m, object axes
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();             ///< procedural size (box edges; cylinder d, d, h)
  /// Bullet's collision shape: the convex parts (vertices, object frame [m]) of the YCB
  /// model's collision_vhacd.obj, as PyBullet builds a compound of their hulls; empty: the
  /// convex hull of `mesh` (the procedural boxes and cylinders are convex). The hull of a
  /// whole concave mesh fills necks and handles: the fingers start inside it and close
  /// through it without a contact (bench/sim/RESULTS.md, "Collision shapes").
  std::vector<std::vector<Eigen::Vector3d>> collision_parts_O;
  Eigen::AlignedBox3d worldBounds() const;
};

/// Scene parameters (configs/sim/*.yaml section `scene`); units in the names.
struct SceneParams {
  double table_top_z_m = 0.0;
  Eigen::Vector2d table_centre_xy_m{0.5, 0.0};
  Eigen::Vector2d table_size_m{0.8, 0.8};
  double table_thickness_m = 0.05;
  Eigen::Vector2d region_centre_xy_m{0.5, 0.0};  ///< objects are placed around this point
  Eigen::Vector2d single_half_extent_m{0.05, 0.10};
  Eigen::Vector2d clutter_half_extent_m{0.12, 0.12};
  /// YCB objects of `single`, chosen uniformly (the pybullet-object-models subset that a
  /// Panda hand of 8 cm opening can hold somewhere).
  std::vector<std::string> ycb_objects = {"YcbBanana",        "YcbChipsCan",   "YcbCrackerBox",    "YcbFoamBrick",
                                          "YcbGelatinBox",    "YcbHammer",     "YcbMasterChefCan", "YcbMediumClamp",
                                          "YcbMustardBottle", "YcbPear",       "YcbPottedMeatCan", "YcbPowerDrill",
                                          "YcbScissors",      "YcbStrawberry", "YcbTennisBall",    "YcbTomatoSoupCan"};
  std::string ycb_root;  ///< empty: lib/synth's look-up order
  // Clutter shapes: box edges x, y in [box_side_min, box_side_max], height in
  // [height_min, height_max]; cylinder radius in [radius_min, radius_max]. Every shape has
  // one horizontal extent below the 8 cm opening. Density gives the mass.
  int clutter_objects = 4;
  double box_side_min_m = 0.04, box_side_max_m = 0.07;
  double radius_min_m = 0.02, radius_max_m = 0.035;
  double height_min_m = 0.08, height_max_m = 0.15;
  double density_kg_m3 = 250.0;    // light enough for 10 N at friction 0.1 (2 N carry)
  double clutter_gap_m = 0.01;     ///< minimum clearance between footprint circles
  int clutter_max_attempts = 200;  ///< placement attempts for all objects together
  double settle_time_s = 1.0;      ///< Bullet settling after placement
  void validate(const std::string& source) const;
};

/// The start camera: on the sphere around the region centre (plus the target height),
/// azimuth phi from +x (pi = from the robot's side), polar angle theta from the vertical.
struct StartView {
  double theta_deg = 50.0, phi_deg = 180.0, distance_m = 0.45;
  double theta_jitter_deg = 5.0, phi_jitter_deg = 10.0, distance_jitter_m = 0.03;
};

struct SimScene {
  Setup setup = Setup::Single;
  std::uint64_t seed = 0;
  SceneParams params;
  std::vector<SimObject> objects;
  int target = 0;  ///< index into objects
  Transform T_W_camera_start = Transform::Identity();
  std::vector<int> start_visible_px;  ///< per object, pixels seen from the start view
  TriangleMesh tableMesh() const;     ///< world frame
  Transform tablePose() const;        ///< the box centre
  Eigen::Vector3d tableSize() const;
  const SimObject& targetObject() const { return objects.at(static_cast<size_t>(target)); }
};

nlohmann::json toJson(const SimScene& s);

/// Builds, settles and renders (for the visibility count) the scene of `seed`. Throws
/// DataError for missing YCB files (naming the object and folders), UsageError for
/// impossible parameters.
SimScene makeSimScene(Setup setup, std::uint64_t seed, const SceneParams& p, const StartView& start = {});

/// Each object's pixels (index = object) in a coarse 160x120 rendering (focal 615/4 px)
/// from camera pose T_W_C: the table and the other objects occlude.
std::vector<int> visiblePixels(const SimScene& s, const Transform& T_W_C);

}  // namespace probgrasp::sim
