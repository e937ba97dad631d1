#pragma once
// The ROBI bin-picking dataset in its real layout (Yang et al. 2021; layout in
// datasets/robi/ROBI_Dataset_Structure.txt):
//   ROOT/OBJECT/Scene_N/{Ensenso,RealSense}/list.txt
//   .../Depth/DEPTH_view_K.png (16-bit, depth_unit mm per count) + DEPTH_view_K.json (cam_pose, camera in world)
//   ROOT/OBJECT/Scene_N/GT_world2obj.json (object poses), GT_Depth_Raw/ (ground-truth depth)
// Specs: robi:ROOT/OBJECT/Scene_N?sensor=Ensenso|RealSense&gt=1&gt_subset=1&pose_unit=auto|mm|m
//        &cam=FILE.yml&models=DIR&model_unit=mm|m&category=NAME   (all optional; datasets/README.md)
// Poses: pose_unit=auto takes millimetres when the largest |translation component| of the
// scene's camera and object poses exceeds 10 (ROBI's are in the hundreds), else metres.
// Camera: ?cam=, else cam/<Sensor>_DEPTH.yml in Scene_N, OBJECT, ROOT and ROOT's parents.
// Models: ?models=DIR, else ROOT/models, ROOT/Models, ROOT/CAD_models, ROOT/OBJECT/models;
// file <OBJECT>.ply|stl|obj in millimetres (objects keep their poses when none is found).
#include <filesystem>
#include <string>
#include <vector>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/scene.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::io {

/// For scenes with a ground-truth recording: the Ensenso view index that GT view `gt_view`
/// corresponds to (ROBI toolkit README): scenes 1-3: GT 0..16 -> 71..87; scenes 6-7:
/// GT 0-2 -> 12-14, 3 -> 16, 4 -> 18, 5 -> 22, 6..23 -> 24..41; scenes 4-5 (GT 0..105) and
/// 8-9 (GT 0..67): same index. Returns -1 for a scene or GT view index the mapping does not
/// cover. (Scenes written by writeRobiScene say "identity" in scene_info.json instead.)
int robiGtViewToSensorView(int scene_number, int gt_view);

std::unique_ptr<Sequence> openRobi(const DatasetSpec& spec);

/// Everything needed to write one scene in ROBI layout (used by `dataset synth`).
struct RobiSceneData {
  std::string object_name = "Synth";  ///< ROOT/OBJECT/...
  int scene_number = 1;               ///< Scene_N
  std::string sensor = "Ensenso";     ///< sensor folder name
  Intrinsics intrinsics;              ///< depth_unit_m is the PNG count unit
  std::vector<DepthFrame> frames;     ///< noisy recording
  std::vector<DepthFrame> gt_frames;  ///< ground-truth ("sprayed") recording, same indices; may be empty
  Scene scene;                        ///< objects (with meshes: written to ROOT/models/NAME.ply in mm)
  std::string category;               ///< written into a scene-level info file
};

/// Writes the scene below `root` (ROOT/OBJECT/Scene_N/...), exactly the layout openRobi
/// reads: depth as round(z / depth_unit_m) counts, poses in millimetres like the real
/// dataset, ROOT/cam/<Sensor>_DEPTH.yml (refuses to change an existing one), meshes as
/// ROOT/models/NAME.ply in millimetres (one file per distinct mesh, named after its first
/// object), GT frames with the same view indices, and Scene_N/scene_info.json (category,
/// per-object model/id/category, fixtures, "gt_view_mapping": "identity"). Files are
/// written one by one (each atomically): callers wanting an all-or-nothing folder write
/// into an AtomicDirectory's staging() (as `dataset synth` does). Throws DataError on
/// I/O failure, inconsistent sizes or duplicate object names.
void writeRobiScene(const RobiSceneData& data, const std::filesystem::path& root);

}  // namespace probgrasp::io
