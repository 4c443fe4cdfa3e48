// Conformance of common/geometry (manif-style property tests, seeded): Lie-group identities,
// Jacobians against central finite differences, adjoint, covariance order.
#include <gtest/gtest.h>

#include <random>

#include "afford/common/error.hpp"
#include "afford/common/geometry.hpp"

using namespace afford::geometry;
using Eigen::Vector3d;

namespace {

struct RandomPoses {
  std::mt19937_64 rng{20261214};
  std::normal_distribution<double> normal{0.0, 1.0};
  Vector3d vector3(double scale) { return scale * Vector3d(normal(rng), normal(rng), normal(rng)); }
  // Rotation vectors with angles up to just under pi, translations of a few metres.
  Vector6d tangent() {
    Vector6d xi;
    Vector3d omega = vector3(1.0);
    const double angle = std::uniform_real_distribution<double>(0.0, 3.1)(rng);
    xi.head<3>() = omega.normalized() * angle;
    xi.tail<3>() = vector3(2.0);
    return xi;
  }
  Pose3 pose() { return se3_exp(tangent()); }
};

// Central differences: truncation error O(h^2) ~ 1e-12 and round-off ~ eps/h ~ 1e-10 at h = 1e-6,
// so 1e-6 leaves two orders of margin for the second derivatives of Exp at angles near pi.
constexpr double kStep = 1e-6;
constexpr double kJacobianTolerance = 1e-6;

}  // namespace

TEST(Geometry, HatVeeRoundTripAndCrossProduct) {
  RandomPoses r;
  for (int i = 0; i < 100; ++i) {
    const Vector3d a = r.vector3(1.0), b = r.vector3(1.0);
    EXPECT_TRUE(vee(hat(a)).isApprox(a));
    EXPECT_TRUE((hat(a) * b).isApprox(a.cross(b)));
  }
}

TEST(Geometry, So3ExpLogIdentity) {
  RandomPoses r;
  for (int i = 0; i < 500; ++i) {
    const Vector3d omega = r.tangent().head<3>();
    EXPECT_LT((so3_log(so3_exp(omega)) - omega).norm(), 1e-10) << omega.transpose();
    const Eigen::Quaterniond q = so3_exp(r.tangent().head<3>());
    EXPECT_LT(so3_log(q.conjugate() * so3_exp(so3_log(q))).norm(), 1e-10);
  }
  // Small angles use series; they must agree with the closed form at the switch.
  for (double angle : {0.0, 1e-12, 1e-8, 1e-6, 9.9e-6, 1.1e-5, 1e-3}) {
    const Vector3d omega = angle * Vector3d(0.3, -0.5, 0.8).normalized();
    EXPECT_LT((so3_log(so3_exp(omega)) - omega).norm(), 1e-15 + 1e-10 * angle) << angle;
    const Eigen::AngleAxisd reference(angle, Vector3d(0.3, -0.5, 0.8).normalized());
    EXPECT_TRUE(so3_exp(omega).toRotationMatrix().isApprox(reference.toRotationMatrix(), 1e-14));
  }
}

TEST(Geometry, So3LogPicksShortestRotationForEitherQuaternionSign) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vector3d::UnitY()));
  Eigen::Quaterniond negated = q;
  negated.coeffs() = -negated.coeffs();
  EXPECT_TRUE(so3_log(q).isApprox(so3_log(negated), 1e-12));
  EXPECT_NEAR(so3_log(q).norm(), 0.7, 1e-12);
}

TEST(Geometry, Se3ExpLogIdentity) {
  RandomPoses r;
  for (int i = 0; i < 500; ++i) {
    const Vector6d xi = r.tangent();
    EXPECT_LT((se3_log(se3_exp(xi)) - xi).norm(), 1e-9) << xi.transpose();
    const Pose3 x = r.pose();
    EXPECT_TRUE(se3_exp(se3_log(x)).is_approx(x, 1e-9));
  }
}

TEST(Geometry, PlusMinusAreInverse) {
  RandomPoses r;
  for (int i = 0; i < 300; ++i) {
    const Pose3 x = r.pose(), y = r.pose();
    EXPECT_TRUE(plus(x, minus(y, x)).is_approx(y, 1e-9));
    const Vector6d xi = r.tangent();
    EXPECT_LT((minus(plus(x, xi), x) - xi).norm(), 1e-9);
  }
}

// R^3 x SO(3) (hypothesis fusion's state): the same inverse identities, the rotation part equal
// to SE(3)'s right plus, the translation part added in the parent frame.
TEST(Geometry, R3So3PlusMinusAreInverseAndShareSe3Rotation) {
  RandomPoses r;
  for (int i = 0; i < 300; ++i) {
    const Pose3 x = r.pose(), y = r.pose();
    EXPECT_TRUE(plus_r3so3(x, minus_r3so3(y, x)).is_approx(y, 1e-9));
    const Vector6d xi = r.tangent();
    EXPECT_LT((minus_r3so3(plus_r3so3(x, xi), x) - xi).norm(), 1e-9);
    const Pose3 a = plus_r3so3(x, xi), b = plus(x, xi);
    EXPECT_LT(a.rotation().angularDistance(b.rotation()), 1e-12);
    EXPECT_LT((a.translation() - x.translation() - xi.tail<3>()).norm(), 1e-12);
    EXPECT_LT((minus_r3so3(y, x).head<3>() - minus(y, x).head<3>()).norm(), 1e-9);
  }
}

TEST(Geometry, PoseFromVectorNamesTheFault) {
  const Pose3 p = pose_from_vector({1, 2, 3, 0, 0, std::sin(0.25), std::cos(0.25)}, "camera_pose");
  EXPECT_LT((p.translation() - Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_NEAR(p.rotation().angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Vector3d::UnitZ()))),
              0.0, 1e-12);
  try {
    pose_from_vector({1, 2, 3}, "camera_pose");
    FAIL();
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("camera_pose must have 7 values"), std::string::npos) << e.what();
  }
  EXPECT_THROW(pose_from_vector({0, 0, 0, 0, 0, 0, 2}, "camera_pose"), afford::InvalidInput);
  EXPECT_THROW(pose_from_vector({0, 0, NAN, 0, 0, 0, 1}, "camera_pose"), afford::InvalidInput);
}

TEST(Geometry, ComposeInverseAndActOnPoints) {
  RandomPoses r;
  for (int i = 0; i < 100; ++i) {
    const Pose3 x = r.pose(), y = r.pose();
    const Vector3d p = r.vector3(1.0);
    EXPECT_TRUE((x * x.inverse()).is_approx(Pose3::identity(), 1e-12));
    EXPECT_LT(((x * y) * p - x * (y * p)).norm(), 1e-12);
    EXPECT_TRUE((x * y).matrix().isApprox(x.matrix() * y.matrix(), 1e-12));
  }
}

TEST(Geometry, AdjointMovesTangentsBetweenSides) {
  // X Exp(xi) = Exp(Ad_X xi) X.
  RandomPoses r;
  for (int i = 0; i < 200; ++i) {
    const Pose3 x = r.pose();
    const Vector6d xi = 0.5 * r.tangent();
    EXPECT_TRUE((x * se3_exp(xi)).is_approx(se3_exp(adjoint(x) * xi) * x, 1e-9));
  }
}

namespace {
// Right Jacobian by central differences: column k = Log(Exp(xi)^-1 Exp(xi + h e_k)) / h (and
// the left one with the product the other way round).
template <int N, class Exp, class Log, class Compose>
Eigen::Matrix<double, N, N> numeric_jacobian(const Eigen::Matrix<double, N, 1>& xi, Exp exp, Log log,
                                             Compose compose) {
  Eigen::Matrix<double, N, N> j;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, N, 1> d = Eigen::Matrix<double, N, 1>::Zero();
    d[k] = kStep;
    j.col(k) = (log(compose(exp(xi), exp(xi + d))) - log(compose(exp(xi), exp(xi - d)))) / (2 * kStep);
  }
  return j;
}
}  // namespace

TEST(Geometry, So3JacobiansMatchFiniteDifferences) {
  RandomPoses r;
  auto exp = [](const Vector3d& w) { return so3_exp(w); };
  auto log = [](const Eigen::Quaterniond& q) { return so3_log(q); };
  auto right = [](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.conjugate() * b; };
  auto left = [](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return b * a.conjugate(); };
  for (int i = 0; i < 100; ++i) {
    Vector3d omega = r.tangent().head<3>();
    if (i == 0) omega = Vector3d(1e-7, -2e-7, 3e-7);  // series branch
    const Eigen::Matrix3d jr = numeric_jacobian<3>(omega, exp, log, right);
    const Eigen::Matrix3d jl = numeric_jacobian<3>(omega, exp, log, left);
    EXPECT_LT((so3_right_jacobian(omega) - jr).norm(), kJacobianTolerance) << omega.transpose();
    EXPECT_LT((so3_left_jacobian(omega) - jl).norm(), kJacobianTolerance) << omega.transpose();
    EXPECT_TRUE((so3_right_jacobian_inverse(omega) * so3_right_jacobian(omega)).isIdentity(1e-9));
    EXPECT_TRUE((so3_left_jacobian_inverse(omega) * so3_left_jacobian(omega)).isIdentity(1e-9));
  }
}

TEST(Geometry, Se3JacobiansMatchFiniteDifferences) {
  RandomPoses r;
  auto exp = [](const Vector6d& xi) { return se3_exp(xi); };
  auto log = [](const Pose3& x) { return se3_log(x); };
  auto right = [](const Pose3& a, const Pose3& b) { return a.inverse() * b; };
  auto left = [](const Pose3& a, const Pose3& b) { return b * a.inverse(); };
  for (int i = 0; i < 100; ++i) {
    Vector6d xi = r.tangent();
    if (i == 0) xi.head<3>() = Vector3d(2e-4, -1e-4, 3e-4);  // series branch of the Q block
    const Matrix6d jr = numeric_jacobian<6>(xi, exp, log, right);
    const Matrix6d jl = numeric_jacobian<6>(xi, exp, log, left);
    EXPECT_LT((se3_right_jacobian(xi) - jr).norm(), 10 * kJacobianTolerance) << xi.transpose();
    EXPECT_LT((se3_left_jacobian(xi) - jl).norm(), 10 * kJacobianTolerance) << xi.transpose();
    EXPECT_TRUE((se3_right_jacobian_inverse(xi) * se3_right_jacobian(xi)).isIdentity(1e-8));
    EXPECT_TRUE((se3_left_jacobian_inverse(xi) * se3_left_jacobian(xi)).isIdentity(1e-8));
  }
}

TEST(Geometry, TangentOrderIsRotationThenTranslation) {
  Vector6d xi = Vector6d::Zero();
  xi[3] = 1.5;  // pure translation along x
  const Pose3 x = se3_exp(xi);
  EXPECT_TRUE(x.translation().isApprox(Vector3d(1.5, 0, 0)));
  EXPECT_NEAR(so3_log(x.rotation()).norm(), 0.0, 1e-15);
  xi.setZero();
  xi[2] = 0.5;  // pure rotation about z
  EXPECT_NEAR(se3_exp(xi).translation().norm(), 0.0, 1e-15);
  EXPECT_NEAR(so3_log(se3_exp(xi).rotation()).z(), 0.5, 1e-15);
}

TEST(Geometry, CovarianceBlockSwapToRosOrder) {
  Matrix6d c = Matrix6d::Zero();
  c.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 0.01;     // rotation [rad^2]
  c.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 4.0;  // translation [m^2]
  c(0, 3) = c(3, 0) = 0.1;                                          // rx-x correlation
  const Matrix6d ros = covariance_to_ros(c);
  EXPECT_DOUBLE_EQ(ros(0, 0), 4.0);   // x first in ROS
  EXPECT_DOUBLE_EQ(ros(3, 3), 0.01);  // rotation about x fourth
  EXPECT_DOUBLE_EQ(ros(0, 3), 0.1);
  EXPECT_TRUE(covariance_from_ros(ros).isApprox(c));
}

TEST(Geometry, LookAtGivesOpticalFrame) {
  const Pose3 x = look_at(Vector3d(0, 0, 1), Vector3d(2, 0, 1));
  const Eigen::Matrix3d r = x.rotation_matrix();
  EXPECT_TRUE(r.col(2).isApprox(Vector3d(1, 0, 0)));   // z forward
  EXPECT_TRUE(r.col(1).isApprox(Vector3d(0, 0, -1)));  // y down
  EXPECT_TRUE(r.col(0).isApprox(Vector3d(0, -1, 0)));  // x right (looking along +x, z up)
  EXPECT_THROW(look_at(Vector3d(0, 0, 1), Vector3d(0, 0, 3)), afford::InvalidInput);
}

TEST(Geometry, PoseValidity) {
  EXPECT_TRUE(Pose3::identity().is_valid());
  const Pose3 bad(Eigen::Quaterniond::Identity(), Vector3d(std::nan(""), 0, 0));
  EXPECT_FALSE(bad.is_valid());
}
