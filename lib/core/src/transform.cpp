#include "probgrasp/core/transform.hpp"

#include <cmath>

#include <fmt/format.h>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp {

double orthonormalityError(const Eigen::Matrix3d& rotation) {
  return (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

Transform makeRigidTransform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
                             const std::string& source, const std::string& field, double tolerance) {
  if (!rotation.allFinite() || !translation.allFinite())
    throwDataError(source, field, "pose contains NaN or infinite values");
  const double error = orthonormalityError(rotation);
  if (error > tolerance)
    throwDataError(source, field,
                   fmt::format("rotation is not orthonormal (max |R^T R - I| = {:.3g} > {:.1g})", error, tolerance));
  if (rotation.determinant() <= 0) throwDataError(source, field, "rotation has determinant <= 0 (a reflection)");
  // Project onto SO(3): R = U V^T of the SVD is the nearest rotation in Frobenius norm.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Transform t = Transform::Identity();
  t.linear() = svd.matrixU() * svd.matrixV().transpose();
  t.translation() = translation;
  return t;
}

Transform makeRigidTransform(const Eigen::Matrix4d& m, const std::string& source, const std::string& field,
                             double tolerance) {
  if (!m.allFinite()) throwDataError(source, field, "pose contains NaN or infinite values");
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    throwDataError(source, field,
                   fmt::format("last row must be (0 0 0 1), got ({} {} {} {})", last(0), last(1), last(2), last(3)));
  return makeRigidTransform(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>(), source, field, tolerance);
}

Transform transformFromXyzQuat(const Eigen::Vector3d& xyz, const Eigen::Vector4d& q, const std::string& source,
                               const std::string& field) {
  if (!xyz.allFinite() || !q.allFinite()) throwDataError(source, field, "pose contains NaN or infinite values");
  const double norm = q.norm();
  if (norm < 1e-9) throwDataError(source, field, "quaternion has zero length");
  Eigen::Quaterniond quat(q(3) / norm, q(0) / norm, q(1) / norm, q(2) / norm);
  Transform t = Transform::Identity();
  t.linear() = quat.toRotationMatrix();
  t.translation() = xyz;
  return t;
}

nlohmann::json toJson(const Transform& t) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d m = t.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

Transform transformFromJson(const nlohmann::json& j, const std::string& source, const std::string& field,
                            double tolerance) {
  Eigen::Matrix4d m;
  std::vector<double> values;
  if (!j.is_array()) throwDataError(source, field, "must be a 4x4 matrix (array)");
  for (const auto& row : j) {
    if (row.is_array()) {
      if (row.size() != 4) throwDataError(source, field, "each row of the 4x4 matrix needs 4 numbers");
      for (const auto& v : row) {
        if (!v.is_number()) throwDataError(source, field, "matrix entries must be numbers");
        values.push_back(v.get<double>());
      }
    } else if (row.is_number()) {
      values.push_back(row.get<double>());
    } else {
      throwDataError(source, field, "matrix entries must be numbers");
    }
  }
  if (values.size() != 16) throwDataError(source, field, fmt::format("needs 16 numbers, got {}", values.size()));
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = values[static_cast<size_t>(i)];
  return makeRigidTransform(m, source, field, tolerance);
}

double rotationAngle(const Transform& a, const Transform& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

double translationDistance(const Transform& a, const Transform& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace probgrasp
