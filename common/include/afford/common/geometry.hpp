// SO(3) and SE(3): Exp, Log, plus/minus, adjoint and Jacobians, once for the whole project.
//
// Conventions (written down once, tested in tests/unit/foundation/test_geometry.cpp):
// - Tangent vectors of SE(3) are ordered [rotation; translation]: xi = [omega; v], omega in
//   radians, v in metres. This matches geometry_msgs/PoseWithCovariance's covariance order
//   (x, y, z, rx, ry, rz) only after a block swap: use covariance_from_ros/to_ros for that.
// - plus is the right plus of Sola et al. (2018): X (+) xi = X * Exp(xi), and
//   Y (-) X = Log(X^-1 * Y). Covariances of a pose are expressed in its local (right) tangent.
// - Right Jacobian: Exp(xi + d) ~= Exp(xi) Exp(J_r(xi) d);
//   left Jacobian:  Exp(xi + d) ~= Exp(J_l(xi) d) Exp(xi).
// - Poses follow Drake's monogram: X_AB is the pose of frame B in frame A, p_AQ a position.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace afford::geometry {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Skew-symmetric matrix: hat(a) * b = a x b.
Eigen::Matrix3d hat(const Eigen::Vector3d& a);
// Inverse of hat; reads the skew-symmetric part of m.
Eigen::Vector3d vee(const Eigen::Matrix3d& m);

// ---- SO(3) ----
Eigen::Quaterniond so3_exp(const Eigen::Vector3d& omega);
// Rotation vector with angle in [0, pi]; the quaternion sign does not matter.
Eigen::Vector3d so3_log(const Eigen::Quaterniond& q);
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& omega);
Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& omega);
Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& omega);
Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& omega);

// ---- SE(3) ----
// A rigid transform X_AB: p_AQ = X_AB * p_BQ. The quaternion is kept normalized.
class Pose3 {
 public:
  Pose3() : rotation_(Eigen::Quaterniond::Identity()), translation_(Eigen::Vector3d::Zero()) {}
  Pose3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : rotation_(rotation.normalized()), translation_(translation) {}
  Pose3(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation)
      : rotation_(Eigen::Quaterniond(rotation).normalized()), translation_(translation) {}

  static Pose3 identity() { return Pose3(); }

  const Eigen::Quaterniond& rotation() const { return rotation_; }
  Eigen::Matrix3d rotation_matrix() const { return rotation_.toRotationMatrix(); }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Isometry3d isometry() const;
  Eigen::Matrix4d matrix() const { return isometry().matrix(); }

  Pose3 inverse() const;
  Pose3 operator*(const Pose3& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const;
  // True when every coefficient is finite and the quaternion has unit norm within tolerance.
  bool is_valid(double tolerance = 1e-6) const;
  bool is_approx(const Pose3& other, double tolerance = 1e-9) const;

 private:
  Eigen::Quaterniond rotation_;
  Eigen::Vector3d translation_;
};

Pose3 se3_exp(const Vector6d& xi);
Vector6d se3_log(const Pose3& pose);
// X (+) xi = X * Exp(xi).
Pose3 plus(const Pose3& pose, const Vector6d& xi);
// Y (-) X = Log(X^-1 * Y).
Vector6d minus(const Pose3& y, const Pose3& x);
// Adjoint in [rotation; translation] order: Ad_X xi = Log(X Exp(xi) X^-1).
Matrix6d adjoint(const Pose3& pose);
Matrix6d se3_left_jacobian(const Vector6d& xi);
Matrix6d se3_right_jacobian(const Vector6d& xi);
Matrix6d se3_left_jacobian_inverse(const Vector6d& xi);
Matrix6d se3_right_jacobian_inverse(const Vector6d& xi);

// ---- R^3 x SO(3) ----
// The same pose, seen as a rotation and a world-frame translation that are perturbed apart
// (used by hypothesis fusion, whose positions are gated by world-frame spheres). Tangent order
// [rotation; translation] as above; the rotation part is SO(3)'s right plus, exactly the rotation
// part of plus() for SE(3); the translation is added in the parent frame:
//   X (+) [omega; v] = (R Exp(omega), t + v),  Y (-) X = [Log(R_X^T R_Y); t_Y - t_X].
Pose3 plus_r3so3(const Pose3& pose, const Vector6d& xi);
Vector6d minus_r3so3(const Pose3& y, const Pose3& x);

// A pose from 7 numbers "x y z qx qy qz qw" (a near-unit quaternion is normalized). Throws
// InvalidInput naming `what` for another count, non-finite values or a quaternion far from unit.
Pose3 pose_from_vector(const std::vector<double>& values, const std::string& what);

// Block swap between our [rotation; translation] order and ROS's (x, y, z, rx, ry, rz).
Matrix6d covariance_to_ros(const Matrix6d& covariance_rotation_first);
Matrix6d covariance_from_ros(const Matrix6d& covariance_translation_first);

// A rotation whose z axis is `z` (unit) and whose x axis is as close as possible to `x_hint`.
Eigen::Matrix3d rotation_from_z_and_x_hint(const Eigen::Vector3d& z, const Eigen::Vector3d& x_hint);
// The camera pose X_WC for a camera at p_WC looking at p_WTarget with world-up `up`
// (camera optical frame: z forward, x right, y down).
Pose3 look_at(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_WTarget,
              const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace afford::geometry
