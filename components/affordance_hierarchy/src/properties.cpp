#include "afford/affordance_hierarchy/properties.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polygon.hpp"

namespace afford::affordance_hierarchy {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using perception::Primitive;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Distance from q along unit direction v to the nearest polygon edge.
double exit_distance(const std::vector<Vector2d>& polygon, const Vector2d& q, const Vector2d& v) {
  double best = kInfinity;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vector2d a = polygon[j], e = polygon[i] - polygon[j];
    const double denom = cross(v, e);
    if (std::abs(denom) < 1e-15) continue;  // parallel edge
    const Vector2d w = a - q;
    const double t = cross(w, e) / denom;   // along v
    const double s = cross(w, v) / denom;   // along the edge
    if (t >= 0.0 && s >= 0.0 && s <= 1.0) best = std::min(best, t);
  }
  return best;
}

double plane_extent(const Primitive& p, const Vector3d& x, const Vector3d& v) {
  if (p.boundary.size() < 3) return 0.0;
  const geometry::Pose3 X_PF = p.pose.inverse();
  const Vector3d x_P = X_PF * x;
  const Vector3d v_P = X_PF.rotation() * v;
  const Vector2d dir = v_P.head<2>();
  // A line leaving the plane leaves p at once; 10 degrees of tilt are allowed for the noise of
  // normals and sampled orientations.
  if (dir.norm() < std::cos(10.0 * M_PI / 180.0) * v_P.norm()) return 0.0;
  const std::vector<Vector2d> polygon = detail::plane_polygon(p);
  const Vector2d q = x_P.head<2>();
  if (!detail::inside(polygon, q)) return 0.0;
  const Vector2d u = dir.normalized();
  const double half = std::min(exit_distance(polygon, q, u), exit_distance(polygon, q, -u));
  return std::isfinite(half) ? 2.0 * half : 0.0;
}

double cylinder_extent(const Primitive& p, const Vector3d& x, const Vector3d& v) {
  const Vector3d c(p.parameters[0], p.parameters[1], p.parameters[2]);
  const Vector3d a = Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]).normalized();
  const double r = p.parameters[6];
  const double half_length = 0.5 * p.extents.z();
  // The axis point nearest x, kept within the cylinder's length.
  const double t = std::clamp(a.dot(x - c), -half_length, half_length);
  const Vector3d u = v.normalized();
  const double along = std::abs(u.dot(a));
  const double across = (u - u.dot(a) * a).norm();
  const double by_radius = across > 1e-12 ? 2.0 * r / across : kInfinity;
  const double by_ends = along > 1e-12 ? 2.0 * (half_length - std::abs(t)) / along : kInfinity;
  return std::min(by_radius, by_ends);
}

}  // namespace

double extent(const Primitive& p, const Vector3d& x, const Vector3d& v) {
  if (!(v.norm() > 0.0) || !x.allFinite() || !v.allFinite()) return 0.0;
  switch (p.type) {
    case Primitive::Type::Plane: return plane_extent(p, x, v);
    case Primitive::Type::Cylinder: return p.parameters.size() == 7 ? cylinder_extent(p, x, v) : 0.0;
    case Primitive::Type::Sphere: return p.parameters.size() == 4 ? 2.0 * p.parameters[3] : 0.0;
  }
  return 0.0;
}

EndEffectorExtents extents_at(const Primitive& p, const geometry::Pose3& e) {
  const Eigen::Matrix3d R = e.rotation_matrix();
  return {extent(p, e.translation(), R.col(0)), extent(p, e.translation(), R.col(1)),
          extent(p, e.translation(), R.col(2))};
}

double pair_distance(const geometry::Pose3& e1, const geometry::Pose3& e2) {
  return (e1.translation() - e2.translation()).norm();
}

double pair_angle(const geometry::Pose3& e1, const geometry::Pose3& e2) {
  const double c = e1.rotation_matrix().col(0).dot(e2.rotation_matrix().col(0));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double pair_up(const geometry::Pose3& e1, const geometry::Pose3& e2, const Vector3d& up) {
  const Vector3d d = e1.translation() - e2.translation();
  if (d.norm() < 1e-12 || up.norm() < 1e-12) return M_PI / 2.0;
  return std::acos(std::clamp(d.dot(up) / (d.norm() * up.norm()), -1.0, 1.0));
}

}  // namespace afford::affordance_hierarchy
