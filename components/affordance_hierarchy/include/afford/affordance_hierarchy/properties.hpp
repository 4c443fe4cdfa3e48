// Properties of primitives and end-effector poses that the certainty functions read (hierarchy
// paper II-A, III-B): the distance function d(p, x, v) (eq. 2) and its values d_x, d_y, d_z along
// an end-effector's axes, and for two end-effector poses their distance, angle and relative
// orientation (eqs. 13-15).
//
// d(p, x, v) = max{lambda : x +- lambda/2 v in p}, the longest line through x along v that stays
// in p, symmetric about x. Primitives are taken as the solids they bound:
//   plane:    its boundary polygon, x projected onto the plane; 0 when x lies outside it or v
//             leaves the plane by more than 10 degrees (a plane is thin: d_z of a hand on a
//             table is 0). Edges perception marks as occlusion or view boundaries
//             (Primitive::boundary_occluded) do not end the line: the surface may go on behind
//             them; with no real edge either way d is infinite;
//   cylinder: the solid cylinder, the line taken through the point of the axis nearest x (the
//             centre of the cross-section the hand closes around): across the axis it is the
//             diameter, along it twice the distance to the nearer end;
//   sphere:   the ball, through its centre: the diameter for every v;
//   torus:    the solid ring, the line taken through the point of the tube's centre circle
//             nearest x, until it first leaves the tube: across the tube its diameter, along the
//             ring's tangent 2 sqrt((R + r)^2 - R^2) (15 cm on an 18 cm wheel of 3 cm tube).
// So a hand around a 3 cm handrail sees d = 3 cm across and the rail's length along.
//
// Beside d, the primitive's size along a direction: the width of its projection onto it (for a
// plane, of its boundary as seen). d says what fits around the hand where it is, and near a
// table's corner the table is narrow for it; the size says how large the object is, which is
// what an upper bound on an object asks (Lf's lambda_2 and lambda_3, "the maximum dimensions of
// liftable objects"): the table is 1 m long at its corner too.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/domain/primitive.hpp"

namespace afford::affordance_hierarchy {
namespace detail {
class EdgeSlabs;
}

// d(p, x, v) (eq. 2) [m]; x, v in the frame the primitive is expressed in; v need not be unit.
double extent(const domain::Primitive& p, const Eigen::Vector3d& x, const Eigen::Vector3d& v);

// The width of p's projection onto the unit direction v [m] (see above).
double size_along(const domain::Primitive& p, const Eigen::Vector3d& v);

class ShapeQuery;

// d_x, d_y, d_z of p at the end-effector pose e (Fig. 6: z into the grasp, y along the longest
// end-effector extent): d(p, t(e), R(e) 1_axis); and p's size along R(e) 1_x and R(e) 1_z, which
// few poses need (those past a prismatic grasp), computed when first asked for.
struct EndEffectorExtents {
  double dx = 0, dy = 0, dz = 0;
  double size_x() const;
  double size_z() const;

  // Set by ShapeQuery::extents_at: the query to ask (it must outlive this) and the axes; or the
  // sizes themselves.
  const ShapeQuery* shape = nullptr;
  Eigen::Vector3d x_axis = Eigen::Vector3d::Zero(), z_axis = Eigen::Vector3d::Zero();
  mutable double size_x_ = std::numeric_limits<double>::quiet_NaN(), size_z_ = size_x_;
};
EndEffectorExtents extents_at(const domain::Primitive& p, const geometry::Pose3& e);

// A primitive prepared for many extent queries: a plane's polygon is taken into its own frame
// once, not per query, and the chords of the last position are remembered — S_red's turns of
// one position (Delta phi = pi/2) ask for the same lines again, along v and -v, which give the
// same symmetric chord. Holds a reference: the primitive must outlive it. Not for use from
// several threads at once.
class ShapeQuery {
 public:
  explicit ShapeQuery(const domain::Primitive& p);
  ~ShapeQuery();
  double extent(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const;
  // size_along(p, v), v a unit vector.
  double size(const Eigen::Vector3d& v) const;
  // d_x, d_y, d_z at the pose with position t and rotation R (columns: the end effector's axes).
  EndEffectorExtents extents_at(const Eigen::Vector3d& t, const Eigen::Matrix3d& R) const;

 private:
  double plane_extent(const Eigen::Vector3d& x_P, const Eigen::Vector3d& v_P) const;
  bool inside(const Eigen::Vector2d& q) const;
  double chord(const Eigen::Vector2d& q, const Eigen::Vector2d& u) const;
  const domain::Primitive& p_;
  geometry::Pose3 X_PF_;                  // world (the primitive's frame F) to the plane's frame P
  std::vector<Eigen::Vector2d> polygon_;  // planes: the boundary in P
  struct Chord {
    Eigen::Vector2d direction;
    double length;
  };
  mutable Eigen::Vector2d last_position_ =
      Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  mutable std::vector<Chord> last_chords_;  // at last_position_
  // Indexes of the polygon's edges (detail::EdgeSlabs): along x for the inside test, along the
  // directions asked for repeatedly (real edges only) for chords.
  mutable int inside_queries_ = 0;
  mutable std::unique_ptr<detail::EdgeSlabs> inside_slabs_;
  mutable std::vector<detail::EdgeSlabs> chord_slabs_;
  mutable std::vector<Eigen::Vector2d> seen_directions_;
};

// d(e1, e2) = |t(e1) - t(e2)| (eq. 13).
double pair_distance(const geometry::Pose3& e1, const geometry::Pose3& e2);
// alpha(e1, e2) = arccos(R(e1) 1_x . R(e2) 1_x) (eq. 14), in [0, pi].
double pair_angle(const geometry::Pose3& e1, const geometry::Pose3& e2);
// up(e1, e2) = arccos((t(e1) - t(e2)) . u / |t(e1) - t(e2)|) (eq. 15), in [0, pi]; pi/2 when the
// poses coincide (no direction to speak of).
double pair_up(const geometry::Pose3& e1, const geometry::Pose3& e2, const Eigen::Vector3d& up);

}  // namespace afford::affordance_hierarchy
