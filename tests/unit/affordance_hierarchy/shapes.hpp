// Primitives and end-effector poses with closed-form properties, for the hierarchy's tests.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "afford/domain/primitive.hpp"

namespace afford::test {

using domain::Primitive;

// An end-effector pose at t with grasp direction z and x axis x (y = z cross x, Fig. 6).
inline geometry::Pose3 hand(const Eigen::Vector3d& t, const Eigen::Vector3d& z, const Eigen::Vector3d& x) {
  Eigen::Matrix3d R;
  R.col(2) = z.normalized();
  R.col(0) = x.normalized();
  R.col(1) = R.col(2).cross(R.col(0));
  return geometry::Pose3(R, t);
}

// A rectangle a x b (along its frame's x and y) with normal n and x axis x_axis, centred at c.
inline Primitive rectangle(double a, double b, const Eigen::Vector3d& n = Eigen::Vector3d::UnitZ(),
                           const Eigen::Vector3d& x_axis = Eigen::Vector3d::UnitX(),
                           const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  Primitive p;
  p.type = Primitive::Type::Plane;
  p.pose = hand(c, n, x_axis);
  p.parameters = {n.normalized().x(), n.normalized().y(), n.normalized().z(), -n.normalized().dot(c)};
  for (const auto& q : {Eigen::Vector3d(-a / 2, -b / 2, 0), Eigen::Vector3d(a / 2, -b / 2, 0),
                        Eigen::Vector3d(a / 2, b / 2, 0), Eigen::Vector3d(-a / 2, b / 2, 0)}) {
    p.boundary.push_back(p.pose * q);
  }
  return p;
}

// A cylinder of radius r and length l along world z, centred at c.
inline Primitive cylinder(double r, double l, const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  Primitive p;
  p.type = Primitive::Type::Cylinder;
  p.pose = geometry::Pose3(Eigen::Quaterniond::Identity(), c);
  p.parameters = {c.x(), c.y(), c.z(), 0, 0, 1, r};
  p.extents = {2 * r, 2 * r, l};
  return p;
}

// A disc of radius r in the world plane y = 0 (normal -y), centred at height h: a valve wheel as
// perception describes it, a plane with a circular boundary (64 vertices).
inline Primitive disc(double r, double h, double circular = 1.0) {
  Primitive p =
      rectangle(1, 1, -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, h));
  p.boundary.clear();
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * M_PI * k / 64;
    p.boundary.push_back(Eigen::Vector3d(r * std::cos(a), 0, h + r * std::sin(a)));
  }
  p.circular = circular;
  return p;
}

// A ring (torus) of major radius R and tube radius r in the world plane y = 0 (axis -y, towards a
// viewer at y < 0), centred at height h: a valve's handwheel as perception describes it.
inline Primitive ring(double R, double r, double h) {
  Primitive p;
  p.type = Primitive::Type::Torus;
  const Eigen::Vector3d c(0, 0, h), a = -Eigen::Vector3d::UnitY();
  p.parameters = {c.x(), c.y(), c.z(), a.x(), a.y(), a.z(), R, r};
  p.pose = geometry::Pose3(geometry::rotation_from_z_and_x_hint(a, Eigen::Vector3d::UnitX()), c);
  p.extents = {2 * (R + r), 2 * (R + r), 2 * r};
  p.circular = 1.0;
  p.up = Eigen::Vector3d::UnitZ();
  return p;
}

}  // namespace afford::test
