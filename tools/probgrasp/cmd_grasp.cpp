// `probgrasp grasp --volume V.pgv --bbox x0,y0,z0,x1,y1,z1 --out G.json` (CLI.md): plan
// 6-DOF parallel-jaw grasps on a fused volume for the object inside the box (thesis 5.1-5.3,
// or the baselines of 2.1.6 / 2.2.6 with --evaluator).
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "grasp_options.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "volume_inputs.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {

struct GraspOptions {
  std::string volume, bbox, out, out_mesh, frame = "world", camera_pose, support_plane = "auto";
  GraspCliOptions grasp;
};

// T_F_W for `--frame`: world (identity), base (the robot base, --robot-base), camera
// (--camera-pose T_W_cam).
Eigen::Isometry3d outputFrame(const GraspOptions& o, const GraspSetup& setup) {
  if (o.frame == "camera") {
    if (o.camera_pose.empty()) throwUsageError("--frame", "camera needs --camera-pose x,y,z,qx,qy,qz,qw");
    const auto v = parseNumberList(o.camera_pose, "--camera-pose", 7);
    try {
      return transformFromXyzQuat({v[0], v[1], v[2]}, {v[3], v[4], v[5], v[6]}, "--camera-pose", "quaternion")
          .inverse();
    } catch (const DataError& e) {
      throwUsageError("--camera-pose", e.what());
    }
  }
  if (!o.camera_pose.empty()) throwUsageError("--camera-pose", "only used with --frame camera");
  if (o.frame == "base") {
    if (!setup.reach) throwUsageError("--frame", "base needs --robot (and --robot-base)");
    return setup.reach->T_W_base.inverse();
  }
  return Eigen::Isometry3d::Identity();
}

void runGrasp(const GraspOptions& o, GlobalOptions& g) {
  if (!o.volume.empty() && !fs::exists(o.volume)) throwDataError(o.volume, "", "volume file not found");
  std::unique_ptr<fusion::TsdfVolume> vol;
  {
    StageTimer::Scope s(&g.timer, "load");
    vol = fusion::loadVolume(o.volume);
  }
  const fusion::FusionParams fp = fusionParamsOf(*vol, o.volume);
  const Eigen::AlignedBox3d box = parseTargetBoxIn(o.bbox, *vol);
  GraspSetup setup;
  resolveGraspSetup(o.grasp, g, setup);
  nlohmann::json plane_record;
  {
    StageTimer::Scope s(&g.timer, "support_plane");
    plane_record = resolveSupportPlane(o.support_plane, o.volume, *vol, fp, box, setup);
  }
  const grasp::GripperModel& gripper = setup.gripper;
  const Eigen::Isometry3d T_F_W = outputFrame(o, setup);

  grasp::GraspResult r;
  {
    StageTimer::Scope s(&g.timer, "plan");
    r = grasp::planGrasps(*vol, fp, box, gripper, *setup.lut, setup.params, setup.reachability(), &g.timer);
  }

  const std::string why = r.emptyReason();
  if (!why.empty()) spdlog::warn("{}: {}", o.volume, why);
  // No grasp: no mesh file (an empty PLY would look like an answer); the JSON says why.
  if (!o.out_mesh.empty() && !r.grasps.empty()) {
    // The gripper at each reported grasp, at its pre-grasp opening, in world.
    TriangleMesh merged;
    for (const grasp::Grasp& gr : r.grasps)
      merged.append(gripper.mesh(setup.openingFor(gr.width_m)).transformed(gr.T_W_tcp));
    StageTimer::Scope s(&g.timer, "write_mesh");
    geometry::writeMeshPly(merged, o.out_mesh);
  }

  nlohmann::json j = grasp::toJson(r, T_F_W, o.frame);
  j["command"] = "grasp";
  j["volume"] = o.volume;
  j["variant"] = vol->metadata.value("variant", "");
  j["bbox_m"] = {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z()};
  j["gripper"] = gripper.name;
  j["robot"] = setup.robot ? nlohmann::json(setup.robot->name) : nlohmann::json(nullptr);
  nlohmann::json params = graspParametersJson(o.grasp, setup);
  params["fusion"] = fp.toJson();
  params["support_plane"] = plane_record;
  j["parameters"] = params;
  j["mesh"] = !o.out_mesh.empty() && !r.grasps.empty() ? nlohmann::json(o.out_mesh) : nlohmann::json(nullptr);
  emitResult(j, o.out, g);
}

void registerGrasp(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<GraspOptions>();
  auto* sub = app.add_subcommand("grasp", "Sample and rank parallel-jaw grasps on a fused volume (thesis 5.1-5.3)");
  sub->add_option("--volume", o->volume, "Volume file written by fuse --out-volume (.pgv)")->required();
  sub->add_option("--bbox", o->bbox, "Target box x0,y0,z0,x1,y1,z1 in world [m]")->required();
  sub->add_option("--out", o->out, "Write the JSON result here (default: stdout)");
  addGraspOptions(sub, o->grasp);
  sub->add_option("--support-plane", o->support_plane,
                  "Support plane (table top) that blocks the hand, the wrist and the arm: auto (RANSAC plane fit of "
                  "the fused surface outside --bbox, normal within 30 deg of world +z; none when no plane holds 20 % "
                  "of those points), none (no plane check), or A,B,C,D for the plane A x + B y + C z = D in world "
                  "(n.x = d after normalizing; x in metres, D in metres for a unit normal; the free side is where "
                  "(A,B,C) points). Recorded in the JSON under parameters.support_plane")
      ->capture_default_str();
  sub->add_option("--out-mesh", o->out_mesh,
                  "Write the gripper meshes at the reported grasps as one PLY, in world (not written when no grasp "
                  "passed)");
  sub->add_option("--frame", o->frame,
                  "Frame of the reported poses: world (the volume's), base (the robot base, needs --robot), camera "
                  "(needs --camera-pose)")
      ->check(CLI::IsMember({"world", "base", "camera"}))
      ->capture_default_str();
  sub->add_option("--camera-pose", o->camera_pose, "With --frame camera: T_W_cam as x,y,z,qx,qy,qz,qw [m]");
  sub->callback([o, &g] { setAction([o, &g] { runGrasp(*o, g); }); });
}

}  // namespace

PROBGRASP_REGISTER_COMMAND(grasp, registerGrasp);

}  // namespace probgrasp::cli
