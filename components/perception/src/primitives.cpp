#include "afford/perception/primitives.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "afford/perception/surface_geometry.hpp"
#include "point_sums.hpp"
#include "rings.hpp"

namespace afford::perception {
namespace {

Eigen::Vector3d at(const cloud::Cloud& c, std::uint32_t i) {
  const auto& p = c.points[i];
  return {p.x, p.y, p.z};
}

double sigma(const DescriptionParams& p, double z) { return p.sigma_1m * z * z; }

// Pixel footprint [m^2] of a point seen along its ray with surface normal n: the pixel's
// (z / f)^2 stretched by 1 / |cos| of the incidence (capped at 5, i.e. 78 degrees).
double footprint(const Eigen::Vector3d& x, const Eigen::Vector3d& n, double focal) {
  const double pixel = x.z() / focal;
  const double norm = x.norm();
  return pixel * pixel * norm / std::max(0.2 * norm, std::abs(n.dot(x)));
}

// planar: share of the inliers within 2 sigma(z) of their least-squares plane (header). On a
// fixed sample of at most 4000 inliers: a share estimated from 4000 draws is good to +-0.8 %.
double planar_score(const cloud::Cloud& c, const std::vector<std::uint32_t>& pixels,
                    const DescriptionParams& params) {
  if (pixels.size() < 3) return 0.0;
  const std::size_t step = std::max<std::size_t>(1, pixels.size() / 4000);
  detail::PointSums sums;
  for (std::size_t k = 0; k < pixels.size(); k += step) {
    const auto& p = c.points[pixels[k]];
    sums.add(p.x, p.y, p.z);
  }
  Eigen::Vector3d n;
  double d, mse;
  sums.fit_plane(n, d, mse);
  std::size_t within = 0, total = 0;
  for (std::size_t k = 0; k < pixels.size(); k += step, ++total) {
    const auto x = at(c, pixels[k]);
    within += std::abs(n.dot(x) + d) <= 2.0 * sigma(params, x.z());
  }
  return double(within) / double(total);
}

// Whether the plane's boundary at contour pixel (u, v) is not a free edge where the surface
// ends, but an occlusion or view boundary. Marching up to kMarch pixels outwards in each of the 4
// directions that leave the region, the first valid point off the plane's extension decides: one
// clearly in front of the extension along its ray (by kMargin) is an occluder — or a surface
// meeting the plane in a concave corner — and the plane may go on behind it; one behind it, and
// beneath the plane by kMargin measured along its normal, means the plane ends in a free (convex)
// edge there. Points on the extension (pixels the segmentation left out, the same floor beyond a
// gap) are passed over. No decision in any direction (image border, no measurement, only more of
// the plane) is the edge of the view.
// Beneath the plane, not only behind it along the ray: seen at a grazing angle (a floor 4 m
// away), the plane's extension along a ray moves by metres for a degree of fitting error, so more
// of the same floor lies far "behind" it while it stays within the noise of the plane itself.
// kMargin: 3 sigma of the depth noise at the point's depth, at least 1 cm.
constexpr int kMarch = 12;  // [px]: ~2 cm at 1 m with a Kinect-class camera
bool occluded_at(const cloud::Cloud& c, const cv::Mat& mask, int u0, int v0, int mu, int mv,
                 const Eigen::Vector3d& n, const Eigen::Vector3d& o, const DescriptionParams& params) {
  const int w = int(c.points.width), h = int(c.points.height);
  bool free_edge = false;
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    if (mask.at<std::uint8_t>(mv + dv[k], mu + du[k]) != 0) continue;  // this direction stays in the region
    for (int step = 1; step <= kMarch; ++step) {
      const int u = u0 + du[k] * step, v = v0 + dv[k] * step;
      if (u < 0 || v < 0 || u >= w || v >= h) break;
      const int lu = mu + du[k] * step, lv = mv + dv[k] * step;
      if (lu >= 0 && lv >= 0 && lu < mask.cols && lv < mask.rows && mask.at<std::uint8_t>(lv, lu) != 0)
        continue;
      const Eigen::Vector3d x = at(c, std::uint32_t(v) * std::uint32_t(w) + std::uint32_t(u));
      if (!x.allFinite() || x.norm() < 1e-6) continue;
      const Eigen::Vector3d ray = x.normalized();
      const double facing = n.dot(ray);
      if (std::abs(facing) < 1e-6) continue;
      const double t = n.dot(o) / facing;  // the plane's extension along the ray
      if (t <= 0.0) continue;
      const double margin = std::max(0.01, 3.0 * sigma(params, x.z()));
      if (x.norm() < t - margin) return true;  // in front: occluded
      // Beneath: on the plane's far side from the camera (at the origin), by the margin.
      const double beneath = (n.dot(o) > 0.0 ? 1.0 : -1.0) * (n.dot(x) - n.dot(o));
      if (x.norm() > t + margin && beneath > margin) {
        free_edge = true;  // behind and beneath: the plane ends here
        break;
      }
    }
  }
  return !free_edge;
}

// Outer boundary of a pixel set (largest external contour), its pixels' points projected onto
// the plane, simplified in plane coordinates; counter-clockwise about the plane's z axis. With
// `occluded`: per boundary edge (from vertex i to i + 1) whether most of its contour pixels are
// occlusion or view boundaries (occluded_at).
std::vector<Eigen::Vector3d> plane_boundary(const cloud::Cloud& c, const std::vector<std::uint32_t>& pixels,
                                            const geometry::Pose3& X_CP, const DescriptionParams& params,
                                            double& hull_quotient, std::vector<std::uint8_t>& occluded) {
  const double tolerance = params.boundary_tolerance;
  hull_quotient = 0.0;
  occluded.clear();
  const std::uint32_t w = c.points.width;
  std::uint32_t u0 = w, v0 = c.points.height, u1 = 0, v1 = 0;
  for (auto i : pixels) {
    u0 = std::min(u0, i % w), u1 = std::max(u1, i % w);
    v0 = std::min(v0, i / w), v1 = std::max(v1, i / w);
  }
  // One pixel of margin so that contours never touch the image border.
  cv::Mat mask = cv::Mat::zeros(int(v1 - v0 + 3), int(u1 - u0 + 3), CV_8U);
  for (auto i : pixels) mask.at<std::uint8_t>(int(i / w - v0 + 1), int(i % w - u0 + 1)) = 255;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return {};
  const auto& outer = *std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  const geometry::Pose3 X_PC = X_CP.inverse();
  const Eigen::Vector3d n = X_CP.rotation_matrix().col(2), o = X_CP.translation();
  std::vector<cv::Point2f> plane_points;
  std::vector<std::uint8_t> point_occluded;
  plane_points.reserve(outer.size());
  for (const auto& q : outer) {
    const std::uint32_t pixel = std::uint32_t(q.y - 1 + int(v0)) * w + std::uint32_t(q.x - 1 + int(u0));
    const Eigen::Vector3d x_P = X_PC * at(c, pixel);
    if (!x_P.allFinite()) continue;
    plane_points.emplace_back(float(x_P.x()), float(x_P.y()));
    point_occluded.push_back(
        occluded_at(c, mask, q.x - 1 + int(u0), q.y - 1 + int(v0), q.x, q.y, n, o, params));
  }
  if (plane_points.size() < 3) return {};
  std::vector<cv::Point2f> simplified;
  cv::approxPolyDP(plane_points, simplified, tolerance, true);
  if (simplified.size() < 3) return {};
  // approxPolyDP keeps a subset of the points in order: find each vertex's index to know which
  // contour pixels an edge stands for.
  // It may start anywhere on the closed contour.
  std::vector<std::size_t> index;
  const auto first = std::find(plane_points.begin(), plane_points.end(), simplified[0]);
  if (first != plane_points.end()) {
    const std::size_t start = std::size_t(first - plane_points.begin());
    for (std::size_t k = 0, step = 0; k < simplified.size() && step < plane_points.size(); ++step) {
      const std::size_t j = (start + step) % plane_points.size();
      if (plane_points[j] == simplified[k]) index.push_back(j), ++k;
    }
  }
  const bool have_index = index.size() == simplified.size();
  std::vector<std::uint8_t> edge_occluded(simplified.size(), 0);
  if (have_index) {
    for (std::size_t k = 0; k < simplified.size(); ++k) {
      const std::size_t a = index[k], b = index[(k + 1) % index.size()];
      std::size_t total = 0, hidden = 0;
      for (std::size_t j = a; j != b; j = (j + 1) % plane_points.size()) ++total, hidden += point_occluded[j];
      edge_occluded[k] = 2 * hidden > total;
    }
  }
  if (cv::contourArea(simplified, true) < 0.0) {
    // Reversed, edge k (k -> k + 1) becomes the edge from the new vertex m - 2 - k to m - 1 - k.
    std::reverse(simplified.begin(), simplified.end());
    std::vector<std::uint8_t> reversed(edge_occluded.size());
    const std::size_t m = edge_occluded.size();
    for (std::size_t k = 0; k < m; ++k) reversed[(2 * m - 2 - k) % m] = edge_occluded[k];
    edge_occluded = reversed;
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(plane_points, hull);
  const double area = cv::contourArea(hull), perimeter = cv::arcLength(hull, true);
  if (perimeter > 0.0) hull_quotient = 4.0 * M_PI * area / (perimeter * perimeter);
  std::vector<Eigen::Vector3d> boundary;
  boundary.reserve(simplified.size());
  for (const auto& q : simplified) boundary.push_back(X_CP * Eigen::Vector3d(q.x, q.y, 0.0));
  occluded = edge_occluded;
  return boundary;
}

Primitive describe_plane(const cloud::Cloud& c, const PlaneRegion& region, const DescriptionParams& params,
                         double focal) {
  Primitive p;
  p.type = Primitive::Type::Plane;
  p.parameters = {region.normal.x(), region.normal.y(), region.normal.z(), region.d};
  // In-plane principal directions of the inliers.
  Eigen::Vector3d major = region.major, centroid = region.centroid;
  if (!region.moments) {
    detail::PointSums sums;
    for (auto i : region.pixels) {
      const auto x = at(c, i);
      sums.add(x.x(), x.y(), x.z());
    }
    major = sums.principal().eigenvectors().col(2);
    centroid = sums.centroid();
  }
  // The origin on the plane itself.
  const Eigen::Vector3d origin = centroid - (region.normal.dot(centroid) + region.d) * region.normal;
  p.pose = geometry::Pose3(geometry::rotation_from_z_and_x_hint(region.normal, major), origin);
  double quotient = 0.0;
  p.boundary = plane_boundary(c, region.pixels, p.pose, params, quotient, p.boundary_occluded);
  const geometry::Pose3 X_PC = p.pose.inverse();
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& b : p.boundary) {
    const Eigen::Vector3d b_P = X_PC * b;
    lo = lo.cwiseMin(b_P.head<2>());
    hi = hi.cwiseMax(b_P.head<2>());
  }
  if (!p.boundary.empty()) p.extents = Eigen::Vector3d(hi.x() - lo.x(), hi.y() - lo.y(), 0.0);
  // Area and mean residual over at most ~8192 evenly strided inliers, scaled to all of them. The
  // pixels are in row-major order, so the stride samples the plane like a Riemann sum: the
  // footprint varies smoothly over a plane (with depth and incidence), and the residual's mean
  // over 8192 draws of the depth noise is good to ~1 % of the noise.
  const std::size_t count = region.pixels.size();
  const std::size_t stride = std::max<std::size_t>(1, count / 8192);
  double area = 0.0, residual = 0.0;
  std::size_t taken = 0;
  for (std::size_t k = 0; k < count; k += stride, ++taken) {
    const auto x = at(c, region.pixels[k]);
    area += footprint(x, region.normal, focal);
    residual += std::abs(region.normal.dot(x) + region.d);
  }
  p.area = taken == 0 ? 0.0 : area * double(count) / double(taken);
  p.fit_residual = taken == 0 ? 0.0 : residual / double(taken);
  p.planar = planar_score(c, region.pixels, params);
  constexpr double kSquare = M_PI / 4.0;
  p.circular = std::clamp((quotient - kSquare) / (1.0 - kSquare), 0.0, 1.0);
  p.inlier_count = std::uint32_t(region.pixels.size());
  p.pixels = region.pixels;
  return p;
}

Primitive describe_curved(const cloud::Cloud& c, const CurvedPrimitive& curved,
                          const DescriptionParams& params, double focal) {
  Primitive p;
  p.pixels = curved.pixels;
  p.inlier_count = std::uint32_t(curved.pixels.size());
  p.planar = planar_score(c, curved.pixels, params);
  const double r = curved.radius;
  double residual = 0.0, area = 0.0;
  std::size_t within = 0;
  if (curved.type == CurvedPrimitive::Type::Cylinder) {
    p.type = Primitive::Type::Cylinder;
    const Eigen::Vector3d a = curved.axis.normalized();
    double t0 = 1e9, t1 = -1e9;
    for (auto i : curved.pixels) {
      const auto x = at(c, i);
      const double t = a.dot(x - curved.point);
      t0 = std::min(t0, t), t1 = std::max(t1, t);
      const Eigen::Vector3d radial = (x - curved.point) - t * a;
      const double dist = std::abs(radial.norm() - r);
      residual += dist;
      within += dist <= std::max(2.0 * sigma(params, x.z()), 0.003);
      area += footprint(x, radial.normalized(), focal);
    }
    const double length = curved.pixels.empty() ? 0.0 : t1 - t0;
    const Eigen::Vector3d origin = curved.point + 0.5 * (t0 + t1) * a;
    // x from the axis towards the camera (at the origin of C).
    p.pose = geometry::Pose3(geometry::rotation_from_z_and_x_hint(a, -origin), origin);
    p.extents = Eigen::Vector3d(2 * r, 2 * r, length);
    p.parameters = {origin.x(), origin.y(), origin.z(), a.x(), a.y(), a.z(), r};
    p.cylindrical = curved.pixels.empty() ? 0.0 : double(within) / double(curved.pixels.size());
    p.circular = std::clamp(2.0 - length / (2.0 * r), 0.0, 1.0);
  } else {
    p.type = Primitive::Type::Sphere;
    for (auto i : curved.pixels) {
      const auto x = at(c, i);
      const double dist = std::abs((x - curved.point).norm() - r);
      residual += dist;
      within += dist <= std::max(2.0 * sigma(params, x.z()), 0.003);
      area += footprint(x, (x - curved.point).normalized(), focal);
    }
    p.pose = geometry::Pose3(
        geometry::rotation_from_z_and_x_hint(-Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()),
        curved.point);
    p.extents = Eigen::Vector3d::Constant(2 * r);
    p.parameters = {curved.point.x(), curved.point.y(), curved.point.z(), r};
    p.spherical = curved.pixels.empty() ? 0.0 : double(within) / double(curved.pixels.size());
    p.circular = 1.0;
  }
  p.area = area;
  p.fit_residual = curved.pixels.empty() ? 0.0 : residual / double(curved.pixels.size());
  return p;
}

}  // namespace

void describe_primitives(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                         const std::vector<CurvedPrimitive>& curved, const DescriptionParams& params,
                         std::vector<Primitive>& out) {
  out.clear();
  const double focal = focal_length_of(cloud, params.focal_length);
  for (const auto& region : planes.planes) {
    if (region.veil) continue;
    if (region.plate) {
      if (auto ring = detail::describe_ring(cloud, region)) {
        // The tube's pixels seen along their rays, each with its footprint on the ring's plane.
        const Eigen::Vector3d n = ring->normal();
        for (auto i : ring->pixels) ring->area += footprint(at(cloud, i), n, focal);
        ring->planar = planar_score(cloud, ring->pixels, params);
        out.push_back(std::move(*ring));
        continue;
      }
    }
    out.push_back(describe_plane(cloud, region, params, focal));
  }
  for (const auto& c : curved) out.push_back(describe_curved(cloud, c, params, focal));
  for (std::size_t i = 0; i < out.size(); ++i) out[i].id = std::uint32_t(i + 1);
}

const char* to_string(UpSource source) {
  switch (source) {
    case UpSource::Imu:
      return "imu";
    case UpSource::Configured:
      return "configured";
    case UpSource::SupportPlane:
      return "support_plane";
    case UpSource::None:
      return "none";
  }
  return "?";
}

UpSource choose_up(const std::optional<Eigen::Vector3d>& accelerometer_C,
                   const std::optional<Eigen::Vector3d>& configured_W, const geometry::Pose3& X_WC,
                   const std::vector<Primitive>& primitives_C, Eigen::Vector3d& up_C) {
  if (accelerometer_C && accelerometer_C->allFinite() && accelerometer_C->norm() > 1e-6) {
    up_C = accelerometer_C->normalized();
    return UpSource::Imu;
  }
  if (configured_W && configured_W->allFinite() && configured_W->norm() > 1e-9) {
    up_C = X_WC.rotation().conjugate() * configured_W->normalized();
    return UpSource::Configured;
  }
  const Primitive* best = nullptr;
  const double cos60 = 0.5;
  for (const auto& p : primitives_C) {
    if (p.type != Primitive::Type::Plane) continue;
    if (p.normal().dot(-Eigen::Vector3d::UnitY()) < cos60) continue;
    if (best == nullptr || p.area > best->area) best = &p;
  }
  if (best != nullptr) {
    up_C = best->normal();
    return UpSource::SupportPlane;
  }
  up_C = -Eigen::Vector3d::UnitY();
  return UpSource::None;
}

void finalize_primitives(std::vector<Primitive>& primitives, const Eigen::Vector3d& up_C,
                         const geometry::Pose3& X_WC) {
  const Eigen::Vector3d u = up_C.normalized();
  for (auto& p : primitives) {
    p.up = u;
    if (p.type == Primitive::Type::Cylinder) {
      Eigen::Vector3d a = p.normal();
      if (a.dot(u) < 0.0) {
        a = -a;
        p.pose = geometry::Pose3(geometry::rotation_from_z_and_x_hint(a, p.pose.rotation_matrix().col(0)),
                                 p.pose.translation());
        p.parameters[3] = a.x(), p.parameters[4] = a.y(), p.parameters[5] = a.z();
      }
    } else if (p.type == Primitive::Type::Sphere) {
      p.pose = geometry::Pose3(geometry::rotation_from_z_and_x_hint(u, -p.pose.translation()),
                               p.pose.translation());
    }
    // Into the world frame.
    p.pose = X_WC * p.pose;
    for (auto& b : p.boundary) b = X_WC * b;
    p.up = X_WC.rotation() * p.up;
    const Eigen::Matrix3d R = X_WC.rotation_matrix();
    if (p.type == Primitive::Type::Plane) {
      const Eigen::Vector3d n = R * Eigen::Vector3d(p.parameters[0], p.parameters[1], p.parameters[2]);
      p.parameters = {n.x(), n.y(), n.z(), -n.dot(p.pose.translation())};
    } else {
      const Eigen::Vector3d c = X_WC * Eigen::Vector3d(p.parameters[0], p.parameters[1], p.parameters[2]);
      p.parameters[0] = c.x(), p.parameters[1] = c.y(), p.parameters[2] = c.z();
      if (p.type == Primitive::Type::Cylinder || p.type == Primitive::Type::Torus) {
        const Eigen::Vector3d a = R * Eigen::Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]);
        p.parameters[3] = a.x(), p.parameters[4] = a.y(), p.parameters[5] = a.z();
      }
    }
  }
}

}  // namespace afford::perception
