// Support polygons and the static stability of a whole-body configuration (whole-body paper
// III-B, eqs. 9 and 10). Polygons live in the ground plane of the base frame B (z up, z = 0 on
// the ground).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace afford::reachability {

using Point2 = Eigen::Vector2d;

// A convex polygon, counter-clockwise, without repeated or collinear vertices.
class SupportPolygon {
 public:
  SupportPolygon() = default;
  // The convex hull of `points` (Andrew's monotone chain). Needs three non-collinear points.
  static SupportPolygon hull(std::vector<Point2> points);

  const std::vector<Point2>& vertices() const { return vertices_; }
  bool empty() const { return vertices_.size() < 3; }
  // Area centroid: x_center of eq. 9.
  const Point2& center() const { return center_; }
  double area() const { return area_; }
  bool contains(const Point2& p) const;
  // min{||p - y|| : y in the boundary}: the distance to the nearest edge.
  double distance_to_boundary(const Point2& p) const;

 private:
  std::vector<Point2> vertices_;
  Point2 center_ = Point2::Zero();
  double area_ = 0.0;
  double center_clearance_ = 0.0;
  friend double stability(const SupportPolygon&, const Point2&);
};

// Eq. 9: the distance of the projected centre of mass x'_com (eq. 10, its x and y) to the
// boundary over the distance of the polygon's centre to the boundary; 0 when x'_com is outside
// (statically unstable). In [0, 1] for polygons whose centroid is their most inner point
// (rectangles, the double-support hull of two equal feet); clamped to 1 otherwise.
double stability(const SupportPolygon& polygon, const Point2& com_xy);

}  // namespace afford::reachability
