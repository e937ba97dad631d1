// `probgrasp handeye`: hand-eye calibration from a folder of target images and robot poses.
// Parses flags into calib::HandEyeParams, calls calib::calibrateHandEyeFromDirectory,
// writes the YAML transform (--out) and the JSON residuals (stdout or --residuals).
#include <filesystem>
#include <memory>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include "cli_common.hpp"
#include "field_flags.hpp"
#include "output_commit.hpp"
#include "probgrasp/calib/calib_data.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::cli {
namespace {

struct HandEyeOptions {
  std::string data, target, intrinsics, out, residuals;
  std::string method = "tsai";
  std::string mode = "eye-in-hand";
  bool no_refine = false;
  bool refine_intrinsics = false;
  int max_iterations = 200;
  int min_images = 3;
  double min_axis_spread = calib::HandEyeParams{}.min_rotation_axis_spread;
  std::string robot, choose = "auto";
  double robot_position_sigma_m = calib::HandEyeParams{}.robot_position_sigma_m;
  double robot_rotation_sigma_deg = calib::HandEyeParams{}.robot_rotation_sigma_rad * 180.0 / M_PI;
  double pixel_sigma_px = 0, huber_sigmas = calib::HandEyeParams{}.huber_sigmas;
  int min_views_intrinsics = static_cast<int>(calib::HandEyeParams{}.min_views_for_intrinsics);
  double max_intrinsics_rel_sigma = calib::HandEyeParams{}.max_intrinsics_rel_sigma;
};

/// The robot pose uncertainty of configs/robots/NAME.yaml (or a .yaml path):
/// pose_repeatability_m and pose_repeatability_rad (both optional; absent keys keep the flags' values).
void readRobotRepeatability(const std::string& name_or_path, double& sigma_m, double& sigma_deg) {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(name_or_path).extension() == ".yaml"
                         ? fs::path(name_or_path)
                         : fs::path(configDir()) / "robots" / (name_or_path + ".yaml");
  if (!fs::exists(p)) throwUsageError("--robot", "unknown robot '" + name_or_path + "' (no " + p.string() + ")");
  YAML::Node root;
  try {
    root = YAML::LoadFile(p.string());
  } catch (const YAML::Exception& e) {
    throwDataError(p.string(), "", e.what());
  }
  auto read = [&](const char* key, double& out, double scale) {
    if (!root[key]) return;
    double v = 0;
    try {
      v = root[key].as<double>();
    } catch (const YAML::Exception&) {
      throwDataError(p.string(), key, "expected a number");
    }
    if (!(v >= 0)) throwDataError(p.string(), key, "must be >= 0");
    out = v * scale;
  };
  read("pose_repeatability_m", sigma_m, 1.0);
  read("pose_repeatability_rad", sigma_deg, 180.0 / M_PI);
}

void registerHandEye(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<HandEyeOptions>();
  auto* cmd =
      app.add_subcommand("handeye", "Hand-eye calibration: camera in flange (eye-in-hand) or in base (eye-to-hand)");
  cmd->add_option(
         "--data", o->data,
         "Folder with cal_data.yaml (data: [{image, pose}]) or images each with a same-stem pose file "
         "(YAML or text: 4x4, x y z qx qy qz qw, or x y z rx ry rz axis-angle [m, rad]); poses are flange in base")
      ->required();
  cmd->add_option("--target", o->target,
                  "Target: chessboard|circles|acircles|mcircles:COLSxROWS:SPACING_M, or "
                  "charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICT]")
      ->required();
  cmd->add_option("--intrinsics", o->intrinsics,
                  "Camera YAML: fx fy cx cy [px], optional width height, distortion [k1 k2 p1 p2 k3] "
                  "(top level or under intrinsics:)")
      ->required();
  cmd->add_option("--out", o->out, "YAML transform file to write (T_E_C, or T_B_C for eye-to-hand)")->required();
  cmd->add_option("--residuals", o->residuals, "JSON residuals file (default: stdout)");
  cmd->add_option("--method", o->method, "Closed-form start: tsai|park|horaud|andreff|daniilidis")
      ->capture_default_str();
  cmd->add_option("--mode", o->mode, "eye-in-hand (camera on flange) | eye-to-hand (camera fixed)")
      ->capture_default_str();
  cmd->add_flag("--no-refine", o->no_refine, "Skip the joint Ceres refinement on reprojection error");
  cmd->add_flag("--refine-intrinsics", o->refine_intrinsics, "Also refine fx fy cx cy");
  cmd->add_option("--max-iterations", o->max_iterations, "Ceres iterations")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--min-images", o->min_images, "Fewest usable views (>= 3)")
      ->capture_default_str()
      ->check(CLI::Range(3, 100000));
  cmd->add_option("--min-rotation-axis-spread", o->min_axis_spread,
                  "Reject robot motions whose relative rotations share one axis: sqrt(l2/l1) of the rotation vectors' "
                  "scatter below this (0..1; 0.02 = axes within 1.1 deg)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--robot", o->robot,
                  "Robot NAME (configs/robots/NAME.yaml) or YAML file whose pose_repeatability_m / "
                  "pose_repeatability_rad set the robot pose sigmas (explicit sigma flags win)");
  cmd->add_option("--robot-position-sigma-m", o->robot_position_sigma_m,
                  "Robot flange position uncertainty, 1 sigma [m] (0 = exact poses; the Panda's repeatability 1e-4)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--robot-rotation-sigma-deg", o->robot_rotation_sigma_deg,
                  "Robot flange rotation uncertainty, 1 sigma [deg] (0 = exact poses)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--pixel-sigma-px", o->pixel_sigma_px,
                  "Image point noise, 1 sigma per coordinate [px] (0 = estimated from the PnP residuals)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--huber-sigmas", o->huber_sigmas,
                  "Huber loss threshold on the reprojection residual [pixel sigmas] (0 = least squares)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--choose", o->choose,
                  "Which solution to write: auto (lowest leave-one-view-out reprojection RMS; a refinement must "
                  "beat the closed form) | closed-form | refined")
      ->capture_default_str();
  cmd->add_option("--min-views-intrinsics", o->min_views_intrinsics,
                  "--refine-intrinsics is refused with fewer usable views")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-intrinsics-rel-sigma", o->max_intrinsics_rel_sigma,
                  "--refine-intrinsics is refused when fx or fy is determined worse than this relative 1-sigma [1]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([o, &g, cmd] {
    setAction([o, &g, cmd] {
      // --config handeye.* supplies what the command line left out (configs/calib/handeye.yaml).
      auto fromConfig = [&](const char* flag, const char* key, auto& value) {
        if (cmd->count(flag) > 0) return;
        if (auto v = configValue(g, std::string("handeye.") + key)) {
          try {
            value = v->as<std::decay_t<decltype(value)>>();
          } catch (const YAML::Exception&) {
            throwUsageError(std::string("--config handeye.") + key, "bad value");
          }
        }
      };
      fromConfig("--method", "method", o->method);
      fromConfig("--mode", "mode", o->mode);
      fromConfig("--refine-intrinsics", "refine_intrinsics", o->refine_intrinsics);
      fromConfig("--max-iterations", "max_iterations", o->max_iterations);
      fromConfig("--min-images", "min_images", o->min_images);
      fromConfig("--min-rotation-axis-spread", "min_rotation_axis_spread", o->min_axis_spread);
      fromConfig("--robot", "robot", o->robot);
      fromConfig("--choose", "choose", o->choose);
      fromConfig("--pixel-sigma-px", "pixel_sigma_px", o->pixel_sigma_px);
      fromConfig("--huber-sigmas", "huber_sigmas", o->huber_sigmas);
      fromConfig("--min-views-intrinsics", "min_views_intrinsics", o->min_views_intrinsics);
      fromConfig("--max-intrinsics-rel-sigma", "max_intrinsics_rel_sigma", o->max_intrinsics_rel_sigma);
      // Robot sigmas: explicit flag > robot config > handeye config key > default.
      fromConfig("--robot-position-sigma-m", "robot_position_sigma_m", o->robot_position_sigma_m);
      fromConfig("--robot-rotation-sigma-deg", "robot_rotation_sigma_deg", o->robot_rotation_sigma_deg);
      if (!o->robot.empty()) {
        double m = o->robot_position_sigma_m, deg = o->robot_rotation_sigma_deg;
        readRobotRepeatability(o->robot, m, deg);
        if (cmd->count("--robot-position-sigma-m") == 0) o->robot_position_sigma_m = m;
        if (cmd->count("--robot-rotation-sigma-deg") == 0) o->robot_rotation_sigma_deg = deg;
      }
      if (cmd->count("--no-refine") == 0)
        if (auto v = configValue(g, "handeye.refine")) o->no_refine = !v->as<bool>(false);
      if (o->max_iterations < 1) throwUsageError("handeye.max_iterations", "must be >= 1");
      if (o->min_images < 3) throwUsageError("handeye.min_images", "must be >= 3");
      const FieldFlags flags = {{"HandEyeParams::method", "--method"},
                                {"HandEyeParams::mode", "--mode"},
                                {"HandEyeParams::choice", "--choose"},
                                {"target", "--target"}};
      calib::HandEyeParams p;
      withFlagNames(flags, [&] {
        p.method = calib::parseHandEyeMethod(o->method);
        p.mode = calib::parseHandEyeMode(o->mode);
        p.choice = calib::parseHandEyeChoice(o->choose);
      });
      p.robot_position_sigma_m = o->robot_position_sigma_m;
      p.robot_rotation_sigma_rad = o->robot_rotation_sigma_deg * M_PI / 180.0;
      p.pixel_sigma_px = o->pixel_sigma_px;
      p.huber_sigmas = o->huber_sigmas;
      p.min_views_for_intrinsics = static_cast<size_t>(o->min_views_intrinsics);
      p.max_intrinsics_rel_sigma = o->max_intrinsics_rel_sigma;
      p.min_rotation_axis_spread = o->min_axis_spread;
      p.refine = !o->no_refine;
      p.refine_intrinsics = o->refine_intrinsics;
      p.max_iterations = o->max_iterations;
      p.min_images = static_cast<size_t>(o->min_images);
      const auto target = calib::parseTargetSpec(o->target, "--target");
      const auto camera = calib::readCameraIntrinsics(o->intrinsics);
      calib::HandEyeRunResult run;
      {
        auto timing = g.timer.scope("handeye");
        run = withFlagNames(flags, [&] { return calib::calibrateHandEyeFromDirectory(o->data, target, camera, p); });
      }
      nlohmann::json j = calib::toJson(run.result);
      j["data"] = o->data;
      j["target"] = target.text;
      j["rejected_images"] = run.rejected;
      OutputSet outputs;  // the transform and the residuals appear together or not at all
      writeFileAtomically(o->out, calib::handEyeYaml(run.result));
      commitWithSummary(outputs, j, o->residuals, g);
    });
  });
}

}  // namespace
}  // namespace probgrasp::cli

PROBGRASP_REGISTER_COMMAND(handeye, probgrasp::cli::registerHandEye);
