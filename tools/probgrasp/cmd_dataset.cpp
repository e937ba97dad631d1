// `probgrasp dataset info|convert|objects|synth` (CLI.md): parse flags, call one lib/io (or
// lib/synth) function, print its JSON.
#include <filesystem>

#include "cli_common.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/io/directory_format.hpp"
#if PROBGRASP_HAS_SYNTH
#include "probgrasp/synth/synth.hpp"
#include "probgrasp/synth/ycb_model.hpp"
#endif

namespace probgrasp::cli {
namespace {

constexpr const char* kSpecHelp =
    "Dataset spec KIND:PATH[?key=value&...]: robi:ROOT/OBJECT/Scene_N?sensor=Ensenso|RealSense&gt=1, "
    "dir:PATH (plain, 3DMatch/7-Scenes or TUM RGB-D folder; a bare existing folder works too), "
    "synth:NAME?seed=N, bag:FILE.bag?poses=FILE.csv (see datasets/README.md)";

struct InfoParams {
  std::string spec;
  std::string out;
};
struct ConvertParams {
  std::string spec;
  std::string out;
  bool overwrite = false;
};
struct ObjectsParams {
  std::string ycb_root;
  std::string out;
};
struct SynthParams {
  std::string name;
  std::string out;
  bool overwrite = false;
};

void registerDatasetCommands(CLI::App& app, GlobalOptions& g) {
  auto* dataset = app.add_subcommand("dataset", "Describe, convert and generate datasets");
  dataset->require_subcommand(1);

  auto info = std::make_shared<InfoParams>();
  auto* info_cmd = dataset->add_subcommand("info",
                                           "Describe a dataset as JSON (frames, size, intrinsics, depth unit, "
                                           "camera pose bounds [m], objects with pose and world bbox [m])");
  info_cmd->add_option("spec", info->spec, kSpecHelp)->required();
  info_cmd->add_option("--out", info->out, "Write the JSON here (atomically) instead of stdout");
  info_cmd->callback([info, &g] {
    setAction([info, &g] {
      const io::DatasetSpec spec = io::parseDatasetSpec(info->spec);
      nlohmann::json result;
      {
        auto scope = g.timer.scope("dataset_info");
        result = describeSequence(*io::openDataset(spec));
      }
      result["parameters"] = {{"spec", spec.canonical()}};
      emitResult(result, info->out, g);
    });
  });

  auto convert = std::make_shared<ConvertParams>();
  auto* convert_cmd = dataset->add_subcommand(
      "convert",
      "Rewrite any dataset in the plain directory format (dataset.json + depth/NNNNNN.png); the folder "
      "appears only when complete");
  convert_cmd->add_option("spec", convert->spec, kSpecHelp)->required();
  convert_cmd->add_option("--out", convert->out, "Output folder (must not exist or be empty unless --overwrite)")
      ->required();
  convert_cmd->add_flag("--overwrite", convert->overwrite, "Replace an existing output folder (default: refuse)");
  convert_cmd->callback([convert, &g] {
    setAction([convert, &g] {
      const io::DatasetSpec spec = io::parseDatasetSpec(convert->spec);
      auto seq = io::openDataset(spec);
      {
        auto scope = g.timer.scope("dataset_convert");
        io::writeDirectoryDataset(*seq, convert->out, convert->overwrite);
      }
      nlohmann::json result = {{"out", convert->out},
                               {"frames", seq->size()},
                               {"objects", seq->scene().objects.size()},
                               {"parameters", {{"spec", spec.canonical()}, {"overwrite", convert->overwrite}}}};
      emitResult(result, "", g);
    });
  });

  auto objects = std::make_shared<ObjectsParams>();
  auto* objects_cmd = dataset->add_subcommand(
      "objects",
      "List the YCB objects synth:tabletop?object=NAME can use, as JSON: name, whether a visual mesh "
      "is present (else the collision mesh is used), mass [kg] from model.urdf");
  objects_cmd->add_option("--ycb-root", objects->ycb_root,
                          "YCB folder (default: $PROBGRASP_YCB_DIR, else the repository's datasets/ycb, else the "
                          "installed share/probgrasp/datasets/ycb)");
  objects_cmd->add_option("--out", objects->out, "Write the JSON here (atomically) instead of stdout");
  objects_cmd->callback([objects, &g] {
    setAction([objects, &g] {
#if PROBGRASP_HAS_SYNTH
      const std::filesystem::path root = synth::findYcbRoot(objects->ycb_root);
      nlohmann::json list = nlohmann::json::array();
      for (const auto& o : synth::listYcbObjects(root))
        list.push_back({{"name", o.name},
                        {"visual_mesh", o.visual_mesh},
                        {"mesh", o.mesh_path.filename().string()},
                        {"mass_kg", o.mass_kg}});
      nlohmann::json result = {{"ycb_root", root.string()},
                               {"count", list.size()},
                               {"mesh_unit", "m"},
                               {"objects", list},
                               {"parameters", {{"ycb_root", objects->ycb_root}}}};
      emitResult(result, objects->out, g);
#else
      (void)g;
      throw DataError("dataset objects: this build has no lib/synth");
#endif
    });
  });

  auto synth_p = std::make_shared<SynthParams>();
  auto* synth_cmd = dataset->add_subcommand(
      "synth",
      "Write a synthetic dataset in ROBI layout (NAME like bin?fill=low&material=glossy; --seed is used "
      "when NAME has no seed)");
  synth_cmd->add_option("name", synth_p->name, "Synthetic dataset name with optional ?key=value parameters")
      ->required();
  synth_cmd->add_option("--out", synth_p->out, "Output folder (written atomically)")->required();
  synth_cmd->add_flag("--overwrite", synth_p->overwrite, "Replace an existing output folder (default: refuse)");
  synth_cmd->callback([synth_p, &g] {
    setAction([synth_p, &g] {
#if PROBGRASP_HAS_SYNTH
      std::string text = synth_p->name;
      if (text.rfind("synth:", 0) != 0) text = "synth:" + text;
      io::DatasetSpec spec = io::parseDatasetSpec(text);
      if (!spec.has("seed")) spec.params["seed"] = std::to_string(g.seed);
      nlohmann::json result;
      {
        auto scope = g.timer.scope("dataset_synth");
        result = synth::writeSynthDataset(spec, synth_p->out, synth_p->overwrite);
      }
      result["out"] = synth_p->out;
      if (!result.contains("parameters")) result["parameters"] = {{"spec", spec.canonical()}};
      emitResult(result, "", g);
#else
      (void)g;
      throw DataError("dataset synth: this build has no lib/synth");
#endif
    });
  });
}

}  // namespace
}  // namespace probgrasp::cli

PROBGRASP_REGISTER_COMMAND(dataset, probgrasp::cli::registerDatasetCommands);
