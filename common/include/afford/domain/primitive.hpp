// One environmental primitive (hierarchy paper II-A), the domain side of afford_msgs/Primitive:
// frame, extents, boundary, shape scores, up-vector. Perception makes them; the affordance
// hierarchy, the planner and demonstration learning read them from /afford/primitives
// (afford/dds/domain_messages.hpp). Pure C++: no PCL, no DDS.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"

namespace afford::domain {

struct Primitive {
  enum class Type : std::uint8_t { Plane = 0, Cylinder = 1, Sphere = 2, Torus = 3 } type = Type::Plane;
  std::uint32_t id = 0;
  // Plane: n d (n.p + d = 0); cylinder: point on the axis, axis, radius; sphere: centre, radius;
  // torus (a ring: a valve's handwheel): centre, axis, major radius R (to the tube's centre
  // line), minor radius r (the tube's).
  std::vector<double> parameters;
  // X_FP in the frame F the primitive is expressed in (camera, then world): origin at the
  // inliers' centroid (cylinder: on the axis, mid-length); plane: z = normal, x = the larger
  // in-plane principal direction; cylinder: z = axis (pointing up), x towards the camera;
  // sphere: z = up; torus: origin at its centre, z = axis (towards the side it was seen from).
  geometry::Pose3 pose;
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();  // along the frame's axes [m]
  double planar = 0, circular = 0, spherical = 0, cylindrical = 0;
  // Planes: the outer boundary, counter-clockwise about the normal (frame F). Curved: empty.
  std::vector<Eigen::Vector3d> boundary;
  // Planes: per boundary edge (boundary[i] to boundary[i + 1]), 1 where it is not a free edge but
  // an occlusion or view boundary — something in front of the plane or meeting it in a concave
  // corner, the image border, missing depth — where the surface may go on; 0 where the plane
  // visibly ends in a free (convex) edge. Empty: all free edges.
  std::vector<std::uint8_t> boundary_occluded;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the global up-vector u (frame F)
  double area = 0.0;  // [m^2], from the inlier pixels' footprints (holes excluded)
  std::uint32_t inlier_count = 0;
  double fit_residual = 0.0;          // mean distance of the inliers to the model [m]
  std::vector<std::uint32_t> pixels;  // inlier pixels (row-major), not published

  // The primitive's normal n(p): planes' z axis; curved primitives have none, and use z.
  Eigen::Vector3d normal() const { return pose.rotation_matrix().col(2); }
};

// up(p) (eq. 3): the angle between n(p) and u, in [0, pi].
inline double up_angle(const Primitive& p) {
  const double c = p.normal().dot(p.up) / (p.normal().norm() * p.up.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Why `p` is not a primitive any stage can use (empty when it is): a parameter, pose, extent,
// boundary point, up-vector or area that is not finite; coordinates or extents beyond 10 km (no
// sensor sees that far: the mark of overflowed input such as 3e38 coordinates); negative extents
// or area; shape scores outside [0, 1]. from_msg refuses such a primitive, and perception drops
// one before publishing, so it never publishes what it would itself refuse.
std::string primitive_fault(const Primitive& p);
// A plane without a boundary or with no extent in its plane: perception's own output never has
// one (it is what extreme input such as rows of +-Inf leaves), and it is dropped before publishing.
bool degenerate_plane(const Primitive& p);

}  // namespace afford::domain
