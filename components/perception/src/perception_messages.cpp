#include "afford/perception/perception_messages.hpp"

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::perception {
namespace {

void to_msg(const Eigen::Vector3d& v, geometry_msgs::msg::Vector3& out) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}
void to_point(const Eigen::Vector3d& v, geometry_msgs::msg::Point& out) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}
Eigen::Vector3d from_vector(const geometry_msgs::msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void to_msg(const Primitive& in, afford_msgs::msg::Primitive& out) {
  out.id(in.id);
  out.type(static_cast<std::uint8_t>(in.type));
  out.parameters(in.parameters);
  dds::to_msg(in.pose, out.pose());
  to_msg(in.extents, out.extents());
  out.planar_score(in.planar);
  out.circular_score(in.circular);
  out.spherical_score(in.spherical);
  out.cylindrical_score(in.cylindrical);
  out.boundary().resize(in.boundary.size());
  for (std::size_t i = 0; i < in.boundary.size(); ++i) to_point(in.boundary[i], out.boundary()[i]);
  out.boundary_occluded(in.boundary_occluded);
  to_msg(in.up, out.up());
  out.area(in.area);
  out.inlier_count(in.inlier_count);
  out.fit_residual(in.fit_residual);
}

Primitive from_msg(const afford_msgs::msg::Primitive& in) {
  Primitive p;
  p.id = in.id();
  const std::size_t expected[] = {4, 7, 4, 8};
  if (in.type() > 3) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": type " + std::to_string(in.type()) +
                       " is not PLANE, CYLINDER, SPHERE or TORUS");
  }
  p.type = static_cast<Primitive::Type>(in.type());
  if (in.parameters().size() != expected[in.type()]) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": parameters has " +
                       std::to_string(in.parameters().size()) + " values, its type needs " +
                       std::to_string(expected[in.type()]));
  }
  for (double v : in.parameters()) {
    if (!std::isfinite(v)) throw InvalidInput("Primitive " + std::to_string(in.id()) + ": parameters not finite");
  }
  p.parameters = in.parameters();
  try {
    p.pose = dds::from_msg(in.pose());
  } catch (const InvalidInput& e) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": pose: " + e.what());
  }
  p.extents = from_vector(in.extents());
  p.planar = in.planar_score();
  p.circular = in.circular_score();
  p.spherical = in.spherical_score();
  p.cylindrical = in.cylindrical_score();
  for (const auto& b : in.boundary()) {
    const Eigen::Vector3d v(b.x(), b.y(), b.z());
    if (!v.allFinite()) throw InvalidInput("Primitive " + std::to_string(in.id()) + ": boundary point not finite");
    p.boundary.push_back(v);
  }
  if (!in.boundary_occluded().empty() && in.boundary_occluded().size() != p.boundary.size()) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": boundary_occluded has " +
                       std::to_string(in.boundary_occluded().size()) + " values for " +
                       std::to_string(p.boundary.size()) + " boundary edges");
  }
  p.boundary_occluded = in.boundary_occluded();
  p.up = from_vector(in.up());
  p.area = in.area();
  p.inlier_count = in.inlier_count();
  p.fit_residual = in.fit_residual();
  if (const std::string fault = primitive_fault(p); !fault.empty()) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": " + fault);
  }
  return p;
}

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
    if (!b.allFinite() || b.cwiseAbs().maxCoeff() > kFar) return "a boundary point is not finite or beyond 10 km";
  }
  if (!p.up.allFinite() || p.up.norm() < 1e-9) return "up is not a finite non-zero vector";
  if (!std::isfinite(p.area) || p.area < 0.0) return "area is not a finite non-negative number";
  if (!std::isfinite(p.fit_residual) || p.fit_residual < 0.0) return "fit_residual is not a finite non-negative number";
  for (double s : {p.planar, p.circular, p.spherical, p.cylindrical}) {
    if (!(s >= -1e-6 && s <= 1.0 + 1e-6)) return "a shape score is outside [0, 1]";
  }
  return {};
}

bool degenerate_plane(const Primitive& p) {
  return p.type == Primitive::Type::Plane && (p.boundary.size() < 3 || !(p.extents.x() > 0.0 && p.extents.y() > 0.0));
}

void to_msg(const SurfacePatchResult& in, afford_msgs::msg::SurfacePatch& out) {
  out.id(in.id);
  dds::to_msg(in.local_curvature_frame, out.local_curvature_frame());
  to_point(in.centroid, out.centroid());
  to_msg(in.normal, out.normal());
  out.curvature_max(in.kappa_max);
  out.curvature_min(in.kappa_min);
  to_msg(in.direction_max, out.direction_max());
  to_msg(in.direction_min, out.direction_min());
  out.area(in.area);
  out.radius(in.radius);
  out.point_count(in.sample_count);
  out.primitive_id(in.primitive_id);
}

void to_msg(const OccupancyMap& in, octomap_msgs::msg::Octomap& out) {
  out.binary(true);
  out.id(OccupancyMap::tree_type());
  out.resolution(in.resolution());
  out.data(in.serialize());
}

}  // namespace afford::perception
