#include "afford/perception/curved_primitives.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/console/print.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>

#include "afford/common/error.hpp"
#include "grid.hpp"
#include "point_sums.hpp"

namespace afford::perception {
namespace {

bool finite(const pcl::PointXYZRGBA& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

Eigen::Vector3f at(const cloud::Cloud& c, std::uint32_t i) {
  const auto& p = c.points[i];
  return {p.x, p.y, p.z};
}

// Normal at pixel i: the smallest principal direction of its (2 step + 1)^2 window, over the
// neighbours that are depth-continuous with it (Theta), oriented towards the camera. Differences
// of single neighbours are too noisy on a Kinect (1.5 mm noise over 6 mm baselines: ~15 deg).
bool pixel_normal(const cloud::Cloud& c, const DepthModel& model, std::uint32_t i, int step,
                  Eigen::Vector3f& n) {
  const int w = int(c.points.width), h = int(c.points.height);
  const int u = int(i % w), v = int(i / w);
  const float z = c.points[i].z;
  detail::PointSums sums;
  for (int dv = -step; dv <= step; ++dv) {
    for (int du = -step; du <= step; ++du) {
      const int uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
      const auto& p = c.points[std::size_t(vv) * w + uu];
      if (!finite(p) || !model.adjacent(z, p.z)) continue;
      sums.add(p.x, p.y, p.z);
    }
  }
  if (sums.n < (2 * step + 1) * (2 * step + 1) / 2) return false;
  n = sums.principal().eigenvectors().col(0).cast<float>();
  if (n.dot(at(c, i)) > 0.0f) n = -n;
  return true;
}

struct Fit {
  bool ok = false;
  std::vector<std::uint32_t> inliers;
  std::vector<float> coefficients;
};

// The RANSAC input of one segment: at most max_sample_points of its pixels (evenly strided) with
// their window normals, computed once for both the cylinder and the sphere attempt.
struct Sample {
  pcl::PointCloud<pcl::PointXYZ>::Ptr points{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::Normal>::Ptr normals{new pcl::PointCloud<pcl::Normal>};
  std::vector<std::uint32_t> kept;
  std::size_t stride = 1;
};

Sample make_sample(const cloud::Cloud& c, const DepthModel& depth_model,
                   const std::vector<std::uint32_t>& pixels, const CurvedPrimitiveParams& p) {
  Sample s;
  s.stride = std::max<std::size_t>(1, (pixels.size() + p.max_sample_points - 1) / p.max_sample_points);
  for (std::size_t k = 0; k < pixels.size(); k += s.stride) {
    const std::uint32_t i = pixels[k];
    Eigen::Vector3f n;
    if (!pixel_normal(c, depth_model, i, p.normal_step, n)) continue;
    s.points->push_back(pcl::PointXYZ(c.points[i].x, c.points[i].y, c.points[i].z));
    s.normals->push_back(pcl::Normal(n.x(), n.y(), n.z()));
    s.kept.push_back(i);
  }
  return s;
}

// The same from surface samples: their positions and (adaptive-bandwidth) normals.
Sample make_sample(const SurfaceGeometry& surface, const std::vector<std::uint32_t>& samples,
                   const CurvedPrimitiveParams& p) {
  Sample s;
  const std::size_t every =
      std::max<std::size_t>(1, (samples.size() + p.max_sample_points - 1) / p.max_sample_points);
  for (std::size_t k = 0; k < samples.size(); k += every) {
    const SurfacePoint& q = surface.points[samples[k]];
    s.points->push_back(pcl::PointXYZ(q.position.x(), q.position.y(), q.position.z()));
    s.normals->push_back(pcl::Normal(q.normal.x(), q.normal.y(), q.normal.z()));
    s.kept.push_back(surface.pixel(samples[k]));
  }
  s.stride = 2;  // a subsample: inliers are counted again over every pixel of the segment
  return s;
}

Fit ransac(const cloud::Cloud& c, const Sample& sample, const std::vector<std::uint32_t>& pixels, int model,
           const CurvedPrimitiveParams& p) {
  const auto& points = sample.points;
  const auto& normals = sample.normals;
  const auto& kept = sample.kept;
  const std::size_t stride = sample.stride;
  Fit fit;
  if (kept.size() < 50) return fit;
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> sac;
  sac.setOptimizeCoefficients(true);
  sac.setModelType(model);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setNormalDistanceWeight(p.normal_distance_weight);
  sac.setMaxIterations(p.max_iterations);
  sac.setDistanceThreshold(p.distance_threshold);
  sac.setRadiusLimits(p.min_radius, p.max_radius);
  sac.setInputCloud(points);
  sac.setInputNormals(normals);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(inliers, coefficients);
  if (inliers.indices.empty()) return fit;
  fit.ok = true;
  fit.coefficients = coefficients.values;
  if (stride == 1) {
    for (int k : inliers.indices) fit.inliers.push_back(kept[k]);
    return fit;
  }
  // Inliers over the whole segment: points within the band of the refined model.
  const auto& m = fit.coefficients;
  for (auto i : pixels) {
    const Eigen::Vector3d q(c.points[i].x, c.points[i].y, c.points[i].z);
    double distance;
    if (model == pcl::SACMODEL_CYLINDER && m.size() == 7) {
      const Eigen::Vector3d a = Eigen::Vector3d(m[3], m[4], m[5]).normalized();
      const Eigen::Vector3d d = q - Eigen::Vector3d(m[0], m[1], m[2]);
      distance = std::abs((d - d.dot(a) * a).norm() - m[6]);
    } else if (m.size() == 4) {
      distance = std::abs((q - Eigen::Vector3d(m[0], m[1], m[2])).norm() - m[3]);
    } else {
      continue;
    }
    if (distance <= p.distance_threshold) fit.inliers.push_back(i);
  }
  return fit;
}

// Distance of x to the primitive's surface [m].
double model_distance(const CurvedPrimitive& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = x - p.point;
  if (p.type == CurvedPrimitive::Type::Sphere) return std::abs(d.norm() - p.radius);
  return std::abs((d - d.dot(p.axis) * p.axis).norm() - p.radius);
}

// How a cylinder's inliers lie in its cross-section (the plane across its axis): their RMS
// distance to its circle, and to the best pair of lines of the cross-section (a crease: two planes
// parallel to the axis meeting at an edge, which covers one plane too). A box's edge or corner
// seen over 70-100 degrees is fitted by a 2-4 cm cylinder through the crease within the RANSAC
// band, as a can's side is; in the cross-section the two lines explain the crease to the sensor
// noise and the circle does not, while on a can the circle does and two chords of its arc leave
// the arc's sagitta on top of the noise.
struct CrossSection {
  double circle_rms = 0.0, crease_rms = 0.0;
};

CrossSection cross_section(const cloud::Cloud& c, const std::vector<std::uint32_t>& inliers,
                           const Eigen::Vector3d& point, const Eigen::Vector3d& axis, double radius) {
  CrossSection out;
  const std::size_t n = inliers.size();
  if (n < 20) return out;
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d u0 = a.unitOrthogonal(), w0 = a.cross(u0);
  std::vector<Eigen::Vector2d> q(n);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double circle = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = at(c, inliers[k]).cast<double>() - point;
    q[k] = Eigen::Vector2d(d.dot(u0), d.dot(w0));
    const double e = q[k].norm() - radius;
    circle += e * e;
    mean += q[k].normalized();
  }
  out.circle_rms = std::sqrt(circle / double(n));
  // Order by the angle about the axis, from the mean direction (the seen arc is under 360 deg).
  const double mid = std::atan2(mean.y(), mean.x());
  std::vector<std::pair<double, std::uint32_t>> order(n);
  for (std::size_t k = 0; k < n; ++k) {
    order[k] = {std::remainder(std::atan2(q[k].y(), q[k].x()) - mid, 2.0 * M_PI), std::uint32_t(k)};
  }
  std::sort(order.begin(), order.end());
  // A line's squared residuals from running sums: n times the smaller eigenvalue of the scatter.
  struct Sums {
    double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0;
    void add(const Eigen::Vector2d& p, double sign) {
      n += sign, x += sign * p.x(), y += sign * p.y();
      xx += sign * p.x() * p.x(), xy += sign * p.x() * p.y(), yy += sign * p.y() * p.y();
    }
    double sse() const {
      if (n < 2) return 0.0;
      const double mx = x / n, my = y / n;
      const double sxx = xx / n - mx * mx, syy = yy / n - my * my, sxy = xy / n - mx * my;
      const double lambda = 0.5 * (sxx + syy) - std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
      return n * std::max(0.0, lambda);
    }
  };
  Sums left, right;
  for (const auto& o : order) right.add(q[o.second], 1.0);
  const std::size_t least = std::max<std::size_t>(10, n / 10);
  double best = right.sse();  // one line
  for (std::size_t k = 0; k + least < n; ++k) {
    left.add(q[order[k].second], 1.0);
    right.add(q[order[k].second], -1.0);
    if (k + 1 >= least) best = std::min(best, left.sse() + right.sse());
  }
  out.crease_rms = std::sqrt(best / double(n));
  return out;
}

}  // namespace

bool fit_cylinder(const cloud::Cloud& cloud, const std::vector<std::uint32_t>& pixels,
                  const CurvedPrimitiveParams& params, CurvedPrimitive& out) {
  const Fit fit =
      ransac(cloud, make_sample(cloud, DepthModel(), pixels, params), pixels, pcl::SACMODEL_CYLINDER, params);
  if (!fit.ok || fit.coefficients.size() != 7) return false;
  out.type = CurvedPrimitive::Type::Cylinder;
  out.point = Eigen::Vector3d(fit.coefficients[0], fit.coefficients[1], fit.coefficients[2]);
  out.axis = Eigen::Vector3d(fit.coefficients[3], fit.coefficients[4], fit.coefficients[5]).normalized();
  out.radius = fit.coefficients[6];
  out.pixels = fit.inliers;
  return true;
}

namespace detail {

// The finder's buffers, kept from frame to frame.
struct CurvedWorkspace {
  std::vector<std::uint8_t> candidate, claimed;  // per pixel
  std::vector<std::int32_t> segment;             // per pixel, the flood's segments (no surface)
  std::vector<std::int32_t> label;               // per surface sample, its segment
  PixelLists segments, samples;                  // per segment: its pixels, its surface samples
  std::vector<std::size_t> order;
  PixelFifo queue, grow;
  std::vector<float> ratio;
  std::vector<bool> narrow;
  std::vector<std::int32_t> remap;
};

}  // namespace detail

CurvedPrimitiveFinder::CurvedPrimitiveFinder(const CurvedPrimitiveFinder& other)
    : params_(other.params_), model_(other.model_), workspace_(std::make_unique<detail::CurvedWorkspace>()) {}

CurvedPrimitiveFinder& CurvedPrimitiveFinder::operator=(const CurvedPrimitiveFinder& other) {
  params_ = other.params_;
  model_ = other.model_;
  return *this;
}

CurvedPrimitiveFinder::~CurvedPrimitiveFinder() = default;

CurvedPrimitiveFinder::CurvedPrimitiveFinder(const CurvedPrimitiveParams& params, const DepthModel& model)
    : params_(params), model_(model), workspace_(std::make_unique<detail::CurvedWorkspace>()) {
  if (params.normal_step < 1) throw InvalidInput("curved primitives: normal_step must be >= 1");
  // A segment without a cylinder is an ordinary outcome here, not an error worth PCL's console.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}

void CurvedPrimitiveFinder::narrow_planes(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                                          std::vector<bool>& narrow) const {
  narrow.assign(planes.planes.size(), false);
  for (std::size_t r = 0; r < planes.planes.size(); ++r) {
    const auto& plane = planes.planes[r];
    if (plane.pixels.empty()) {
      narrow[r] = true;
      continue;
    }
    // The in-plane minor spread: the middle principal variance.
    double variance = plane.variances(1);
    if (!plane.moments) {
      detail::PointSums sums;
      for (auto i : plane.pixels) sums.add(cloud.points[i].x, cloud.points[i].y, cloud.points[i].z);
      variance = sums.principal().eigenvalues()(1);
    }
    narrow[r] = std::sqrt(std::max(0.0, variance)) < params_.narrow_plane_width;
  }
}

void CurvedPrimitiveFinder::grow_on_surface(const cloud::Cloud& cloud, const SurfaceGeometry& surface,
                                            detail::CurvedWorkspace& ws) const {
  const auto& candidate = ws.candidate;
  auto& segments = ws.segments;
  auto& samples = ws.samples;
  // Region growing on the samples (whole-body paper II, "Surface segmentation"): normal angle,
  // curvature (surface variation), Theta (layers at most 2 apart per pixel of the sample step)
  // and the adaptive distance |delta| < w(u) of eq. 7.
  const std::size_t m = surface.points.size();
  const int W = int(surface.width), H = int(surface.height), step = surface.stride;
  const double cos_alpha = std::cos(params_.max_normal_angle_deg * M_PI / 180.0);
  auto& label = ws.label;
  label.assign(m, -1);
  auto usable = [&](std::size_t k) { return surface.points[k].valid && candidate[surface.pixel(k)]; };
  auto& queue = ws.queue;
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  for (std::uint32_t seed = 0; seed < m; ++seed) {
    if (label[seed] >= 0 || !usable(seed)) continue;
    const auto id = std::int32_t(samples.size());
    samples.add();
    label[seed] = id;
    queue.clear();
    queue.push_back(seed);
    while (!queue.empty()) {
      const std::uint32_t k = queue.front();
      queue.pop_front();
      samples.back().push_back(k);
      const SurfacePoint& a = surface.points[k];
      const std::int32_t la = model_.layer(a.position.z());
      const int u = int(k % std::uint32_t(W)), v = int(k / std::uint32_t(W));
      for (int e = 0; e < 8; ++e) {
        const int uu = u + dx[e], vv = v + dy[e];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const std::uint32_t j = std::uint32_t(vv * W + uu);
        if (label[j] >= 0 || !usable(j)) continue;
        const SurfacePoint& b = surface.points[j];
        if (a.normal.dot(b.normal) < cos_alpha) continue;
        if (std::abs(a.variation - b.variation) > params_.max_variation_difference) continue;
        const std::int32_t lb = model_.layer(b.position.z());
        if (la == kNoLayer || lb == kNoLayer || std::abs(la - lb) > 2 * step) continue;
        if ((a.position - b.position).norm() >= a.bandwidth) continue;
        label[j] = id;
        queue.push_back(j);
      }
    }
  }
  // Every candidate pixel joins the segment of the sample whose cell it lies in or, when that
  // sample has none (invalid near edges), of the nearest labelled sample of the neighbouring
  // cells within 2 cm — RANSAC's inlier test decides afterwards.
  segments.reset(samples.size());
  const std::uint32_t w = cloud.points.width;
  for (std::uint32_t i = 0; i < cloud.points.size(); ++i) {
    if (!candidate[i]) continue;
    const int gu = int((i % w) / std::uint32_t(step)), gv = int((i / w) / std::uint32_t(step));
    if (gu >= W || gv >= H) continue;
    std::int32_t l = label[std::size_t(gv) * W + gu];
    if (l < 0) {
      const Eigen::Vector3f x = at(cloud, i);
      float best = 0.02f * 0.02f;
      for (int e = 0; e < 8; ++e) {
        const int uu = gu + dx[e], vv = gv + dy[e];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const std::size_t k = std::size_t(vv) * W + uu;
        if (label[k] < 0) continue;
        const float d2 = (surface.points[k].position - x).squaredNorm();
        if (d2 < best) best = d2, l = label[k];
      }
    }
    if (l >= 0) segments[std::size_t(l)].push_back(i);
  }
}

namespace {

// A flat segment (the leftovers of a plane: a table's border strips) holds no cylinder or
// sphere. Flat: RMS distance to its PCA plane below 2 sigma(z); a cylinder of radius r seen over
// an arc of 90 degrees deviates from its chord plane by ~0.1 r, 3 mm for the smallest 3 cm can.
bool is_flat(const cloud::Cloud& cloud, const std::vector<std::uint32_t>& pixels, double sigma_1m) {
  detail::PointSums sums;
  for (auto i : pixels) sums.add(cloud.points[i].x, cloud.points[i].y, cloud.points[i].z);
  const double z = sums.sz / sums.n;
  const double rms = std::sqrt(std::max(0.0, sums.principal().eigenvalues()(0)));
  return rms < 2.0 * sigma_1m * z * z;
}

// Whether a segment's principal curvatures agree (median kappa_max / kappa_min above 1/2: a ball
// gives 1, a cylinder 0), so that it is tried as a sphere first: a cylinder fitted to a ball's
// cap explains most of it too.
bool curvatures_agree(const SurfaceGeometry& surface, const std::vector<std::uint32_t>& samples,
                      std::vector<float>& ratio) {
  ratio.clear();
  for (auto k : samples) {
    const SurfacePoint& q = surface.points[k];
    if (q.kappa_min < -1.0f) ratio.push_back(q.kappa_max / q.kappa_min);
  }
  if (ratio.size() < 10) return false;
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  return ratio[ratio.size() / 2] > 0.5f;
}

}  // namespace

void CurvedPrimitiveFinder::find(const cloud::Cloud& cloud, PlaneSegmentation& planes,
                                 std::vector<CurvedPrimitive>& out, const SurfaceGeometry* surface,
                                 const std::vector<bool>* narrow_given) const {
  out.clear();
  const std::size_t n = cloud.points.size();
  if (n == 0 || cloud.points.height <= 1) return;
  if (planes.layers.size() != n) {  // a segmentation that did not come from PlaneSegmenter
    planes.layers.resize(n);
    for (std::size_t i = 0; i < n; ++i) planes.layers[i] = model_.layer(cloud.points[i].z);
  }
  detail::CurvedWorkspace& ws = *workspace_;
  // 1. Candidates: pixels outside planes, and the pixels of narrow planes.
  const bool given = narrow_given != nullptr && narrow_given->size() == planes.planes.size();
  if (!given) narrow_planes(cloud, planes, ws.narrow);
  const std::vector<bool>& narrow = given ? *narrow_given : ws.narrow;
  ws.candidate.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t r = planes.labels[i];
    ws.candidate[i] = finite(cloud.points[i]) && (r < 0 || narrow[r]);
  }
  // 2. Segments.
  ws.segments.clear();
  ws.samples.clear();
  if (surface != nullptr) {
    grow_on_surface(cloud, *surface, ws);
  } else {
    flood_segments(cloud, planes, ws);
  }
  // 3. A cylinder, else a sphere, per segment, largest first; a fitted primitive grows over the
  // neighbouring candidate pixels its model explains (a can split in two segments by a shading
  // of normals becomes one), and those are no longer available to later segments.
  ws.claimed.assign(n, 0);
  ws.order.resize(ws.segments.size());
  for (std::size_t k = 0; k < ws.order.size(); ++k) ws.order[k] = k;
  // Largest first, ties in segment order (std::stable_sort's order without its buffer).
  std::sort(ws.order.begin(), ws.order.end(), [&](std::size_t a, std::size_t b) {
    return ws.segments[a].size() != ws.segments[b].size() ? ws.segments[a].size() > ws.segments[b].size()
                                                          : a < b;
  });
  for (std::size_t index : ws.order) {
    std::vector<std::uint32_t>& pixels = ws.segments[index];
    pixels.erase(
        std::remove_if(pixels.begin(), pixels.end(), [&](std::uint32_t i) { return bool(ws.claimed[i]); }),
        pixels.end());
    if (pixels.size() < params_.min_segment_points || is_flat(cloud, pixels, params_.sigma_1m)) continue;
    CurvedPrimitive primitive;
    if (!fit_segment(cloud, surface, index, ws, primitive)) continue;
    for (auto i : primitive.pixels) ws.claimed[i] = 1;
    grow_primitive(cloud, planes, ws, primitive);
    out.push_back(std::move(primitive));
  }
  drop_covered_planes(planes, narrow, ws);
}

// Connected, depth-continuous segments of candidate pixels (without surface geometry).
void CurvedPrimitiveFinder::flood_segments(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                                           detail::CurvedWorkspace& ws) const {
  const std::size_t n = cloud.points.size();
  const int w = int(cloud.points.width), h = int(cloud.points.height);
  auto& segment = ws.segment;
  segment.assign(n, -1);
  const float max_step2 = float(params_.max_neighbour_distance * params_.max_neighbour_distance);
  for (std::uint32_t seed = 0; seed < n; ++seed) {
    if (!ws.candidate[seed] || segment[seed] >= 0) continue;
    const auto id = std::int32_t(ws.segments.size());
    ws.segments.add().push_back(seed);
    segment[seed] = id;
    ws.queue.clear();
    ws.queue.push_back(seed);
    detail::flood4(
        ws.queue, w, h,
        [&](std::uint32_t i, std::uint32_t j) {
          return ws.candidate[j] && segment[j] < 0 && detail::theta(planes.layers, i, j) &&
                 (at(cloud, i) - at(cloud, j)).squaredNorm() <= max_step2;
        },
        [&](std::uint32_t, std::uint32_t j) {
          segment[j] = id;
          ws.segments.back().push_back(j);
        });
  }
}

// A cylinder (not a crease), else a sphere, by RANSAC on segment `index`, explaining at least
// min_inlier_fraction of its pixels; `primitive` receives it with its inliers as pixels.
bool CurvedPrimitiveFinder::fit_segment(const cloud::Cloud& cloud, const SurfaceGeometry* surface,
                                        std::size_t index, detail::CurvedWorkspace& ws,
                                        CurvedPrimitive& primitive) const {
  const std::vector<std::uint32_t>& pixels = ws.segments[index];
  const Sample sample = surface != nullptr ? make_sample(*surface, ws.samples[index], params_)
                                           : make_sample(cloud, model_, pixels, params_);
  const bool sphere_first = surface != nullptr && curvatures_agree(*surface, ws.samples[index], ws.ratio);
  const std::size_t needed = std::size_t(std::ceil(params_.min_inlier_fraction * double(pixels.size())));
  auto try_cylinder = [&]() {
    const Fit fit = ransac(cloud, sample, pixels, pcl::SACMODEL_CYLINDER, params_);
    if (!fit.ok || fit.coefficients.size() != 7 || fit.inliers.size() < needed) return Fit{};
    primitive.type = CurvedPrimitive::Type::Cylinder;
    primitive.point = Eigen::Vector3d(fit.coefficients[0], fit.coefficients[1], fit.coefficients[2]);
    primitive.axis =
        Eigen::Vector3d(fit.coefficients[3], fit.coefficients[4], fit.coefficients[5]).normalized();
    primitive.radius = fit.coefficients[6];
    const CrossSection section =
        cross_section(cloud, fit.inliers, primitive.point, primitive.axis, primitive.radius);
    if (section.crease_rms < params_.max_crease_ratio * section.circle_rms) return Fit{};  // a crease
    return fit;
  };
  auto try_sphere = [&]() {
    const Fit fit = ransac(cloud, sample, pixels, pcl::SACMODEL_NORMAL_SPHERE, params_);
    if (!fit.ok || fit.coefficients.size() != 4 || fit.inliers.size() < needed) return Fit{};
    primitive.type = CurvedPrimitive::Type::Sphere;
    primitive.point = Eigen::Vector3d(fit.coefficients[0], fit.coefficients[1], fit.coefficients[2]);
    primitive.radius = fit.coefficients[3];
    return fit;
  };
  Fit fit = sphere_first ? try_sphere() : try_cylinder();
  if (!fit.ok) fit = sphere_first ? try_cylinder() : try_sphere();
  if (!fit.ok) return false;
  primitive.pixels = std::move(fit.inliers);
  return true;
}

// Growth over unclaimed candidates within the model's band, depth-continuous (Theta).
void CurvedPrimitiveFinder::grow_primitive(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                                           detail::CurvedWorkspace& ws, CurvedPrimitive& primitive) const {
  const int w = int(cloud.points.width), h = int(cloud.points.height);
  ws.grow.clear();
  for (auto i : primitive.pixels) ws.grow.push_back(i);
  detail::flood4(
      ws.grow, w, h,
      [&](std::uint32_t i, std::uint32_t j) {
        return ws.candidate[j] && !ws.claimed[j] && detail::theta(planes.layers, i, j) &&
               model_distance(primitive, at(cloud, j).cast<double>()) <= params_.distance_threshold;
      },
      [&](std::uint32_t, std::uint32_t j) {
        ws.claimed[j] = 1;
        primitive.pixels.push_back(j);
      });
}

// 4. Narrow planes now inside a curved primitive are no planes: the kept ones move up in place
//    (their pixel lists with them), the others' pixel lists go to the spare pool.
void CurvedPrimitiveFinder::drop_covered_planes(PlaneSegmentation& planes, const std::vector<bool>& narrow,
                                                detail::CurvedWorkspace& ws) {
  auto& remap = ws.remap;
  remap.assign(planes.planes.size(), -1);
  std::size_t kept = 0;
  for (std::size_t r = 0; r < planes.planes.size(); ++r) {
    if (narrow[r]) {
      std::size_t inside = 0;
      for (auto i : planes.planes[r].pixels) inside += ws.claimed[i];
      if (2 * inside > planes.planes[r].pixels.size()) {
        planes.spare_pixels.push_back(std::move(planes.planes[r].pixels));
        continue;
      }
    }
    remap[r] = std::int32_t(kept);
    if (kept != r) planes.planes[kept] = std::move(planes.planes[r]);
    ++kept;
  }
  planes.planes.resize(kept);
  for (auto& label : planes.labels) {
    if (label >= 0) label = remap[label];
  }
}

}  // namespace afford::perception
