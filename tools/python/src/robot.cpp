// Robot: the kinematic models of lib/robot (FK eq 73, Jacobian eq 78, manipulability eq 84,
// IK, self-collision distance) and the joint-space collision map's k-NN query (4.5.1).
#include <optional>

#include <pybind11/stl.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "py_common.hpp"

namespace probgrasp::python {
namespace {

struct PyRobot {
  std::shared_ptr<const robot::RobotModel> model;
  Eigen::VectorXd q(const py::object& o, const std::string& field) const {
    if (o.is_none()) return model->ready;
    const Eigen::VectorXd q = numpyToVector(o, field, model->dof());
    model->checkConfiguration(q, field);
    return q;
  }
};

struct PyCollisionMap {
  std::shared_ptr<const robot::CollisionMap> map;
};

}  // namespace

void bindRobot(py::module_& m) {
  py::class_<PyRobot>(m, "Robot", "An arm model (configs/robots: panda | jaco7 | jaco6, or a model YAML)")
      .def(py::init([](const std::string& name) {
             return PyRobot{std::make_shared<const robot::RobotModel>(robot::loadRobot(name, cli::configDir()))};
           }),
           py::arg("name") = "panda")
      .def_property_readonly("name", [](const PyRobot& r) { return r.model->name; })
      .def_property_readonly("dof", [](const PyRobot& r) { return r.model->dof(); })
      .def_property_readonly(
          "ready", [](const PyRobot& r) { return vectorToNumpy(r.model->ready); }, "[rad]")
      .def_property_readonly(
          "lower", [](const PyRobot& r) { return vectorToNumpy(r.model->lower()); }, "Joint limits [rad]")
      .def_property_readonly(
          "upper", [](const PyRobot& r) { return vectorToNumpy(r.model->upper()); }, "Joint limits [rad]")
      .def_property_readonly(
          "frames",
          [](const PyRobot& r) {
            std::vector<std::string> names;
            for (const auto& f : r.model->frames) names.push_back(f.name);
            return names;
          },
          "Named frames besides flange and link<i>")
      .def(
          "fk",
          [](const PyRobot& r, const py::object& q, const std::string& frame) {
            return matrixToNumpy(robot::framePose(*r.model, r.q(q, "q"), r.model->frameId(frame, "frame")).matrix());
          },
          py::arg("q") = py::none(), py::arg("frame") = "flange",
          "Pose of the frame in the base, 4x4 [m] (eq 73), as `robot fk` (q default: the ready pose) [rad]")
      .def(
          "jacobian",
          [](const PyRobot& r, const py::object& q, const std::string& frame) {
            return matrixToNumpy(robot::jacobian(*r.model, r.q(q, "q"), r.model->frameId(frame, "frame")));
          },
          py::arg("q") = py::none(), py::arg("frame") = "flange",
          "Geometric Jacobian (6, dof): linear then angular velocity in the base (eq 78)")
      .def(
          "manipulability",
          [](const PyRobot& r, const py::object& q, const std::string& frame) {
            return robot::manipulability(robot::jacobian(*r.model, r.q(q, "q"), r.model->frameId(frame, "frame")));
          },
          py::arg("q") = py::none(), py::arg("frame") = "flange", "sqrt(det(J J^T)) (eq 84)")
      .def(
          "joint_limit_distance",
          [](const PyRobot& r, const py::object& q) { return robot::jointLimitDistance(*r.model, r.q(q, "q")); },
          py::arg("q") = py::none(), "Smallest distance to a joint limit [rad] (negative outside)")
      .def(
          "self_collision_distance",
          [](const PyRobot& r, const py::object& q) {
            return robot::SelfCollisionChecker(*r.model)
                .check(robot::forwardKinematics(*r.model, r.q(q, "q")))
                .min_distance_m;
          },
          py::arg("q") = py::none(), "Smallest capsule-pair distance [m] (negative: penetration)")
      .def(
          "ik",
          [](const PyRobot& r, const py::object& T, const py::object& seed_q, const std::string& frame,
             const std::string& mode, double time_budget_s, bool cpu_time_budget, std::uint64_t seed) {
            // Validated as a rigid transform, then used as given (as `robot ik` uses its FK pose).
            const Eigen::Matrix4d M = numpyToMatrix(T, 4, 4, "T");
            (void)makeRigidTransform(M, "T", "");
            const Eigen::Isometry3d target(M);
            robot::IkParams p;
            p.mode = robot::parseIkMode(mode);
            if (!(time_budget_s > 0)) throwUsageError("time_budget_s", "must be > 0 s");
            p.time_budget_s = time_budget_s;
            p.cpu_time_budget = cpu_time_budget;
            p.frame_id = r.model->frameId(frame, "frame");
            p.seed = seed;
            const Eigen::VectorXd q0 = r.q(seed_q, "seed_q");
            robot::IkResult res;
            {
              py::gil_scoped_release release;
              res = robot::solveIk(*r.model, target, q0, p);
            }
            py::dict d;
            d["ok"] = res.ok;
            d["q"] = res.ok ? py::object(vectorToNumpy(res.q)) : py::object(py::none());
            d["position_error_m"] = res.position_error_m;
            d["rotation_error_rad"] = res.rotation_error_rad;
            d["attempts"] = res.attempts;
            d["solver"] = res.solver;
            d["elapsed_s"] = res.elapsed_s;
            return d;
          },
          py::arg("T"), py::kw_only(), py::arg("seed_q") = py::none(), py::arg("frame") = "flange",
          py::arg("mode") = "speed", py::arg("time_budget_s") = 0.005, py::arg("cpu_time_budget") = false,
          py::arg("seed") = 1,
          "IK for the frame pose T (4x4 in the base [m]) as `robot ik`: dict ok, q [rad] (None when not solved), "
          "position_error_m, rotation_error_rad, attempts, solver, elapsed_s");

  py::class_<PyCollisionMap>(m, "CollisionMap", "The joint-space collision map (robot collision-map build)")
      .def_property_readonly(
          "size", [](const PyCollisionMap& c) { return c.map->size(); }, "Surface cells")
      .def("__len__", [](const PyCollisionMap& c) { return c.map->size(); })
      .def(
          "configuration",
          [](const PyCollisionMap& c, size_t i) {
            if (i >= c.map->size()) throw py::index_error("cell " + std::to_string(i) + " outside the map");
            return vectorToNumpy(c.map->configuration(i));
          },
          py::arg("i"), "Surface cell i as 6 joint values [rad]")
      .def(
          "knn",
          [](const PyCollisionMap& c, const py::object& q, size_t k) {
            const Eigen::VectorXd qv = numpyToVector(q, "q");
            if (qv.size() < robot::kMapDims) throwUsageError("q", "needs at least 6 joint values [rad]");
            if (k < 1) throwUsageError("k", "must be >= 1");
            std::vector<std::uint32_t> idx;
            std::vector<float> dist;
            {
              py::gil_scoped_release release;
              c.map->knn(qv, k, idx, dist);
            }
            py::array_t<std::uint32_t> I(static_cast<py::ssize_t>(idx.size()));
            py::array_t<float> D(static_cast<py::ssize_t>(dist.size()));
            std::copy(idx.begin(), idx.end(), I.mutable_data());
            std::copy(dist.begin(), dist.end(), D.mutable_data());
            return py::make_tuple(I, D);
          },
          py::arg("q"), py::arg("k") = 500,
          "k nearest invalid cells of q (first 6 joints): (indices uint32, L2 distances [rad] float32), ascending, "
          "as `robot collision-map query`");

  m.def(
      "load_collision_map",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return PyCollisionMap{std::make_shared<const robot::CollisionMap>(robot::loadCollisionMap(path))};
      },
      py::arg("path"), "Reads (memory-maps) a map file written by `robot collision-map build`");
}

}  // namespace probgrasp::python
