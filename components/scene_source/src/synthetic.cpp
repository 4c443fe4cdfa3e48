#include "afford/scene_source/synthetic.hpp"

#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"

namespace afford::scene_source {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A uniform in [0, 1) from 32 random bits.
double unit(std::uint32_t bits) { return double(bits) * (1.0 / 4294967296.0); }

// Standard normals from 32 random bits: the inverse normal CDF tabulated at 1024 equal steps of
// probability and interpolated between them (the tails end at 1e-7 either side, 5.2 sigma): a
// table look-up, not a logarithm and a cosine per pixel.
class StandardNormal {
 public:
  StandardNormal() : table_(kSteps + 1) {
    const auto cdf = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
    for (int k = 0; k <= kSteps; ++k) {
      const double p = std::clamp(double(k) / kSteps, 1e-7, 1.0 - 1e-7);
      double lo = -8.0, hi = 8.0;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        (cdf(mid) < p ? lo : hi) = mid;
      }
      table_[k] = 0.5 * (lo + hi);
    }
  }
  double operator()(std::uint32_t bits) const {
    const double x = unit(bits) * kSteps;
    const int k = std::min(int(x), kSteps - 1);
    return table_[k] + (x - k) * (table_[k + 1] - table_[k]);
  }

 private:
  static constexpr int kSteps = 1024;
  std::vector<double> table_;
};

using Eigen::Vector3d;

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Vector3d normal_W = Vector3d::Zero();
  std::uint32_t part = 0;
};

// Ray o + t d (world frame) against each shape; keeps the nearest hit with t > 0.
void intersect_box(const Shape& s, const Vector3d& o, const Vector3d& d, Hit& best) {
  const Eigen::Matrix3d r = s.X_WS.rotation_matrix();
  const Vector3d ob = r.transpose() * (o - s.X_WS.translation());
  const Vector3d db = r.transpose() * d;
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis_near = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(db[a]) < 1e-12) {
      if (std::abs(ob[a]) > s.size[a]) return;
      continue;
    }
    double t1 = (-s.size[a] - ob[a]) / db[a];
    double t2 = (s.size[a] - ob[a]) / db[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis_near = a;
    }
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return;
  }
  if (axis_near < 0 || t_near <= 0.0 || t_near >= best.t) return;
  // Entering through the face whose outward normal opposes the ray.
  const bool positive_face = db[axis_near] < 0.0;
  Vector3d n = Vector3d::Zero();
  n[axis_near] = positive_face ? 1.0 : -1.0;
  best.t = t_near;
  best.normal_W = r * n;
  best.part = static_cast<std::uint32_t>(2 * axis_near + (positive_face ? 0 : 1));
}

void intersect_cylinder(const Shape& s, const Vector3d& o, const Vector3d& d, Hit& best) {
  const Eigen::Matrix3d r = s.X_WS.rotation_matrix();
  const Vector3d ol = r.transpose() * (o - s.X_WS.translation());
  const Vector3d dl = r.transpose() * d;
  const double radius = s.size.x(), half = s.size.z();
  const double a = dl.x() * dl.x() + dl.y() * dl.y();
  if (a > 1e-12) {
    const double b = 2.0 * (ol.x() * dl.x() + ol.y() * dl.y());
    const double c = ol.x() * ol.x() + ol.y() * ol.y() - radius * radius;
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / (2.0 * a);
      const double z = ol.z() + t * dl.z();
      if (t > 0.0 && t < best.t && std::abs(z) <= half) {
        const Vector3d p = ol + t * dl;
        best.t = t;
        best.normal_W = r * Vector3d(p.x(), p.y(), 0.0).normalized();
        best.part = 0;
      }
    }
  }
  if (std::abs(dl.z()) > 1e-12) {
    for (int side : {1, -1}) {
      const double t = (side * half - ol.z()) / dl.z();
      if (t <= 0.0 || t >= best.t || dl.z() * side > 0.0) continue;  // caps seen from outside only
      const Vector3d p = ol + t * dl;
      if (p.x() * p.x() + p.y() * p.y() <= radius * radius) {
        best.t = t;
        best.normal_W = r * Vector3d(0, 0, side);
        best.part = side > 0 ? 1 : 2;
      }
    }
  }
}

void intersect_sphere(const Shape& s, const Vector3d& o, const Vector3d& d, Hit& best) {
  const Vector3d oc = o - s.X_WS.translation();
  const double radius = s.size.x();
  const double a = d.squaredNorm();
  const double b = 2.0 * oc.dot(d);
  const double c = oc.squaredNorm() - radius * radius;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return;
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);
  if (t <= 0.0 || t >= best.t) return;
  best.t = t;
  best.normal_W = (oc + t * d).normalized();
  best.part = 0;
}

std::uint32_t shade(std::uint32_t color, double cos_incidence) {
  const double k = 0.35 + 0.65 * cos_incidence;
  auto channel = [&](int shift) {
    return static_cast<std::uint32_t>(std::clamp(((color >> shift) & 0xFF) * k, 0.0, 255.0)) << shift;
  };
  return channel(16) | channel(8) | channel(0);
}

nlohmann::json vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json plane_json(std::uint32_t label, const Vector3d& normal, const Vector3d& centre,
                          const std::vector<Vector3d>& polygon) {
  nlohmann::json j;
  j["label"] = label;
  j["type"] = "plane";
  j["normal"] = vec(normal);
  j["d"] = -normal.dot(centre);
  j["centre"] = vec(centre);
  nlohmann::json poly = nlohmann::json::array();
  for (const auto& p : polygon) poly.push_back(vec(p));
  j["polygon"] = poly;
  return j;
}

// A square or circle in the plane through `centre` with unit normal n, counter-clockwise about n.
std::vector<Vector3d> rectangle(const Vector3d& centre, const Vector3d& u, const Vector3d& v) {
  return {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
}

std::vector<nlohmann::json> shape_primitives(const Shape& s) {
  std::vector<nlohmann::json> out;
  const Eigen::Matrix3d r = s.X_WS.rotation_matrix();
  const Vector3d c = s.X_WS.translation();
  const std::uint32_t base = 10 * s.object;
  switch (s.kind) {
    case Shape::Kind::Box:
      for (int axis = 0; axis < 3; ++axis) {
        for (int sign : {1, -1}) {
          const Vector3d n = sign * r.col(axis);
          const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
          // u x v = +axis direction; flip u for the negative face to stay counter-clockwise.
          const Vector3d u = sign * s.size[ua] * r.col(ua);
          const Vector3d v = s.size[va] * r.col(va);
          const Vector3d fc = c + s.size[axis] * n;
          out.push_back(plane_json(base + 2 * axis + (sign > 0 ? 0 : 1), n, fc, rectangle(fc, u, v)));
        }
      }
      break;
    case Shape::Kind::Cylinder: {
      nlohmann::json j;
      j["label"] = base;
      j["type"] = "cylinder";
      j["point"] = vec(c);
      j["axis"] = vec(r.col(2));
      j["radius"] = s.size.x();
      j["length"] = 2.0 * s.size.z();
      out.push_back(j);
      for (int side : {1, -1}) {
        const Vector3d n = side * r.col(2);
        const Vector3d fc = c + s.size.z() * n;
        std::vector<Vector3d> circle;
        for (int i = 0; i < 16; ++i) {
          const double a = side * 2.0 * M_PI * i / 16;
          circle.push_back(fc + s.size.x() * (std::cos(a) * r.col(0) + std::sin(a) * r.col(1)));
        }
        out.push_back(plane_json(base + (side > 0 ? 1 : 2), n, fc, circle));
      }
      break;
    }
    case Shape::Kind::Sphere: {
      nlohmann::json j;
      j["label"] = base;
      j["type"] = "sphere";
      j["centre"] = vec(c);
      j["radius"] = s.size.x();
      out.push_back(j);
      break;
    }
  }
  return out;
}

}  // namespace

RayHits render_exact(const Scene& scene, const geometry::Pose3& X_WC, const SensorModel& sensor) {
  if (sensor.width == 0 || sensor.height == 0 || !(sensor.intrinsics.fx > 0) || !(sensor.intrinsics.fy > 0)) {
    throw InvalidInput("sensor model: width " + std::to_string(sensor.width) + ", height " +
                       std::to_string(sensor.height) + ", fx " + std::to_string(sensor.intrinsics.fx) +
                       ", fy " + std::to_string(sensor.intrinsics.fy) + " must all be positive");
  }
  RayHits hits;
  hits.width = sensor.width;
  hits.height = sensor.height;
  const std::size_t n = std::size_t(sensor.width) * sensor.height;
  hits.depth.assign(n, 0.0f);
  hits.cos_incidence.assign(n, 0.0f);
  hits.label.assign(n, 0u);
  hits.color.assign(n, 0u);
  const Eigen::Matrix3d r_wc = X_WC.rotation_matrix();
  const Vector3d o = X_WC.translation();
  const auto& k = sensor.intrinsics;
  for (std::uint32_t v = 0; v < sensor.height; ++v) {
    for (std::uint32_t u = 0; u < sensor.width; ++u) {
      // Ray with camera-frame z = 1, so the hit parameter t is the depth z.
      const Vector3d d_c((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Vector3d d = r_wc * d_c;
      Hit best;
      const Shape* hit_shape = nullptr;
      for (const Shape& s : scene.shapes) {
        const double before = best.t;
        switch (s.kind) {
          case Shape::Kind::Box:
            intersect_box(s, o, d, best);
            break;
          case Shape::Kind::Cylinder:
            intersect_cylinder(s, o, d, best);
            break;
          case Shape::Kind::Sphere:
            intersect_sphere(s, o, d, best);
            break;
        }
        if (best.t < before) hit_shape = &s;
      }
      if (hit_shape == nullptr) continue;
      const std::size_t i = std::size_t(v) * sensor.width + u;
      const double cos_inc = std::abs(best.normal_W.dot(d.normalized()));
      hits.depth[i] = static_cast<float>(best.t);
      hits.cos_incidence[i] = static_cast<float>(cos_inc);
      hits.label[i] = 10 * hit_shape->object + best.part;
      hits.color[i] = shade(hit_shape->color, cos_inc);
    }
  }
  return hits;
}

double quantize_depth(double z, const SensorModel& sensor) {
  const double fb = sensor.intrinsics.fx * sensor.baseline;
  const double disparity = std::round(fb / z * sensor.disparity_subpixel) / sensor.disparity_subpixel;
  return fb / disparity;
}

cloud::CloudMessage simulate_sensor(const RayHits& hits, const SensorModel& sensor, std::uint64_t seed,
                                    std::uint64_t frame_index) {
  cloud::Cloud scratch;
  cloud::CloudMessage out;
  simulate_sensor(hits, sensor, seed, frame_index, scratch, out);
  return out;
}

void simulate_sensor(const RayHits& hits, const SensorModel& sensor, std::uint64_t seed,
                     std::uint64_t frame_index, cloud::Cloud& cloud, cloud::CloudMessage& out) {
  // One stream per frame, decorrelated by a SplitMix64 step over (seed, frame).
  std::uint64_t state = seed + 0x9E3779B97F4A7C15ull * (frame_index + 1);
  state = (state ^ (state >> 30)) * 0xBF58476D1CE4E5B9ull;
  state = (state ^ (state >> 27)) * 0x94D049BB133111EBull;
  const std::uint64_t stream = state ^ (state >> 31);
  static const StandardNormal standard_normal;

  cloud.frame_id = "camera_optical";
  cloud.has_color = true;
  cloud.points.resize(hits.depth.size());
  cloud.points.width = hits.width;
  cloud.points.height = hits.height;
  cloud.extras.resize(1);
  cloud.extras[0].name = "label";
  cloud.extras[0].datatype = std::uint8_t(cloud::Datatype::Uint32);
  cloud.extras[0].count = 1;
  auto& labels = cloud.extras[0].values;
  labels.assign(hits.depth.size(), 0.0);

  const double fb = sensor.intrinsics.fx * sensor.baseline;
  const double cos_start = std::cos(sensor.grazing_start * M_PI / 180.0);
  const double cos_end = std::cos(sensor.grazing_end * M_PI / 180.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto& k = sensor.intrinsics;
  for (std::uint32_t v = 0; v < hits.height; ++v) {
    for (std::uint32_t u = 0; u < hits.width; ++u) {
      const std::size_t i = std::size_t(v) * hits.width + u;
      auto& p = cloud.points.points[i];
      p.x = p.y = p.z = nan;
      p.rgba = 0xFF000000u;
      double z = hits.depth[i];
      if (z < sensor.min_depth || z > sensor.max_depth) continue;
      if (sensor.noise) {
        // The pixel's own random bits (counter-based: a pixel's noise does not depend on the
        // others): two uniforms and a normal.
        const std::uint64_t r1 = splitmix64(stream + 2 * i), r2 = splitmix64(stream + 2 * i + 1);
        // Grazing incidence: the projected pattern smears and the pixel is lost.
        const double c = hits.cos_incidence[i];
        if (c < cos_start) {
          const double p_drop = std::clamp((cos_start - c) / (cos_start - cos_end), 0.0, 1.0);
          if (unit(std::uint32_t(r1)) < p_drop) continue;
        }
        // Depth edges: the far side of a jump lies in the projector's shadow.
        bool beside_edge = false;
        const int du[] = {1, -1, 0, 0}, dv[] = {0, 0, 1, -1};
        for (int nb = 0; nb < 4; ++nb) {
          const int uu = int(u) + du[nb], vv = int(v) + dv[nb];
          if (uu < 0 || vv < 0 || uu >= int(hits.width) || vv >= int(hits.height)) continue;
          const double zn = hits.depth[std::size_t(vv) * hits.width + uu];
          if (zn > 0.0 && z - zn > sensor.edge_jump * z) beside_edge = true;
        }
        if (beside_edge && unit(std::uint32_t(r1 >> 32)) < sensor.edge_dropout) continue;
        // Disparity noise, then iso-disparity quantization.
        double disparity = fb / z + sensor.disparity_noise * standard_normal(std::uint32_t(r2));
        if (disparity <= 0.0) continue;
        disparity = std::floor(disparity * sensor.disparity_subpixel + 0.5) / sensor.disparity_subpixel;
        if (disparity <= 0.0) continue;
        z = fb / disparity;
        if (z < sensor.min_depth || z > sensor.max_depth) continue;
      }
      p.x = static_cast<float>((u - k.cx) / k.fx * z);
      p.y = static_cast<float>((v - k.cy) / k.fy * z);
      p.z = static_cast<float>(z);
      p.rgba = 0xFF000000u | hits.color[i];
      labels[i] = hits.label[i];
    }
  }
  cloud::encode(cloud, out);
}

nlohmann::json ground_truth(const Scene& scene, const geometry::Pose3& X_WC, const SensorModel& sensor,
                            const RayHits& hits) {
  nlohmann::json j;
  j["scene"] = scene.name;
  j["frames"] = {{"world", "z up, metres"}, {"camera", "optical: x right, y down, z forward"}};
  j["X_WC"] = {{"position", vec(X_WC.translation())},
               {"orientation_xyzw",
                {X_WC.rotation().x(), X_WC.rotation().y(), X_WC.rotation().z(), X_WC.rotation().w()}}};
  j["intrinsics"] = {{"width", sensor.width},      {"height", sensor.height},
                     {"fx", sensor.intrinsics.fx}, {"fy", sensor.intrinsics.fy},
                     {"cx", sensor.intrinsics.cx}, {"cy", sensor.intrinsics.cy}};
  j["sensor"] = {{"baseline", sensor.baseline},
                 {"disparity_subpixel", sensor.disparity_subpixel},
                 {"disparity_noise", sensor.disparity_noise},
                 {"noise", sensor.noise}};
  j["label_encoding"] = "label = 10 * object + part; 0 = no measurement";

  std::map<std::uint32_t, std::size_t> visible;
  for (auto l : hits.label) {
    if (l != 0) visible[l]++;
  }
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& object : scene.objects) {
    nlohmann::json o;
    o["id"] = object.id;
    o["name"] = object.name;
    o["expected_affordances"] = object.expected_affordances;
    nlohmann::json primitives = nlohmann::json::array();
    for (const auto& shape : scene.shapes) {
      if (shape.object != object.id) continue;
      for (auto& p : shape_primitives(shape)) {
        p["visible_pixels"] =
            visible.count(p["label"].get<std::uint32_t>()) ? visible[p["label"].get<std::uint32_t>()] : 0;
        primitives.push_back(p);
      }
    }
    if (object.torus) {
      primitives.push_back({{"type", "torus"},
                            {"centre", vec(object.torus->centre)},
                            {"axis", vec(object.torus->axis)},
                            {"major_radius", object.torus->major_radius},
                            {"minor_radius", object.torus->minor_radius}});
    }
    o["primitives"] = primitives;
    objects.push_back(o);
  }
  j["objects"] = objects;

  // Per-pixel labels of the exact render, run-length encoded per row: [label, count, ...].
  nlohmann::json rows = nlohmann::json::array();
  for (std::uint32_t v = 0; v < hits.height; ++v) {
    nlohmann::json row = nlohmann::json::array();
    std::uint32_t current = hits.label[std::size_t(v) * hits.width];
    std::uint32_t count = 0;
    for (std::uint32_t u = 0; u < hits.width; ++u) {
      const std::uint32_t l = hits.label[std::size_t(v) * hits.width + u];
      if (l != current) {
        row.push_back(current);
        row.push_back(count);
        current = l;
        count = 0;
      }
      ++count;
    }
    row.push_back(current);
    row.push_back(count);
    rows.push_back(row);
  }
  j["labels_rle"] = rows;
  return j;
}

}  // namespace afford::scene_source
