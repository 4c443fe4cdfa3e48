#include "afford/common/geometry.hpp"

#include <cmath>

#include "afford/common/error.hpp"

namespace afford::geometry {
namespace {

// Below this angle the closed forms lose precision; Taylor series are used instead.
constexpr double kSmallAngle = 1e-5;

Eigen::Matrix3d so3_jacobian_sided(const Eigen::Vector3d& omega) {
  // Left Jacobian (Barfoot, State Estimation for Robotics, eq. 7.77a).
  const double theta = omega.norm();
  const Eigen::Matrix3d w = hat(omega);
  if (theta < kSmallAngle) {
    return Eigen::Matrix3d::Identity() + 0.5 * w + (1.0 / 6.0) * w * w;
  }
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + ((1.0 - std::cos(theta)) / t2) * w +
         ((theta - std::sin(theta)) / (t2 * theta)) * w * w;
}

Eigen::Matrix3d so3_jacobian_inverse_sided(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d w = hat(omega);
  if (theta < kSmallAngle) {
    return Eigen::Matrix3d::Identity() - 0.5 * w + (1.0 / 12.0) * w * w;
  }
  const double coefficient =
      1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() - 0.5 * w + coefficient * w * w;
}

// Barfoot's Q(phi, rho) (eq. 7.86): the off-diagonal block of the SE(3) left Jacobian.
Eigen::Matrix3d se3_q_block(const Eigen::Vector3d& phi, const Eigen::Vector3d& rho) {
  const double theta = phi.norm();
  const Eigen::Matrix3d p = hat(phi);
  const Eigen::Matrix3d r = hat(rho);
  double c1, c2, c3;
  if (theta < 1e-3) {
    // Series of the three coefficients below; errors O(theta^4), far under 1e-12 here.
    const double t2 = theta * theta;
    c1 = 1.0 / 6.0 - t2 / 120.0;
    c2 = 1.0 / 24.0 - t2 / 720.0;
    c3 = 1.0 / 120.0 - t2 / 2520.0;
  } else {
    const double t2 = theta * theta, t3 = t2 * theta, t4 = t3 * theta, t5 = t4 * theta;
    const double s = std::sin(theta), c = std::cos(theta);
    c1 = (theta - s) / t3;
    c2 = (t2 + 2.0 * c - 2.0) / (2.0 * t4);
    c3 = (2.0 * theta - 3.0 * s + theta * c) / (2.0 * t5);
  }
  const Eigen::Matrix3d prp = p * r * p;
  return 0.5 * r + c1 * (p * r + r * p + prp) + c2 * (p * p * r + r * p * p - 3.0 * prp) +
         c3 * (prp * p + p * prp);
}

}  // namespace

Eigen::Matrix3d hat(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

Eigen::Quaterniond so3_exp(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const double half = 0.5 * theta;
  // sin(theta/2)/theta, with its series near zero.
  const double k = theta < kSmallAngle ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  Eigen::Quaterniond q(std::cos(half), k * omega.x(), k * omega.y(), k * omega.z());
  return q.normalized();
}

Eigen::Vector3d so3_log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation: angle in [0, pi]
  const double sin_half = q.vec().norm();
  if (sin_half < kSmallAngle) {
    // theta / sin(theta/2) = 2 atan2(s, w) / s ~ 2 (1/w - s^2 / (3 w^3)) for small s.
    const double w = q.w();
    return 2.0 * (1.0 / w - sin_half * sin_half / (3.0 * w * w * w)) * q.vec();
  }
  const double theta = 2.0 * std::atan2(sin_half, q.w());
  return (theta / sin_half) * q.vec();
}

Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& omega) { return so3_jacobian_sided(omega); }
Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& omega) { return so3_jacobian_sided(-omega); }
Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& omega) {
  return so3_jacobian_inverse_sided(omega);
}
Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& omega) {
  return so3_jacobian_inverse_sided(-omega);
}

Eigen::Isometry3d Pose3::isometry() const {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = rotation_.toRotationMatrix();
  iso.translation() = translation_;
  return iso;
}

Pose3 Pose3::inverse() const {
  const Eigen::Quaterniond r_inv = rotation_.conjugate();
  return Pose3(r_inv, -(r_inv * translation_));
}

Pose3 Pose3::operator*(const Pose3& other) const {
  return Pose3(rotation_ * other.rotation_, rotation_ * other.translation_ + translation_);
}

Eigen::Vector3d Pose3::operator*(const Eigen::Vector3d& point) const {
  return rotation_ * point + translation_;
}

bool Pose3::is_valid(double tolerance) const {
  return rotation_.coeffs().allFinite() && translation_.allFinite() &&
         std::abs(rotation_.norm() - 1.0) <= tolerance;
}

bool Pose3::is_approx(const Pose3& other, double tolerance) const {
  return (translation_ - other.translation_).norm() <= tolerance &&
         so3_log(rotation_.conjugate() * other.rotation_).norm() <= tolerance;
}

Pose3 se3_exp(const Vector6d& xi) {
  const Eigen::Vector3d omega = xi.head<3>();
  const Eigen::Vector3d v = xi.tail<3>();
  return Pose3(so3_exp(omega), so3_left_jacobian(omega) * v);
}

Vector6d se3_log(const Pose3& pose) {
  const Eigen::Vector3d omega = so3_log(pose.rotation());
  Vector6d xi;
  xi.head<3>() = omega;
  xi.tail<3>() = so3_left_jacobian_inverse(omega) * pose.translation();
  return xi;
}

Pose3 plus(const Pose3& pose, const Vector6d& xi) { return pose * se3_exp(xi); }

Vector6d minus(const Pose3& y, const Pose3& x) { return se3_log(x.inverse() * y); }

Pose3 plus_r3so3(const Pose3& pose, const Vector6d& xi) {
  return Pose3(pose.rotation() * so3_exp(xi.head<3>()), pose.translation() + xi.tail<3>());
}

Vector6d minus_r3so3(const Pose3& y, const Pose3& x) {
  Vector6d xi;
  xi.head<3>() = so3_log(x.rotation().conjugate() * y.rotation());
  xi.tail<3>() = y.translation() - x.translation();
  return xi;
}

Pose3 pose_from_vector(const std::vector<double>& c, const std::string& what) {
  require_input(c.size() == 7,
                what + " must have 7 values (x y z qx qy qz qw), got " + std::to_string(c.size()));
  const Eigen::Quaterniond q(c[6], c[3], c[4], c[5]);
  require_input(std::isfinite(q.norm()) && std::abs(q.norm() - 1.0) < 1e-3,
                what + ": the quaternion must have unit norm, has " + std::to_string(q.norm()));
  const Eigen::Vector3d t(c[0], c[1], c[2]);
  require_input(t.allFinite(), what + ": the position must be finite");
  return Pose3(q, t);
}

Matrix6d adjoint(const Pose3& pose) {
  const Eigen::Matrix3d r = pose.rotation_matrix();
  Matrix6d ad = Matrix6d::Zero();
  ad.topLeftCorner<3, 3>() = r;
  ad.bottomLeftCorner<3, 3>() = hat(pose.translation()) * r;
  ad.bottomRightCorner<3, 3>() = r;
  return ad;
}

Matrix6d se3_left_jacobian(const Vector6d& xi) {
  const Eigen::Vector3d omega = xi.head<3>();
  const Eigen::Matrix3d j = so3_left_jacobian(omega);
  Matrix6d jac = Matrix6d::Zero();
  jac.topLeftCorner<3, 3>() = j;
  jac.bottomRightCorner<3, 3>() = j;
  jac.bottomLeftCorner<3, 3>() = se3_q_block(omega, xi.tail<3>());
  return jac;
}

Matrix6d se3_right_jacobian(const Vector6d& xi) { return se3_left_jacobian(-xi); }

Matrix6d se3_left_jacobian_inverse(const Vector6d& xi) {
  const Eigen::Vector3d omega = xi.head<3>();
  const Eigen::Matrix3d j_inv = so3_left_jacobian_inverse(omega);
  Matrix6d jac = Matrix6d::Zero();
  jac.topLeftCorner<3, 3>() = j_inv;
  jac.bottomRightCorner<3, 3>() = j_inv;
  jac.bottomLeftCorner<3, 3>() = -j_inv * se3_q_block(omega, xi.tail<3>()) * j_inv;
  return jac;
}

Matrix6d se3_right_jacobian_inverse(const Vector6d& xi) { return se3_left_jacobian_inverse(-xi); }

Matrix6d covariance_to_ros(const Matrix6d& c) {
  Matrix6d out;
  out.topLeftCorner<3, 3>() = c.bottomRightCorner<3, 3>();
  out.topRightCorner<3, 3>() = c.bottomLeftCorner<3, 3>();
  out.bottomLeftCorner<3, 3>() = c.topRightCorner<3, 3>();
  out.bottomRightCorner<3, 3>() = c.topLeftCorner<3, 3>();
  return out;
}

// The swap is its own inverse.
Matrix6d covariance_from_ros(const Matrix6d& c) { return covariance_to_ros(c); }

Eigen::Matrix3d rotation_from_z_and_x_hint(const Eigen::Vector3d& z_in, const Eigen::Vector3d& x_hint) {
  AFFORD_DEMAND(z_in.norm() > 1e-12);
  const Eigen::Vector3d z = z_in.normalized();
  Eigen::Vector3d x = x_hint - x_hint.dot(z) * z;
  if (x.norm() < 1e-9) {
    // Hint parallel to z: take any perpendicular axis.
    x = z.unitOrthogonal();
  }
  x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

Pose3 look_at(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_WTarget, const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = p_WTarget - p_WC;
  if (forward.norm() < 1e-9) {
    throw InvalidInput("look_at: camera position equals target position");
  }
  // Optical frame: z forward, y down, so x = y cross z points right of the view.
  const Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) {
    throw InvalidInput("look_at: viewing direction is parallel to the up-vector");
  }
  x.normalize();
  // x = z cross up points right; y = z cross x points down (towards -up).
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Pose3(r, p_WC);
}

}  // namespace afford::geometry
