#include "afford/perception/pipeline.hpp"

#include <algorithm>

#include <chrono>
#include <cmath>

#include "afford/common/error.hpp"
#include "afford/common/memory.hpp"

namespace afford::perception {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point& start) {
  const auto now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - start).count();
  start = now;
  return ms;
}

}  // namespace

PerceptionPipeline::PerceptionPipeline(const PerceptionParams& params)
    : params_(params),
      model_(params.depth_model),
      segmenter_(params.planes, model_),
      curved_finder_(params.curved, model_),
      surface_estimator_(params.surface, model_),
      patcher_(params.patches) {
  if (!params_.up.empty()) {
    require_input(params_.up.size() == 3,
                  "perception: up must have 3 values (x y z), got " + std::to_string(params_.up.size()));
    const Eigen::Vector3d u(params_.up[0], params_.up[1], params_.up[2]);
    require_input(u.allFinite() && u.norm() > 1e-9, "perception: up must be a finite non-zero vector");
    configured_up_ = u.normalized();
  }
  configured_camera_pose();  // validates
}

geometry::Pose3 PerceptionPipeline::configured_camera_pose() const {
  if (params_.camera_pose.empty()) return geometry::Pose3();
  return geometry::pose_from_vector(params_.camera_pose, "perception: camera_pose");
}

std::size_t PerceptionPipeline::retained_bytes() const {
  std::size_t bytes = planes_.labels.capacity() * sizeof(std::int32_t) +
                      planes_.layers.capacity() * sizeof(std::int32_t) +
                      surface_.points.capacity() * sizeof(SurfacePoint) + plane_mask_.capacity() +
                      taken_.capacity() + primitive_of_pixel_.capacity() * sizeof(std::uint32_t) +
                      organized_.points.points.capacity() * sizeof(pcl::PointXYZRGBA);
  for (const auto& plane : planes_.planes) bytes += plane.pixels.capacity() * sizeof(std::uint32_t);
  return bytes;
}

void PerceptionPipeline::release_buffers() {
  planes_ = PlaneSegmentation{};
  release(curved_);
  surface_ = SurfaceGeometry{};
  release(plane_mask_);
  release(taken_);
  release(primitive_of_pixel_);
  organized_ = cloud::Cloud{};
}

void PerceptionPipeline::release_plated_veil_pixels(std::size_t first) {
  constexpr std::uint8_t kPlated = 3;
  bool any = false;
  for (std::size_t r = first; r < planes_.planes.size(); ++r) {
    for (auto i : planes_.planes[r].pixels) {
      if (taken_[i] == kVeil) taken_[i] = kPlated, any = true;
    }
  }
  if (!any) return;
  for (std::size_t r = 0; r < first; ++r) {
    auto& pixels = planes_.planes[r].pixels;
    if (!planes_.planes[r].veil) continue;
    pixels.erase(
        std::remove_if(pixels.begin(), pixels.end(), [&](std::uint32_t i) { return taken_[i] == kPlated; }),
        pixels.end());
  }
}

// A cylinder or sphere fitted to a stretch of an assembly's part — the rim of a valve wheel seen
// at a slant, where a 7-10 cm "cylinder" explains the tube's front along an arc — cuts the plate
// the rest of the assembly forms, and the wheel is no longer round. Such a fit lies flat on the
// plate's plane: its points within half the plates' max_rms of it (RMS; 4-5 mm on the valve),
// where a real can's or ball's visible half strays from any plane by about a third of its radius
// (1 cm and more for the smallest, r = 3 cm). Then it is part of the plate: its pixels join it.
void PerceptionPipeline::absorb_flat_curved(const cloud::Cloud& cloud, std::size_t first) {
  const auto& pts = cloud.points;
  const int w = int(pts.width), h = int(pts.height);
  primitive_of_pixel_.assign(pts.size(), 0xFFFFFFFFu);
  for (std::size_t r = first; r < planes_.planes.size(); ++r) {
    for (auto i : planes_.planes[r].pixels) primitive_of_pixel_[i] = std::uint32_t(r);
  }
  const double max_rms = 0.5 * params_.plates.max_rms;
  auto absorbed = std::remove_if(curved_.begin(), curved_.end(), [&](CurvedPrimitive& c) {
    // The plate it touches (4-neighbours; the first one met: a fit rarely touches two).
    std::uint32_t plate = 0xFFFFFFFFu;
    std::size_t touches = 0;
    for (auto i : c.pixels) {
      const int u = int(i % std::uint32_t(w)), v = int(i / std::uint32_t(w));
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        if (u + du < 0 || u + du >= w || v + dv < 0 || v + dv >= h) continue;
        const std::uint32_t r = primitive_of_pixel_[std::size_t(v + dv) * w + (u + du)];
        if (r == 0xFFFFFFFFu) continue;
        if (r != plate && touches > 0) continue;  // the first plate met; rarely more than one
        plate = r, ++touches;
      }
    }
    if (touches == 0 || c.pixels.empty()) return false;
    PlaneRegion& region = planes_.planes[plate];
    double sum = 0.0;
    for (auto i : c.pixels) {
      const auto& p = pts[i];
      const double d = region.normal.dot(Eigen::Vector3d(p.x, p.y, p.z)) + region.d;
      sum += d * d;
    }
    if (!(std::sqrt(sum / double(c.pixels.size())) <= max_rms)) return false;
    region.pixels.insert(region.pixels.end(), c.pixels.begin(), c.pixels.end());
    region.moments = false;  // its moments were of its own pixels
    for (auto i : c.pixels) primitive_of_pixel_[i] = plate;
    return true;
  });
  curved_.erase(absorbed, curved_.end());
}

void PerceptionPipeline::process(const cloud::Cloud& cloud,
                                 const std::optional<Eigen::Vector3d>& accelerometer_C,
                                 const geometry::Pose3& X_WC, PerceptionFrame& out) {
  out.primitives.clear();
  out.patches.clear();
  out.rejected.clear();
  out.organized.clear();
  out.times = StageTimes{};
  out.up_source = UpSource::None;
  const auto& pts = cloud.points;
  if (pts.empty()) {
    out.rejected = "empty cloud";
    return;
  }
  if (pts.size() > params_.max_points) {
    out.rejected = "cloud of " + std::to_string(pts.size()) + " points exceeds max_points " +
                   std::to_string(params_.max_points);
    return;
  }
  if (pts.isOrganized()) {
    process_organized(cloud, 0.0, accelerometer_C, X_WC, out);
    return;
  }
  const auto organized = cloud::organize(cloud, organized_);
  if (!organized.refused.empty()) {
    out.rejected = organized.describe();
    return;
  }
  out.organized = organized.describe();
  // The virtual camera's focal length is known: the per-pixel footprints (areas) use it.
  process_organized(organized_, organized.focal, accelerometer_C, X_WC, out);
}

void PerceptionPipeline::process_organized(const cloud::Cloud& cloud, double known_focal,
                                           const std::optional<Eigen::Vector3d>& accelerometer_C,
                                           const geometry::Pose3& X_WC, PerceptionFrame& out) {
  if (!X_WC.is_valid(1e-6)) {
    out.rejected = "invalid camera pose X_WC";
    return;
  }
  if (cloud.finite_count() == 0) {
    out.rejected = "no finite points";
    return;
  }
  const auto start = Clock::now();
  auto t = start;
  // The camera's focal length, once per frame for every stage that needs it: configured, the
  // virtual camera's of an organized unorganized cloud, or estimated from the cloud.
  DescriptionParams description = params_.description;
  description.focal_length =
      focal_length_of(cloud, description.focal_length > 0.0 ? description.focal_length : known_focal);
  segmenter_.segment(cloud, planes_);
  out.times.planes = ms_since(t);
  stage_done("planes");
  // Surface geometry (normals, curvatures) except on the pixels of planes that cannot be part of
  // a cylinder (all but the narrow ones): those take their plane's normal and zero curvature.
  estimate_surface(cloud, description.focal_length);
  out.times.surface = ms_since(t);
  stage_done("surface");
  curved_.clear();
  if (params_.find_curved) curved_finder_.find(cloud, planes_, curved_, &surface_, &narrow_);
  if (params_.find_plates) find_plates_in_rest(cloud);
  out.times.curved = ms_since(t);
  stage_done("curved");

  std::vector<Primitive>& primitives = out.primitives;
  describe_primitives(cloud, planes_, curved_, description, primitives);
  Eigen::Vector3d up_C;
  out.up_source = choose_up(accelerometer_C, configured_up_, X_WC, primitives, up_C);
  out.times.describe = ms_since(t);
  stage_done("describe");

  if (params_.find_patches) {
    fill_plane_samples(cloud, primitives, description.focal_length);
    out.times.surface += ms_since(t);
    stage_done("surface");
    patcher_.cluster(cloud, surface_, primitive_of_pixel_, up_C, out.patches);
    transform_patches(out.patches, X_WC);
    out.times.patches = ms_since(t);
    stage_done("patches");
  }
  finalize_primitives(primitives, up_C, X_WC);
  out.up_W = X_WC.rotation() * up_C;
  stage_done("finalize");
  out.times.total = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Surface geometry (normals, curvatures) except on the pixels of planes that cannot be part of a
// cylinder (all but the narrow ones): those take their plane's normal and zero curvature.
void PerceptionPipeline::estimate_surface(const cloud::Cloud& cloud, double focal) {
  const bool need_surface = params_.find_curved || params_.find_patches;
  plane_mask_.assign(cloud.points.size(), 0);
  narrow_.clear();
  if (!need_surface) return;
  curved_finder_.narrow_planes(cloud, planes_, narrow_);
  for (std::size_t r = 0; r < planes_.planes.size(); ++r) {
    if (narrow_[r]) continue;
    for (auto i : planes_.planes[r].pixels) plane_mask_[i] = 1;
  }
  surface_estimator_.estimate(cloud, surface_, &plane_mask_, focal);
}

// Plates among the points neither a plane nor a cylinder or sphere took; a veil's points go to
// the plate whose plane they lie on (a valve's rim, where the veil along its silhouette cut into
// it), and leave the veil.
void PerceptionPipeline::find_plates_in_rest(const cloud::Cloud& cloud) {
  taken_.assign(cloud.points.size(), kFree);
  for (const auto& r : planes_.planes) {
    for (auto i : r.pixels) taken_[i] = r.veil ? kVeil : kTaken;
  }
  for (const auto& c : curved_) {
    for (auto i : c.pixels) taken_[i] = kTaken;
  }
  const std::size_t before = planes_.planes.size();
  find_plates(cloud, taken_, params_.plates, planes_, plate_buffers_);
  if (planes_.planes.size() > before) {
    release_plated_veil_pixels(before);
    absorb_flat_curved(cloud, before);
  }
}

// The surface samples skipped on planes: their plane's normal and frame, zero curvature.
void PerceptionPipeline::fill_plane_samples(const cloud::Cloud& cloud,
                                            const std::vector<Primitive>& primitives, double focal) {
  const auto& pts = cloud.points;
  primitive_of_pixel_.assign(pts.size(), 0xFFFFFFFFu);
  for (const auto& p : primitives) {
    for (auto i : p.pixels) primitive_of_pixel_[i] = p.id;
  }
  for (std::size_t k = 0; k < surface_.points.size(); ++k) {
    const std::uint32_t pixel = surface_.pixel(k);
    if (!plane_mask_[pixel] || primitive_of_pixel_[pixel] == 0xFFFFFFFFu) continue;
    const Primitive& plane = primitives[primitive_of_pixel_[pixel] - 1];
    if (plane.type != Primitive::Type::Plane) continue;
    const auto& q = pts[pixel];
    SurfacePoint& s = surface_.points[k];
    const Eigen::Matrix3d R = plane.pose.rotation_matrix();
    s.position = Eigen::Vector3f(q.x, q.y, q.z);
    s.normal = R.col(2).cast<float>();
    s.direction_max = R.col(0).cast<float>();
    s.direction_min = R.col(1).cast<float>();
    s.kappa_min = s.kappa_max = 0.0f;
    s.variation = 0.0f;
    const double spacing = double(surface_.stride) * q.z / focal;
    s.footprint = float(spacing * spacing /
                        std::max(0.2, std::abs(R.col(2).dot(s.position.cast<double>().normalized()))));
    s.valid = true;
  }
}

}  // namespace afford::perception
