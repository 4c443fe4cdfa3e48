#include "afford/reachability/support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "afford/common/error.hpp"

namespace afford::reachability {
namespace {
double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
double segment_distance(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}
}  // namespace

SupportPolygon SupportPolygon::hull(std::vector<Point2> points) {
  std::sort(points.begin(), points.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Point2> h(2 * points.size());
  std::size_t k = 0;
  for (const Point2& p : points) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 1e-12) --k;
    h[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(h[k - 2], h[k - 1], points[i]) <= 1e-12) --k;
    h[k++] = points[i];
  }
  h.resize(k > 0 ? k - 1 : 0);
  require_input(h.size() >= 3, "a support polygon needs three points that are not on one line");
  SupportPolygon polygon;
  polygon.vertices_ = h;
  double area2 = 0.0;
  Point2 c = Point2::Zero();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Point2& a = h[i];
    const Point2& b = h[(i + 1) % h.size()];
    const double w = a.x() * b.y() - b.x() * a.y();
    area2 += w;
    c += w * (a + b);
  }
  polygon.area_ = 0.5 * area2;
  polygon.center_ = c / (3.0 * area2);
  polygon.center_clearance_ = polygon.distance_to_boundary(polygon.center_);
  return polygon;
}

bool SupportPolygon::contains(const Point2& p) const {
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    if (cross(vertices_[i], vertices_[(i + 1) % vertices_.size()], p) < 0.0) return false;
  return !vertices_.empty();
}

double SupportPolygon::distance_to_boundary(const Point2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    best = std::min(best, segment_distance(p, vertices_[i], vertices_[(i + 1) % vertices_.size()]));
  return best;
}

double stability(const SupportPolygon& polygon, const Point2& com_xy) {
  AFFORD_DEMAND(!polygon.empty());
  if (!polygon.contains(com_xy)) return 0.0;
  return std::min(1.0, polygon.distance_to_boundary(com_xy) / polygon.center_clearance_);
}

}  // namespace afford::reachability
