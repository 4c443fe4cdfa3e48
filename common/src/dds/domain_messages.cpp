#include "afford/dds/domain_messages.hpp"

#include <cmath>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::dds {
void to_msg(const domain::Primitive& in, afford_msgs::msg::Primitive& out) {
  out.id(in.id);
  out.type(static_cast<std::uint8_t>(in.type));
  out.parameters(in.parameters);
  to_msg(in.pose, out.pose());
  to_msg(in.extents, out.extents());
  out.planar_score(in.planar);
  out.circular_score(in.circular);
  out.spherical_score(in.spherical);
  out.cylindrical_score(in.cylindrical);
  out.boundary().resize(in.boundary.size());
  for (std::size_t i = 0; i < in.boundary.size(); ++i) to_msg(in.boundary[i], out.boundary()[i]);
  out.boundary_occluded(in.boundary_occluded);
  to_msg(in.up, out.up());
  out.area(in.area);
  out.inlier_count(in.inlier_count);
  out.fit_residual(in.fit_residual);
}

domain::Primitive from_msg(const afford_msgs::msg::Primitive& in) {
  domain::Primitive p;
  p.id = in.id();
  const std::size_t expected[] = {4, 7, 4, 8};
  if (in.type() > 3) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": type " + std::to_string(in.type()) +
                       " is not PLANE, CYLINDER, SPHERE or TORUS");
  }
  p.type = static_cast<domain::Primitive::Type>(in.type());
  if (in.parameters().size() != expected[in.type()]) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": parameters has " +
                       std::to_string(in.parameters().size()) + " values, its type needs " +
                       std::to_string(expected[in.type()]));
  }
  for (double v : in.parameters()) {
    if (!std::isfinite(v))
      throw InvalidInput("Primitive " + std::to_string(in.id()) + ": parameters not finite");
  }
  p.parameters = in.parameters();
  try {
    p.pose = from_msg(in.pose());
  } catch (const InvalidInput& e) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": pose: " + e.what());
  }
  p.extents = from_msg(in.extents());
  p.planar = in.planar_score();
  p.circular = in.circular_score();
  p.spherical = in.spherical_score();
  p.cylindrical = in.cylindrical_score();
  for (const auto& b : in.boundary()) {
    const Eigen::Vector3d v(b.x(), b.y(), b.z());
    if (!v.allFinite())
      throw InvalidInput("Primitive " + std::to_string(in.id()) + ": boundary point not finite");
    p.boundary.push_back(v);
  }
  if (!in.boundary_occluded().empty() && in.boundary_occluded().size() != p.boundary.size()) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": boundary_occluded has " +
                       std::to_string(in.boundary_occluded().size()) + " values for " +
                       std::to_string(p.boundary.size()) + " boundary edges");
  }
  p.boundary_occluded = in.boundary_occluded();
  p.up = from_msg(in.up());
  p.area = in.area();
  p.inlier_count = in.inlier_count();
  p.fit_residual = in.fit_residual();
  if (const std::string fault = domain::primitive_fault(p); !fault.empty()) {
    throw InvalidInput("Primitive " + std::to_string(in.id()) + ": " + fault);
  }
  return p;
}

void to_msg(const domain::SurfacePatch& in, afford_msgs::msg::SurfacePatch& out) {
  out.id(in.id);
  to_msg(in.local_curvature_frame, out.local_curvature_frame());
  to_msg(in.centroid, out.centroid());
  to_msg(in.normal, out.normal());
  out.curvature_max(in.kappa_max);
  out.curvature_min(in.kappa_min);
  to_msg(in.direction_max, out.direction_max());
  to_msg(in.direction_min, out.direction_min());
  out.area(in.area);
  out.radius(in.radius);
  out.point_count(in.point_count);
  out.primitive_id(in.primitive_id);
}

domain::SurfacePatch from_msg(const afford_msgs::msg::SurfacePatch& in) {
  const std::string at = "SurfacePatch " + std::to_string(in.id()) + ": ";
  domain::SurfacePatch p;
  p.id = in.id();
  p.local_curvature_frame = from_msg(in.local_curvature_frame(), at + "local_curvature_frame");
  p.centroid = from_msg(in.centroid());
  p.normal = from_msg(in.normal());
  p.direction_max = from_msg(in.direction_max());
  p.direction_min = from_msg(in.direction_min());
  for (const auto& [name, v] : {std::pair<const char*, const Eigen::Vector3d*>{"centroid", &p.centroid},
                                {"normal", &p.normal},
                                {"direction_max", &p.direction_max},
                                {"direction_min", &p.direction_min}}) {
    if (!v->allFinite()) throw InvalidInput(at + name + " is not finite");
  }
  if (p.normal.norm() < 1e-9) throw InvalidInput(at + "normal is not a finite non-zero vector");
  p.normal.normalize();
  p.kappa_min = in.curvature_min();
  p.kappa_max = in.curvature_max();
  p.area = in.area();
  p.radius = in.radius();
  for (const auto& [name, value] : {std::pair<const char*, double>{"curvature_min", p.kappa_min},
                                    {"curvature_max", p.kappa_max},
                                    {"area", p.area},
                                    {"radius", p.radius}}) {
    if (!std::isfinite(value)) throw InvalidInput(at + name + " is not finite");
  }
  if (p.area < 0.0 || p.radius < 0.0) throw InvalidInput(at + "area and radius must be >= 0");
  p.point_count = in.point_count();
  p.primitive_id = in.primitive_id();
  return p;
}

namespace {

std::vector<domain::EndEffectorReach> reach_of(
    const std::vector<afford_msgs::msg::EndEffectorStability>& in) {
  std::vector<domain::EndEffectorReach> out;
  out.reserve(in.size());
  for (const auto& s : in) out.push_back({s.end_effector(), s.stability(), s.reachable()});
  return out;
}

}  // namespace

domain::HypothesisView from_msg(const afford_msgs::msg::Hypothesis& in) {
  domain::HypothesisView out;
  out.id = in.id();
  const std::string name = fmt::format("hypothesis {}", in.id());
  require_input(!in.end_effector_poses().empty(), name + ": no end_effector_poses");
  for (std::size_t k = 0; k < in.end_effector_poses().size(); ++k) {
    out.end_effector_poses.push_back(
        from_msg(in.end_effector_poses()[k], fmt::format("{}: end_effector_poses[{}]", name, k)));
  }
  out.primitive_ids = in.primitive_ids();
  for (const auto& b : in.affordances()) {
    require_input(std::isfinite(b.certainty()) && std::isfinite(b.existence()),
                  fmt::format("{}: affordance '{}' has a non-finite certainty or existence", name,
                              printable(b.label(), 40)));
    out.beliefs.push_back({b.label(), b.certainty(), b.existence()});
  }
  out.stability = reach_of(in.stability());
  out.hotspot = in.hotspot();
  for (std::size_t k = 0; k < in.samples().size(); ++k) {
    const auto& sample = in.samples()[k];
    require_input(sample.end_effector_poses().size() == out.end_effector_poses.size(),
                  fmt::format("{}: samples[{}] has {} end-effector poses, end_effector_poses {}", name, k,
                              sample.end_effector_poses().size(), out.end_effector_poses.size()));
    domain::Place place;
    for (std::size_t e = 0; e < sample.end_effector_poses().size(); ++e) {
      place.end_effector_poses.push_back(from_msg(
          sample.end_effector_poses()[e], fmt::format("{}: samples[{}].end_effector_poses[{}]", name, k, e)));
    }
    require_input(std::isfinite(sample.certainty()),
                  fmt::format("{}: samples[{}].certainty is not finite", name, k));
    place.certainty = sample.certainty();
    place.stability = reach_of(sample.stability());
    out.samples.push_back(std::move(place));
  }
  return out;
}

}  // namespace afford::dds
