#include "afford/affordance_hierarchy/properties.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polygon.hpp"

namespace afford::affordance_hierarchy {
namespace {

using domain::Primitive;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The chord of the polygon through q along the unit direction v: twice the distance to the
// nearer edge, forwards or backwards (the line stays in p symmetrically about q, eq. 2). One pass
// over the edges: for -v the crossing parameter t only changes sign. Occlusion and view
// boundaries (`occluded[j]` for the edge from vertex j to j + 1) do not end the surface — it may
// go on behind the occluder or outside the image — so they bound no chord; a chord with no real
// edge either way is unbounded (infinity): long for every decision function.
struct Chord {
  double forward = kInfinity, backward = kInfinity;

  // The line through q along v and the edge from a to a + e.
  void meet(const Vector2d& a, const Vector2d& e, const Vector2d& q, const Vector2d& v) {
    const double denom = cross(v, e);
    if (std::abs(denom) < 1e-15) return;  // parallel edge
    const Vector2d w = a - q;
    const double s = cross(w, v) / denom;  // along the edge
    if (s < 0.0 || s > 1.0) return;
    const double t = cross(w, e) / denom;  // along v
    if (t >= 0.0) forward = std::min(forward, t);
    if (t <= 0.0) backward = std::min(backward, -t);
  }
  double length() const { return 2.0 * std::min(forward, backward); }
};

double symmetric_chord(const std::vector<Vector2d>& polygon, const std::vector<std::uint8_t>& occluded,
                       const Vector2d& q, const Vector2d& v) {
  Chord chord;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    if (j < occluded.size() && occluded[j]) continue;
    chord.meet(polygon[j], polygon[i] - polygon[j], q, v);
  }
  return chord.length();
}

// The same chord from the edges an index of the real edges lists for the line.
double symmetric_chord(const std::vector<Vector2d>& polygon, const detail::EdgeSlabs& real_edges,
                       const Vector2d& q, const Vector2d& v) {
  Chord chord;
  real_edges.for_each_edge(q, polygon.size(), [&](std::size_t j, std::size_t i) {
    chord.meet(polygon[j], polygon[i] - polygon[j], q, v);
  });
  return chord.length();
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

// The solid torus (centre c, unit axis a, major radius R, tube radius r): the line through the
// point of the tube's centre circle nearest x (the centre of the cross-section a hand closes
// around, as for a cylinder), along v, until it first leaves the tube either way. Along the
// ring's tangent that is 2 sqrt((R + r)^2 - R^2); across the tube 2 r.
double torus_extent(const Primitive& p, const Vector3d& x, const Vector3d& v) {
  const Vector3d c(p.parameters[0], p.parameters[1], p.parameters[2]);
  const Vector3d a = Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]).normalized();
  const double R = p.parameters[6], r = p.parameters[7];
  if (!(R > 0.0 && r > 0.0)) return 0.0;
  Vector3d radial = (x - c) - a.dot(x - c) * a;
  if (radial.norm() < 1e-9) radial = a.unitOrthogonal();
  const Vector3d q = c + R * radial.normalized();
  const Vector3d u = v.normalized();
  const auto inside = [&](double s) {
    const Vector3d d = q + s * u - c;
    const double h = a.dot(d);
    return std::hypot((d - h * a).norm() - R, h) <= r;
  };
  // March out in steps of r / 8 to the first point outside, then bisect the last step.
  const auto reach = [&](double sign) {
    const double step = r / 8.0, limit = 2.0 * (R + r);
    double s = 0.0;
    while (s < limit && inside(sign * (s + step))) s += step;
    double lo = s, hi = s + step;
    for (int k = 0; k < 20; ++k) {
      const double mid = 0.5 * (lo + hi);
      (inside(sign * mid) ? lo : hi) = mid;
    }
    return lo;
  };
  return 2.0 * std::min(reach(1.0), reach(-1.0));
}

}  // namespace

ShapeQuery::ShapeQuery(const Primitive& p) : p_(p), X_PF_(p.pose.inverse()) {
  if (p.type == Primitive::Type::Plane && p.boundary.size() >= 3) polygon_ = detail::plane_polygon(p);
}

ShapeQuery::~ShapeQuery() = default;

// x_P, v_P in the plane's frame, x_P inside the polygon.
double ShapeQuery::plane_extent(const Vector3d& x_P, const Vector3d& v_P) const {
  const Vector2d dir = v_P.head<2>();
  // A line leaving the plane leaves p at once; 10 degrees of tilt are allowed for the noise of
  // normals and sampled orientations.
  if (dir.norm() < std::cos(10.0 * M_PI / 180.0) * v_P.norm()) return 0.0;
  const Vector2d q = x_P.head<2>(), u = dir.normalized();
  if (q != last_position_) {
    last_position_ = q;
    last_chords_.clear();
  }
  for (const Chord& c : last_chords_) {
    if (std::abs(c.direction.dot(u)) > 1.0 - 1e-12) return c.length;  // the same line
  }
  const double length = chord(q, u);
  if (last_chords_.size() < 8) last_chords_.push_back({u, length});
  return length;
}

// Indexes pay for themselves over many queries only: the first few go over every edge.
constexpr int kQueriesBeforeIndexing = 8;
constexpr std::size_t kMaxChordIndexes = 16;

bool ShapeQuery::inside(const Vector2d& q) const {
  if (inside_slabs_ == nullptr && ++inside_queries_ > kQueriesBeforeIndexing) {
    inside_slabs_ = std::make_unique<detail::EdgeSlabs>(polygon_, nullptr, Vector2d::UnitX());
  }
  return inside_slabs_ != nullptr ? detail::inside(polygon_, *inside_slabs_, q) : detail::inside(polygon_, q);
}

// A direction gets an index of the real edges once it is asked for a second time (a plane's
// samples share a few turns; the boundary's tangents are asked for once each).
double ShapeQuery::chord(const Vector2d& q, const Vector2d& u) const {
  for (const auto& slabs : chord_slabs_) {
    if (slabs.serves(u)) return symmetric_chord(polygon_, slabs, q, u);
  }
  if (chord_slabs_.size() < kMaxChordIndexes) {
    const auto seen = std::find_if(seen_directions_.begin(), seen_directions_.end(),
                                   [&](const Vector2d& d) { return std::abs(cross(d, u)) < 1e-9; });
    if (seen != seen_directions_.end()) {
      chord_slabs_.emplace_back(polygon_, &p_.boundary_occluded, *seen);
      seen_directions_.erase(seen);
      if (chord_slabs_.back().serves(u)) return symmetric_chord(polygon_, chord_slabs_.back(), q, u);
    } else if (seen_directions_.size() < 64) {
      seen_directions_.push_back(u);
    }
  }
  return symmetric_chord(polygon_, p_.boundary_occluded, q, u);
}

double ShapeQuery::extent(const Vector3d& x, const Vector3d& v) const {
  if (!(v.norm() > 0.0) || !x.allFinite() || !v.allFinite()) return 0.0;
  switch (p_.type) {
    case Primitive::Type::Plane: {
      const Vector3d x_P = X_PF_ * x;
      if (polygon_.empty() || !inside(x_P.head<2>())) return 0.0;
      return plane_extent(x_P, X_PF_.rotation() * v);
    }
    case Primitive::Type::Cylinder:
      return p_.parameters.size() == 7 ? cylinder_extent(p_, x, v) : 0.0;
    case Primitive::Type::Sphere:
      return p_.parameters.size() == 4 ? 2.0 * p_.parameters[3] : 0.0;
    case Primitive::Type::Torus:
      return p_.parameters.size() == 8 ? torus_extent(p_, x, v) : 0.0;
  }
  return 0.0;
}

double ShapeQuery::size(const Vector3d& v) const {
  if (!v.allFinite()) return 0.0;
  // The axis of a curved primitive and v's cosine to it.
  const auto axis_cosine = [&](std::size_t at) {
    return std::min(
        1.0, std::abs(v.dot(
                 Vector3d(p_.parameters[at], p_.parameters[at + 1], p_.parameters[at + 2]).normalized())));
  };
  switch (p_.type) {
    case Primitive::Type::Plane: {
      if (p_.boundary.empty()) return 0.0;
      double lo = kInfinity, hi = -kInfinity;
      for (const Vector3d& b : p_.boundary) lo = std::min(lo, v.dot(b)), hi = std::max(hi, v.dot(b));
      return hi - lo;
    }
    case Primitive::Type::Cylinder: {
      if (p_.parameters.size() != 7) return 0.0;
      const double c = axis_cosine(3);
      return c * p_.extents.z() + std::sqrt(1.0 - c * c) * 2.0 * p_.parameters[6];
    }
    case Primitive::Type::Sphere:
      return p_.parameters.size() == 4 ? 2.0 * p_.parameters[3] : 0.0;
    case Primitive::Type::Torus: {
      if (p_.parameters.size() != 8) return 0.0;
      const double c = axis_cosine(3), R = p_.parameters[6], r = p_.parameters[7];
      return c * 2.0 * r + std::sqrt(1.0 - c * c) * 2.0 * (R + r);
    }
  }
  return 0.0;
}

EndEffectorExtents ShapeQuery::extents_at(const Vector3d& t, const Eigen::Matrix3d& R) const {
  EndEffectorExtents out;
  out.shape = this, out.x_axis = R.col(0), out.z_axis = R.col(2);
  if (p_.type != Primitive::Type::Plane) {
    out.dx = extent(t, R.col(0)), out.dy = extent(t, R.col(1)), out.dz = extent(t, R.col(2));
    return out;
  }
  // One transform and one inside test for the three axes.
  if (polygon_.empty() || !t.allFinite() || !R.allFinite()) return out;
  const Vector3d x_P = X_PF_ * t;
  if (!inside(x_P.head<2>())) return out;
  const Eigen::Matrix3d R_P = X_PF_.rotation_matrix() * R;
  out.dx = plane_extent(x_P, R_P.col(0)), out.dy = plane_extent(x_P, R_P.col(1)),
  out.dz = plane_extent(x_P, R_P.col(2));
  return out;
}

double EndEffectorExtents::size_x() const {
  if (std::isnan(size_x_)) size_x_ = shape != nullptr ? shape->size(x_axis.normalized()) : 0.0;
  return size_x_;
}

double EndEffectorExtents::size_z() const {
  if (std::isnan(size_z_)) size_z_ = shape != nullptr ? shape->size(z_axis.normalized()) : 0.0;
  return size_z_;
}

double extent(const Primitive& p, const Vector3d& x, const Vector3d& v) { return ShapeQuery(p).extent(x, v); }

double size_along(const Primitive& p, const Vector3d& v) { return ShapeQuery(p).size(v.normalized()); }

EndEffectorExtents extents_at(const Primitive& p, const geometry::Pose3& e) {
  const ShapeQuery shape(p);
  EndEffectorExtents out = shape.extents_at(e.translation(), e.rotation_matrix());
  out.size_x(), out.size_z();  // while the query lives
  out.shape = nullptr;
  return out;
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
