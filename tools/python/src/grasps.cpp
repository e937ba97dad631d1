// Grasps: plan_grasps resolves its options through the CLI's grasp_options.hpp and returns
// grasp::toJson's dicts (the keys of `probgrasp grasp`'s JSON, new keys included as the
// library adds them); the force-closure table (fc-lut) build, load and query.
#include <optional>

#include <pybind11/stl.h>

#include "grasp_options.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/stats/fc_lut.hpp"
#include "py_volume.hpp"
#include "volume_inputs.hpp"

namespace probgrasp::python {
namespace {

struct PyFcLut {
  std::shared_ptr<const stats::FcLut> lut;
};

std::string boxText(const py::object& bbox) {
  if (py::isinstance<py::str>(bbox)) return bbox.cast<std::string>();
  const Eigen::VectorXd b = numpyToVector(bbox, "--bbox", 6);
  return joinNumbers(std::vector<double>(b.data(), b.data() + 6));
}

py::object planGrasps(const PyVolume& v, const py::object& bbox, const std::string& evaluator, int top,
                      double p_threshold, const std::string& gripper, std::optional<double> max_width_m, int max_pairs,
                      double angle_step_deg, bool open_to_width, double opening_margin_m,
                      std::optional<double> pose_min_weight, const std::string& robot, const py::object& robot_base,
                      const std::string& collision_map, double map_min_distance_rad, double ik_budget_s,
                      const std::string& fc_lut, std::uint64_t seed, const py::object& support_plane,
                      bool full_result) {
  cli::GraspCliOptions o;
  o.evaluator = evaluator;
  o.top = top;
  o.p_threshold = p_threshold;
  o.gripper = gripper;
  o.max_width_m = max_width_m;
  o.max_pairs = max_pairs;
  o.angle_step_deg = angle_step_deg;
  o.open_to_width = open_to_width;
  o.opening_margin_m = opening_margin_m;
  o.pose_min_weight = pose_min_weight;
  o.robot = robot;
  if (!robot_base.is_none()) {
    const Eigen::VectorXd b = numpyToVector(robot_base, "--robot-base");
    o.robot_base = joinNumbers(std::vector<double>(b.data(), b.data() + b.size()));
  }
  o.collision_map = collision_map;
  o.map_min_distance_rad = map_min_distance_rad;
  o.ik_budget_s = ik_budget_s;
  o.fc_lut = fc_lut;
  // The CLI's range checks of these flags live in CLI11 validators; the same limits here.
  if (top < 1) throwUsageError("--top", "must be >= 1");
  if (max_pairs < 1) throwUsageError("--max-pairs", "must be >= 1");
  if (!(p_threshold >= 0 && p_threshold <= 1)) throwUsageError("--p-threshold", "must be in [0, 1]");
  if (!(angle_step_deg >= 0.1 && angle_step_deg <= 180)) throwUsageError("--angle-step", "must be in [0.1, 180] deg");
  if (!(ik_budget_s > 0)) throwUsageError("--ik-budget", "must be > 0 s");
  const Eigen::AlignedBox3d box = cli::parseTargetBoxIn(boxText(bbox), v.vol());
  // --support-plane: "auto" | "none" | "A,B,C,D", or the four coefficients as numbers.
  std::string plane_mode;
  if (py::isinstance<py::str>(support_plane)) {
    plane_mode = support_plane.cast<std::string>();
  } else {
    const Eigen::VectorXd c = numpyToVector(support_plane, "--support-plane", 4);
    plane_mode = joinNumbers(std::vector<double>(c.data(), c.data() + 4));
  }
  cli::GlobalOptions g;  // as the CLI's --seed
  g.seed = seed;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    cli::GraspSetup setup;
    cli::resolveGraspSetup(o, g, setup);
    const nlohmann::json plane_record =
        cli::resolveSupportPlane(plane_mode, "plan_grasps", v.vol(), v.params, box, setup);
    const grasp::GraspResult r = grasp::planGrasps(v.vol(), v.params, box, setup.gripper, *setup.lut, setup.params,
                                                   setup.reachability(), nullptr);
    j = grasp::toJson(r);
    if (full_result) {
      j["bbox_m"] = {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z()};
      j["gripper"] = setup.gripper.name;
      j["robot"] = setup.robot ? nlohmann::json(setup.robot->name) : nlohmann::json(nullptr);
      nlohmann::json params = cli::graspParametersJson(o, setup);
      params["fusion"] = v.params.toJson();
      params["support_plane"] = plane_record;
      j["parameters"] = params;
    }
  }
  return full_result ? toPython(j) : toPython(j.at("grasps"));
}

}  // namespace

void bindGrasps(py::module_& m) {
  m.def("plan_grasps", &planGrasps, py::arg("volume"), py::arg("bbox"), py::kw_only(),
        py::arg("evaluator") = "probabilistic", py::arg("top") = 10, py::arg("p_threshold") = 0.85,
        py::arg("gripper") = "panda_hand", py::arg("max_width_m") = py::none(), py::arg("max_pairs") = 2000,
        py::arg("angle_step_deg") = 10.0, py::arg("open_to_width") = false, py::arg("opening_margin_m") = 0.01,
        py::arg("pose_min_weight") = py::none(), py::arg("robot") = "", py::arg("robot_base") = py::none(),
        py::arg("collision_map") = "", py::arg("map_min_distance_rad") = 0.0, py::arg("ik_budget_s") = 0.005,
        py::arg("fc_lut") = "", py::arg("seed") = 1, py::arg("support_plane") = "auto", py::arg("full_result") = false,
        "Plans parallel-jaw grasps on the volume for the object in bbox (x0,y0,z0,x1,y1,z1 [m]) as `probgrasp "
        "grasp`, the keywords being its flags (--top, --p-threshold, --robot ...). Returns the list of grasp dicts "
        "(the CLI JSON's `grasps`), or with full_result=True the whole result (grasps, stats, parameters). "
        "support_plane: 'auto' (RANSAC fit, the CLI's default), 'none', or (A, B, C, D) for the plane "
        "A x + B y + C z = D in world (--support-plane).");

  py::class_<PyFcLut>(m, "FcLut", "The force-closure probability table (thesis 5.2, eq 98-106)")
      .def(
          "probability",
          [](const PyFcLut& t, const py::object& angle_rad, const py::object& ratio) -> py::object {
            // Broadcast as NumPy does; a float for two scalars.
            const auto pair = py::module_::import("numpy").attr("broadcast_arrays")(angle_rad, ratio).cast<py::list>();
            const auto A = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(pair[0]);
            const auto R = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(pair[1]);
            if (!A || !R) throwUsageError("angle_rad, ratio", "expected numbers or arrays of numbers");
            if (A.ndim() == 0) return py::float_(t.lut->probability(*A.data(), *R.data()));
            py::array_t<float> out(std::vector<py::ssize_t>(A.shape(), A.shape() + A.ndim()));
            const double* pa = A.data();
            const double* pr = R.data();
            float* po = out.mutable_data();
            const py::ssize_t n = A.size();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) po[i] = t.lut->probability(pa[i], pr[i]);
            }
            return std::move(out);
          },
          py::arg("angle_rad"), py::arg("ratio"),
          "P(force closure) for the expected angle [rad] and ||mu_g||/sigma_m (bilinear; 0 outside the grid), as "
          "`fc-lut --query`; broadcasts over arrays")
      .def_property_readonly(
          "values",
          [](py::object self) {
            const auto& t = self.cast<const PyFcLut&>();
            const auto& p = t.lut->params();
            return py::array_t<float>({py::ssize_t(p.n_angle), py::ssize_t(p.n_ratio)}, t.lut->values().data(), self);
          },
          "The node values (n_angle, n_ratio), a view")
      .def_property_readonly("angles_rad",
                             [](const PyFcLut& t) {
                               Eigen::VectorXd a(t.lut->params().n_angle);
                               for (int i = 0; i < a.size(); ++i) a[i] = t.lut->angleAt(i);
                               return vectorToNumpy(a);
                             })
      .def_property_readonly("ratios",
                             [](const PyFcLut& t) {
                               Eigen::VectorXd r(t.lut->params().n_ratio);
                               for (int j = 0; j < r.size(); ++j) r[j] = t.lut->ratioAt(j);
                               return vectorToNumpy(r);
                             })
      .def_property_readonly("friction_angle_deg", [](const PyFcLut& t) { return t.lut->params().friction_angle_deg; })
      .def_property_readonly("header", [](const PyFcLut& t) { return toPython(t.lut->header()); })
      .def(
          "save",
          [](const PyFcLut& t, const std::string& path) {
            py::gil_scoped_release release;
            t.lut->save(path);
          },
          py::arg("path"));

  m.def(
      "load_fc_lut",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return PyFcLut{std::make_shared<const stats::FcLut>(stats::FcLut::load(path))};
      },
      py::arg("path"), "Reads a table written by `probgrasp fc-lut --out` / FcLut.save");
  m.def(
      "build_fc_lut",
      [](std::uint64_t trials, double friction_deg, int angles, int ratios, std::uint64_t seed) {
        stats::FcLutParams p;
        p.trials = trials;
        p.friction_angle_deg = friction_deg;
        p.n_angle = angles;
        p.n_ratio = ratios;
        p.seed = seed;
        p.validate();
        py::gil_scoped_release release;
        return PyFcLut{std::make_shared<const stats::FcLut>(stats::FcLut::build(p))};
      },
      py::kw_only(), py::arg("trials") = 100000, py::arg("friction_deg") = 25.0, py::arg("angles") = 90,
      py::arg("ratios") = 200, py::arg("seed") = 1,
      "Builds the table as `probgrasp fc-lut` (--trials, --friction-deg, --angles, --ratios, --seed)");
}

}  // namespace probgrasp::python
