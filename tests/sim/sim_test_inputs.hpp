#pragma once
// Loop inputs for the tests: Table 9 fusion (configs/fusion/simulation.yaml),
// the D435 model, 320x240, the default force-closure table.
#include <memory>

#include "probgrasp/core/look_at.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/sim/loop.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"
#include "sim_test_scenes.hpp"
#include "simulation_fusion.hpp"

namespace probgrasp::sim::test {

struct LoopFixture {
  grasp::GripperModel gripper = pandaHand();
  stats::FcLut lut = grasp::loadOrBuildFcLut("");
  std::unique_ptr<sensor::NoiseModel> noise = sensor::makeNoiseModel("d435");
  TrialInputs in;
  LoopFixture() {
    in.fusion = test_support::simulationFusionParams();
    in.noise_model = noise.get();
    in.noise = synth::TabletopParams::defaultNoise();
    in.grasp.gripper = &gripper;
    in.grasp.lut = &lut;
    in.grasp.params.max_grasps = 3;
    in.grasp.params.pairs.max_width_m = gripper.max_opening_m;
    in.grasp.params.pairs.friction_angle_rad = lut.params().friction_angle_deg * M_PI / 180.0;
    in.grasp.params.cluster.contact_length_m = gripper.finger_contact_length_m;
    in.grasp.params.cluster.pad_width_m = gripper.finger_pad_width_m;
  }
};

/// The camera of `s` at polar angle theta, azimuth phi, distance r around the target's centre.
inline void placeStartCamera(SimScene& s, double theta_deg, double phi_deg, double r) {
  const Eigen::Vector3d c = s.targetObject().worldBounds().center();
  const double t = theta_deg * M_PI / 180, p = phi_deg * M_PI / 180;
  s.T_W_camera_start =
      lookAt(c + r * Eigen::Vector3d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)), c);
}

}  // namespace probgrasp::sim::test
