// A plane primitive's boundary as a 2D polygon in its own frame, and the even-odd inside test.
// Internal to afford_affordance_hierarchy_core (properties and sampling share it).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "afford/perception/primitive.hpp"

namespace afford::affordance_hierarchy::detail {

// The boundary in the plane's frame P (x, y of X_PF * b).
inline std::vector<Eigen::Vector2d> plane_polygon(const perception::Primitive& p) {
  const geometry::Pose3 X_PF = p.pose.inverse();
  std::vector<Eigen::Vector2d> polygon;
  polygon.reserve(p.boundary.size());
  for (const auto& b : p.boundary) polygon.push_back((X_PF * b).head<2>());
  return polygon;
}

// Even-odd rule.
inline bool inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

}  // namespace afford::affordance_hierarchy::detail
