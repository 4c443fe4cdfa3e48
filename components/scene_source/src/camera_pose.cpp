#include "afford/scene_source/camera_pose.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "afford/common/error.hpp"

namespace afford::scene_source {
namespace {

constexpr double kDegree = M_PI / 180.0;
// At most this many points take part: enough for a plane of 2 % to hold 800 of them.
constexpr std::size_t kMaxSamples = 40000;
// Normals within this angle are one direction; this many candidate directions are scored.
constexpr double kClusterAngle = 10.0 * kDegree;
constexpr std::size_t kCandidates = 400;
// The height histogram's bins and a peak's half width [m]: a far floor's depth quantization
// (8 cm along the ray at 5 m for a Kinect), seen at a grazing 15-30 degrees, spreads its heights
// over about +-2 cm.
constexpr double kBin = 0.01, kPeakHalfWidth = 0.03;
constexpr double kMinRange = 0.1, kMaxRange = 20.0;  // what a depth camera measures [m]
// Local normals over 2 x 5 pixels or more (see sample_points).
constexpr std::size_t kNormalStep = 5;
// A camera nearer than this to the surface it stands over sees too little of it to tell: a plane
// that close passes (nearly) through the camera, which sees it edge-on.
constexpr double kMinHeight = 0.2;

double read_coordinate(const std::uint8_t* at, std::uint8_t datatype) {
  if (datatype == std::uint8_t(cloud::Datatype::Float64)) {
    double v;
    std::memcpy(&v, at, sizeof v);
    return v;
  }
  float v;
  std::memcpy(&v, at, sizeof v);
  return v;
}

// Valid points of `cloud`, evenly thinned to at most kMaxSamples, in scan order, with their
// surface normals where the cloud is organized (NaN elsewhere and for unorganized clouds).
struct Samples {
  std::vector<Eigen::Vector3d> points, normals;
};

Samples sample_points(const cloud::CloudMessage& cloud) {
  cloud::validate(cloud);
  const auto* fx = cloud.find_field("x");
  const auto* fy = cloud.find_field("y");
  const auto* fz = cloud.find_field("z");
  const std::size_t n = cloud.point_count();
  const auto at = [&](std::size_t row, std::size_t column) {
    const std::uint8_t* p = cloud.data.data() + row * cloud.row_step + column * cloud.point_step;
    return Eigen::Vector3d(read_coordinate(p + fx->offset, fx->datatype),
                           read_coordinate(p + fy->offset, fy->datatype),
                           read_coordinate(p + fz->offset, fz->datatype));
  };
  const auto point = [&](std::size_t i) { return at(i / cloud.width, i % cloud.width); };
  const auto usable = [](const Eigen::Vector3d& p) {
    const double r = p.norm();
    return p.allFinite() && r > kMinRange && r < kMaxRange;
  };
  // The normal at an organized pixel from its neighbours kNormalStep pixels away, when all four
  // are valid and on the same surface (no jump beyond 30 % of the range: a floor seen at a
  // grazing angle recedes fast from row to row).
  const bool organized = cloud.height > 1;
  const auto normal = [&](std::size_t i, const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const Eigen::Vector3d none = Eigen::Vector3d::Constant(std::nan(""));
    const std::size_t r = i / cloud.width, c = i % cloud.width;
    // Far away the neighbours must be farther apart than the depth quantization (a Kinect's step
    // grows as z^2: 11 cm at 6 m, where 5 pixels span 6 cm): two pixels per metre of depth more.
    const std::size_t step = kNormalStep + std::size_t(2.0 * p.z());
    if (!organized || r < step || c < step || r + step >= cloud.height || c + step >= cloud.width)
      return none;
    const Eigen::Vector3d left = at(r, c - step), right = at(r, c + step);
    const Eigen::Vector3d up = at(r - step, c), down = at(r + step, c);
    for (const auto* q : {&left, &right, &up, &down}) {
      if (!usable(*q) || (*q - p).norm() > 0.3 * p.norm() + 0.02) return none;
    }
    Eigen::Vector3d m = (right - left).cross(down - up);
    if (m.norm() < 1e-12) return none;
    m.normalize();
    return m.dot(p) > 0 ? Eigen::Vector3d(-m) : m;  // toward the camera
  };
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) valid += usable(point(i)) ? 1 : 0;
  const std::size_t stride = std::max<std::size_t>(1, (valid + kMaxSamples - 1) / kMaxSamples);
  Samples out;
  out.points.reserve(std::min(valid, kMaxSamples));
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = point(i);
    if (!usable(p)) continue;
    if (k++ % stride != 0) continue;
    out.points.push_back(p);
    out.normals.push_back(normal(i, p));
  }
  return out;
}

}  // namespace

void validate(const CameraPoseEstimation& p) {
  const auto check = [](bool ok, const std::string& what) {
    require_input(ok, "camera pose estimation: " + what);
  };
  check(std::isfinite(p.support_height) && std::abs(p.support_height) < 100.0,
        "support_height " + std::to_string(p.support_height) + " m is not a height within 100 m");
  check(p.max_tilt > 0.0 && p.max_tilt < 90.0,
        "max_tilt " + std::to_string(p.max_tilt) + " must be in (0, 90) degrees");
  check(p.imu_max_angle > 0.0 && p.imu_max_angle < 90.0,
        "imu_max_angle " + std::to_string(p.imu_max_angle) + " must be in (0, 90) degrees");
  check(p.inlier_distance > 0.0 && p.inlier_distance < 1.0 && p.inlier_distance_z2 >= 0.0 &&
            p.inlier_distance_z2 < 1.0,
        "inlier_distance must be in (0, 1) m and inlier_distance_z2 in [0, 1)");
  check(p.min_fraction > 0.0 && p.min_fraction < 1.0,
        "min_fraction " + std::to_string(p.min_fraction) + " must be in (0, 1)");
  check(std::isfinite(p.table_height) && p.table_height >= 0.0 && p.table_height < 3.0 &&
            std::isfinite(p.table_camera_height) && p.table_camera_height >= 0.0 &&
            p.table_camera_height < 3.0,
        "table_height and table_camera_height must be in [0, 3) m");
  check(p.lower_plane_fraction > 0.0 && p.lower_plane_fraction <= 1.0,
        "lower_plane_fraction " + std::to_string(p.lower_plane_fraction) + " must be in (0, 1]");
}

geometry::Pose3 camera_pose_above_plane(const Eigen::Vector3d& n_C, double d, double support_height) {
  const Eigen::Vector3d u = n_C.normalized();
  // World x: the optical axis laid onto the plane; looking straight down, the image's up (-y).
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ() - u.z() * u;
  if (forward.norm() < 1e-3) forward = -Eigen::Vector3d::UnitY() - (-u.y()) * u;
  forward.normalize();
  Eigen::Matrix3d R_CW;  // the world's axes in the camera frame, as columns
  R_CW.col(0) = forward;
  R_CW.col(1) = u.cross(forward);
  R_CW.col(2) = u;
  return geometry::Pose3(Eigen::Matrix3d(R_CW.transpose()), Eigen::Vector3d(0.0, 0.0, d + support_height));
}

std::string CameraPoseEstimate::describe() const {
  char text[200];
  const double pitch = std::asin(std::clamp(-up_C.z(), -1.0, 1.0)) / kDegree;
  std::snprintf(text, sizeof(text),
                "up from the %s, support plane %.0f %% of the surface seen, camera %.2f m above it, pitched "
                "%.0f deg %s",
                up_from.c_str(), 100.0 * fraction, height, std::abs(pitch), pitch >= 0 ? "down" : "up");
  std::string out = text;
  if (table) {
    std::snprintf(text, sizeof(text),
                  "; taken for a table top at %.2f m (the only level surface, the camera less than a table's "
                  "reach above it; --support-height 0 if it is the floor)",
                  support_height);
    out += text;
  } else if (support_height != 0.0) {
    std::snprintf(text, sizeof(text), "; the plane at %.2f m", support_height);
    out += text;
  }
  return out;
}

namespace {

// 1. Up: the normal direction shared by the most surface. Candidates are the facing points' own
// normals, each scored by the weight of normals within kClusterAngle; the winner's cluster mean
// is the direction.
Eigen::Vector3d vote_up(const Samples& s, const std::vector<double>& weight,
                        const std::vector<std::size_t>& facing, const Eigen::Vector3d& prior,
                        double cos_cluster) {
  Eigen::Vector3d up = prior;
  const std::size_t stride = std::max<std::size_t>(1, facing.size() / kCandidates);
  double best = -1.0;
  for (std::size_t k = 0; k < facing.size(); k += stride) {
    const Eigen::Vector3d& c = s.normals[facing[k]];
    double score = 0.0;
    for (std::size_t i : facing) score += s.normals[i].dot(c) >= cos_cluster ? weight[i] : 0.0;
    if (score > best) best = score, up = c;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i : facing) {
    if (s.normals[i].dot(up) >= cos_cluster) mean += weight[i] * s.normals[i];
  }
  return mean.normalized();
}

// 2. Height: the planes perpendicular to up are peaks of the camera's height above each such
// point, h = -up . p. Of the peaks with at least lower_plane_fraction of the largest's surface,
// the highest h is the lowest plane: the floor rather than a table top when both are in view.
// `one_level`: whether the peaks found lie within 10 cm (one plane's noise), not a table top
// above a floor.
std::optional<double> lowest_plane_height(const Samples& s, const std::vector<double>& weight,
                                          const std::vector<std::size_t>& facing, const Eigen::Vector3d& up,
                                          double cos_cluster, const CameraPoseEstimation& params,
                                          bool& one_level) {
  std::vector<double> bins(std::size_t(kMaxRange / kBin) + 1, 0.0);
  for (std::size_t i : facing) {
    const double h = -up.dot(s.points[i]);
    if (s.normals[i].dot(up) >= cos_cluster && h > kMinHeight && h < kMaxRange)
      bins[std::size_t(h / kBin)] += weight[i];
  }
  const int half = int(std::lround(kPeakHalfWidth / kBin));
  std::vector<double> windowed(bins.size(), 0.0);
  for (int b = 0; b < int(bins.size()); ++b) {
    for (int k = std::max(0, b - half); k <= std::min(int(bins.size()) - 1, b + half); ++k)
      windowed[b] += bins[k];
  }
  const double largest = *std::max_element(windowed.begin(), windowed.end());
  if (largest < params.min_fraction) return std::nullopt;
  int peak = -1, first_peak = -1;
  for (int b = 0; b < int(windowed.size()); ++b) {
    const bool local_max = (b == 0 || windowed[b] >= windowed[b - 1]) &&
                           (b + 1 == int(windowed.size()) || windowed[b] > windowed[b + 1]);
    if (local_max && windowed[b] >= std::max(params.min_fraction, params.lower_plane_fraction * largest)) {
      peak = b;
      if (first_peak < 0) first_peak = b;
    }
  }
  one_level = (peak - first_peak) * kBin < 0.1;
  return (peak + 0.5) * kBin;
}

// 3. The plane n.p + d = 0 by least squares (PCA) over the points of the peak at h_peak, within
// the depth-dependent inlier distance of it; `mass` receives their share of the surface.
std::optional<Eigen::Vector4d> support_plane(const Samples& s, const std::vector<double>& weight,
                                             const std::vector<std::size_t>& facing,
                                             const Eigen::Vector3d& up, double h_peak, double cos_cluster,
                                             const CameraPoseEstimation& params, double& mass) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  mass = 0.0;
  std::vector<std::size_t> members;
  for (std::size_t i : facing) {
    const double tolerance = params.inlier_distance + params.inlier_distance_z2 * s.points[i].squaredNorm();
    if (s.normals[i].dot(up) >= cos_cluster &&
        std::abs(-up.dot(s.points[i]) - h_peak) < std::max(tolerance, kPeakHalfWidth)) {
      members.push_back(i);
      mean += s.points[i];
      mass += weight[i];
    }
  }
  if (members.size() < 3) return std::nullopt;
  mean /= double(members.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i : members) scatter += (s.points[i] - mean) * (s.points[i] - mean).transpose();
  Eigen::Vector3d n =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0).normalized();
  if (n.dot(up) < 0) n = -n;
  if (n.dot(up) < cos_cluster) n = up;  // a degenerate spread (a strip): keep the voted direction
  Eigen::Vector4d plane;
  plane << n, -n.dot(mean);
  return plane;
}

}  // namespace

std::optional<CameraPoseEstimate> estimate_camera_pose(const cloud::CloudMessage& cloud,
                                                       const std::optional<Eigen::Vector3d>& accelerometer_C,
                                                       const CameraPoseEstimation& params) {
  validate(params);
  const Samples samples = sample_points(cloud);
  const std::vector<Eigen::Vector3d>& points = samples.points;
  if (points.size() < 500) return std::nullopt;
  const bool imu = accelerometer_C && accelerometer_C->allFinite() && accelerometer_C->norm() > 1e-6;
  const Eigen::Vector3d prior =
      imu ? Eigen::Vector3d(accelerometer_C->normalized()) : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
  const double cos_limit = std::cos((imu ? params.imu_max_angle : params.max_tilt) * kDegree);
  const double cos_cluster = std::cos(kClusterAngle);
  // Each point stands for the surface its pixel sees, which grows with depth squared: a floor
  // seen far away in a few rows is as large as it is, not as small as its pixel count.
  std::vector<double> weight(points.size());
  double total = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) total += (weight[i] = points[i].squaredNorm());
  for (double& w : weight) w /= total;
  // The points whose surface faces up enough to stand on.
  std::vector<std::size_t> facing;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (samples.normals[i].allFinite() && samples.normals[i].dot(prior) >= cos_limit) facing.push_back(i);
  }
  if (facing.empty()) return std::nullopt;
  // With an IMU, up is gravity's.
  const Eigen::Vector3d up = imu ? prior : vote_up(samples, weight, facing, prior, cos_cluster);
  bool one_level = false;
  const auto h_peak = lowest_plane_height(samples, weight, facing, up, cos_cluster, params, one_level);
  if (!h_peak) return std::nullopt;
  double mass = 0.0;
  const auto plane = support_plane(samples, weight, facing, up, *h_peak, cos_cluster, params, mass);
  if (!plane) return std::nullopt;
  const Eigen::Vector3d n = plane->head<3>();
  const double d = (*plane)(3);
  if (d < kMinHeight) return std::nullopt;
  CameraPoseEstimate out;
  out.up_C = imu ? prior : n;
  out.up_from = imu ? "IMU" : "support plane";
  // The camera's height along up: the plane's point straight below it is -t up, n.(-t up) + d = 0.
  out.height = d / std::max(n.dot(out.up_C), 0.5);
  out.fraction = mass;
  // A camera this low over the only level surface in view looks at a table top: the robot stands
  // on the floor below it.
  out.table = one_level && out.height < params.table_camera_height;
  out.support_height = out.table ? params.table_height : params.support_height;
  out.X_WC = camera_pose_above_plane(out.up_C, out.height, out.support_height);
  return out;
}

}  // namespace afford::scene_source
