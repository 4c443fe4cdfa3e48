#include "afford/domain/primitive.hpp"

namespace afford::domain {

std::string primitive_fault(const Primitive& p) {
  constexpr double kFar = 1e4;  // [m]
  for (double v : p.parameters) {
    if (!std::isfinite(v) || std::abs(v) > kFar) return "a parameter is not finite or beyond 10 km";
  }
  const Eigen::Vector3d t = p.pose.translation();
  if (!t.allFinite() || t.cwiseAbs().maxCoeff() > kFar) return "pose position is not finite or beyond 10 km";
  if (!p.extents.allFinite() || p.extents.minCoeff() < 0.0 || p.extents.maxCoeff() > kFar) {
    return "extents are not finite, negative or beyond 10 km";
  }
  for (const auto& b : p.boundary) {
    if (!b.allFinite() || b.cwiseAbs().maxCoeff() > kFar)
      return "a boundary point is not finite or beyond 10 km";
  }
  if (!p.up.allFinite() || p.up.norm() < 1e-9) return "up is not a finite non-zero vector";
  if (!std::isfinite(p.area) || p.area < 0.0) return "area is not a finite non-negative number";
  if (!std::isfinite(p.fit_residual) || p.fit_residual < 0.0)
    return "fit_residual is not a finite non-negative number";
  for (double s : {p.planar, p.circular, p.spherical, p.cylindrical}) {
    if (!(s >= -1e-6 && s <= 1.0 + 1e-6)) return "a shape score is outside [0, 1]";
  }
  return {};
}

bool degenerate_plane(const Primitive& p) {
  return p.type == Primitive::Type::Plane &&
         (p.boundary.size() < 3 || !(p.extents.x() > 0.0 && p.extents.y() > 0.0));
}

}  // namespace afford::domain
