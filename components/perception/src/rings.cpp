#include "rings.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace afford::perception::detail {

using domain::Primitive;
namespace {

constexpr int kSectors = 72;
constexpr int kRadii = 32;

struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double rms = 0.0;
};

// Kasa's fit: x^2 + y^2 + D x + E y + F = 0 in least squares (linear in D, E, F).
std::optional<Circle> fit_circle(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 8) return std::nullopt;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& q : points) {
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    A += row * row.transpose();
    b -= row * q.squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  Circle c;
  c.centre = -0.5 * s.head<2>();
  const double r2 = c.centre.squaredNorm() - s.z();
  if (!(r2 > 0.0) || !s.allFinite()) return std::nullopt;
  c.radius = std::sqrt(r2);
  double sq = 0.0;
  for (const auto& q : points) sq += std::pow((q - c.centre).norm() - c.radius, 2);
  c.rms = std::sqrt(sq / double(points.size()));
  return c;
}

int sector_of(const Eigen::Vector2d& d) {
  const double a = std::atan2(d.y(), d.x()) + M_PI;  // [0, 2 pi]
  return std::min(kSectors - 1, int(a / (2.0 * M_PI) * kSectors));
}

// The outermost point of each sector about `centre` (sectors without one are skipped).
std::vector<Eigen::Vector2d> outermost(const std::vector<Eigen::Vector2d>& q, const Eigen::Vector2d& centre,
                                       int& filled) {
  std::array<double, kSectors> far{};
  std::array<int, kSectors> at{};
  at.fill(-1);
  for (std::size_t k = 0; k < q.size(); ++k) {
    const Eigen::Vector2d d = q[k] - centre;
    const int s = sector_of(d);
    if (d.norm() > far[s]) far[s] = d.norm(), at[s] = int(k);
  }
  std::vector<Eigen::Vector2d> out;
  for (int s = 0; s < kSectors; ++s) {
    if (at[s] >= 0) out.push_back(q[std::size_t(at[s])]);
  }
  filled = int(out.size());
  return out;
}

// The outline's circle, about the centroid and then about its own centre; then again without the
// sectors whose outermost point lies off it by more than 3 times the median (something attached
// to the rim there: mixed pixels, a stem), when they are at most a tenth. Nullopt when the
// outline covers less than 9 sectors in 10 or fits no circle.
std::optional<Circle> outline_circle(const std::vector<Eigen::Vector2d>& q, const Eigen::Vector2d& mean) {
  std::optional<Circle> circle;
  Eigen::Vector2d centre = mean;
  std::vector<Eigen::Vector2d> outline;
  for (int pass = 0; pass < 2; ++pass) {
    int filled = 0;
    outline = outermost(q, centre, filled);
    circle = fit_circle(outline);
    if (!circle || filled < kSectors * 9 / 10) return std::nullopt;
    centre = circle->centre;
  }
  std::vector<double> off;
  for (const auto& p : outline) off.push_back(std::abs((p - circle->centre).norm() - circle->radius));
  std::vector<double> sorted = off;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double limit = 3.0 * sorted[sorted.size() / 2];
  std::vector<Eigen::Vector2d> kept;
  for (std::size_t k = 0; k < outline.size(); ++k) {
    if (off[k] <= limit) kept.push_back(outline[k]);
  }
  if (kept.size() < outline.size() && kept.size() >= std::size_t(kSectors * 8 / 10))
    circle = fit_circle(kept);
  return circle;
}

// The rim's inner radius from the sectors' occupancy per radius (steps of `step` from `centre`):
// the run of well-occupied radii at the outline, no wider than max_rim_width, with a hole inside
// it. Nullopt when the region is no ring.
std::optional<double> rim_inner_radius(const std::vector<Eigen::Vector2d>& q, const Eigen::Vector2d& centre,
                                       double R_out, double step, const RingParams& params) {
  std::vector<std::uint8_t> hit(std::size_t(kRadii) * kSectors, 0);
  for (const auto& p : q) {
    const Eigen::Vector2d d = p - centre;
    const int k = int(d.norm() / step);
    if (k < kRadii) hit[std::size_t(k) * kSectors + std::size_t(sector_of(d))] = 1;
  }
  std::array<double, kRadii> occupancy{};
  for (int k = 0; k < kRadii; ++k) {
    int count = 0;
    for (int s = 0; s < kSectors; ++s) count += hit[std::size_t(k) * kSectors + std::size_t(s)];
    occupancy[std::size_t(k)] = double(count) / kSectors;
  }
  int outer = kRadii - 1;
  while (outer >= 0 && occupancy[std::size_t(outer)] < params.min_rim_occupancy) --outer;
  if (outer < 0) return std::nullopt;
  int inner = outer;
  while (inner > 0 && occupancy[std::size_t(inner - 1)] >= params.min_rim_occupancy) --inner;
  const double r_in = inner * step;
  if (R_out - r_in > params.max_rim_width * R_out) return std::nullopt;
  const int hole_from = int(0.3 * R_out / step), hole_to = inner - 1;  // the run's neighbour is its edge
  if (hole_to - hole_from < 2) return std::nullopt;
  double hole = 0.0;
  for (int k = hole_from; k < hole_to; ++k) hole += occupancy[std::size_t(k)];
  if (hole / double(hole_to - hole_from) > params.max_hole_occupancy) return std::nullopt;
  return r_in;
}

// The plane frame a region's points are projected into: origin o on the plane, axes X (its
// major direction) and Y, normal n towards the camera.
struct PlaneFrame {
  Eigen::Vector3d n, X, Y, o;
};

// The torus of the rim's pixels. Seen from the front, the tube's pixels spread evenly over the
// band [R - r, R + r]: R is their mean distance from the centre, r sqrt(3) times its standard
// deviation.
std::optional<Primitive> rim_torus(const cloud::Cloud& cloud, const PlaneRegion& region,
                                   const std::vector<Eigen::Vector2d>& q, const Eigen::Vector2d& centre,
                                   const PlaneFrame& f, double r_in, double R_out, double step,
                                   const RingParams& params) {
  std::vector<std::uint32_t> rim;
  std::array<std::uint8_t, kSectors> covered{};
  double offset = 0.0, sum = 0.0, sum_sq = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const Eigen::Vector2d d = q[k] - centre;
    const double rho = d.norm();
    if (rho < r_in - 0.5 * step || rho > R_out + step) continue;
    rim.push_back(region.pixels[k]);
    covered[std::size_t(sector_of(d))] = 1;
    const auto& p = cloud.points[region.pixels[k]];
    offset += f.n.dot(Eigen::Vector3d(p.x, p.y, p.z) - f.o);
    sum += rho, sum_sq += rho * rho;
  }
  if (rim.size() < std::size_t(params.min_rim_pixels)) return std::nullopt;
  const double count = double(rim.size());
  offset /= count;
  const double major = sum / count;
  const double minor = std::sqrt(3.0 * std::max(0.0, sum_sq / count - major * major));
  if (!(minor > 0.0)) return std::nullopt;
  const Eigen::Vector3d c = f.o + centre.x() * f.X + centre.y() * f.Y + (offset - M_PI * minor / 4.0) * f.n;
  Primitive t;
  t.type = Primitive::Type::Torus;
  t.parameters = {c.x(), c.y(), c.z(), f.n.x(), f.n.y(), f.n.z(), major, minor};
  t.pose = geometry::Pose3(geometry::rotation_from_z_and_x_hint(f.n, f.X), c);
  t.extents = Eigen::Vector3d::Constant(2.0 * (major + minor));
  t.extents.z() = 2.0 * minor;
  double residual = 0.0;
  for (auto i : rim) {
    const auto& p = cloud.points[i];
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - c;
    const double h = f.n.dot(d), rho = (d - h * f.n).norm();
    residual += std::abs(std::hypot(rho - major, h) - minor);
  }
  t.fit_residual = residual / double(rim.size());
  int sectors = 0;
  for (auto s : covered) sectors += s;
  t.circular = double(sectors) / kSectors;
  t.inlier_count = std::uint32_t(rim.size());
  t.pixels = std::move(rim);
  return t;
}

}  // namespace

std::optional<Primitive> describe_ring(const cloud::Cloud& cloud, const PlaneRegion& region,
                                       const RingParams& params) {
  if (region.pixels.size() < std::size_t(params.min_rim_pixels)) return std::nullopt;
  PlaneFrame f;
  f.n = region.normal.normalized();  // towards the camera
  f.X = (region.major - region.major.dot(f.n) * f.n).normalized();
  f.Y = f.n.cross(f.X);
  f.o = region.centroid - (f.n.dot(region.centroid) + region.d) * f.n;
  std::vector<Eigen::Vector2d> q;
  q.reserve(region.pixels.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (auto i : region.pixels) {
    const auto& p = cloud.points[i];
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - f.o;
    q.emplace_back(f.X.dot(d), f.Y.dot(d));
    mean += q.back();
  }
  mean /= double(q.size());
  const std::optional<Circle> circle = outline_circle(q, mean);
  if (!circle) return std::nullopt;
  const Eigen::Vector2d centre = circle->centre;
  const double R_out = circle->radius;
  if (circle->rms > params.max_outline_rms * R_out) return std::nullopt;
  const double step = 1.05 * R_out / kRadii;
  const std::optional<double> r_in = rim_inner_radius(q, centre, R_out, step, params);
  if (!r_in) return std::nullopt;
  return rim_torus(cloud, region, q, centre, f, *r_in, R_out, step, params);
}

}  // namespace afford::perception::detail
