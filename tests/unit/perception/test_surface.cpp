// Normals and principal curvatures (eqs. 5-7, quadric fit), primitive descriptions (shape scores,
// boundary, up, world frame), supervoxel patches with their LCF, and the pipeline's handling of
// bad input — on scenes rendered with exact geometry, so the expected values are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/source.hpp"
#include "afford/scene_source/synthetic.hpp"
#include "test_support.hpp"

using namespace afford::perception;
using afford::geometry::Pose3;
using afford::scene_source::Scene;
using afford::scene_source::Shape;
using Eigen::Vector3d;

namespace {

Shape shape(Shape::Kind kind, const Pose3& X_WS, const Vector3d& size, std::uint32_t object) {
  return {kind, X_WS, size, object, 0xA0A0A0};
}
Pose3 at(const Vector3d& p) { return Pose3(Eigen::Quaterniond::Identity(), p); }

struct Rendered {
  afford::cloud::Cloud cloud;
  Pose3 X_WC;
  std::vector<std::uint32_t> object;  // per pixel: label / 10
};

Rendered render(const Scene& scene, const Vector3d& camera, const Vector3d& target, bool noise) {
  afford::scene_source::SensorModel sensor;
  sensor.noise = noise;
  Rendered r;
  r.X_WC = afford::geometry::look_at(camera, target);
  const auto hits = afford::scene_source::render_exact(scene, r.X_WC, sensor);
  r.cloud = afford::cloud::decode(afford::scene_source::simulate_sensor(hits, sensor, 7, 0));
  r.object.resize(hits.label.size());
  for (std::size_t i = 0; i < hits.label.size(); ++i) r.object[i] = hits.label[i] / 10;
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Valid samples on `object` that face the camera (|cos| > 0.5: away from the silhouette, where
// the neighbourhood is one-sided).
std::vector<const SurfacePoint*> facing_samples(const SurfaceGeometry& g, const Rendered& r,
                                                std::uint32_t object) {
  std::vector<const SurfacePoint*> out;
  for (std::size_t k = 0; k < g.points.size(); ++k) {
    const auto& s = g.points[k];
    if (!s.valid || r.object[g.pixel(k)] != object) continue;
    if (std::abs(s.normal.cast<double>().dot(s.position.cast<double>().normalized())) < 0.5) continue;
    out.push_back(&s);
  }
  return out;
}

}  // namespace

// A sphere of radius r has kappa = -1/r in every direction (convex towards the camera). Exact
// depths: the only error is the quadric's truncation over the bandwidth, O((w / r)^2) with
// w ~ 2 cm and r = 8 cm, i.e. a few per cent; 10 % is the bound.
TEST(SurfaceGeometry, SphereHasBothPrincipalCurvaturesMinusOneOverR) {
  Scene scene;
  const double r = 0.08;
  scene.shapes.push_back(shape(Shape::Kind::Sphere, at({0, 0, 0}), {r, 0, 0}, 1));
  const auto rendered = render(scene, {-0.8, 0, 0.0}, {0, 0, 0}, false);
  SurfaceGeometryParams params;
  params.stride = 2;
  SurfaceGeometry g;
  SurfaceEstimator(params).estimate(rendered.cloud, g);
  std::vector<double> kmin, kmax;
  for (const auto* s : facing_samples(g, rendered, 1))
    kmin.push_back(s->kappa_min), kmax.push_back(s->kappa_max);
  ASSERT_GT(kmin.size(), 100u);
  EXPECT_NEAR(median(kmin), -1.0 / r, 0.1 / r);
  EXPECT_NEAR(median(kmax), -1.0 / r, 0.1 / r);
}

// A cylinder: kappa_min = -1/r around it, kappa_max = 0 along the axis, whose direction is the
// direction of kappa_max.
TEST(SurfaceGeometry, CylinderCurvesAroundItsAxisOnly) {
  Scene scene;
  const double r = 0.05;
  scene.shapes.push_back(shape(Shape::Kind::Cylinder, at({0, 0, 0}), {r, r, 0.3}, 1));
  const auto rendered = render(scene, {-0.8, 0, 0.1}, {0, 0, 0}, false);
  SurfaceGeometryParams params;
  params.stride = 2;
  SurfaceGeometry g;
  SurfaceEstimator(params).estimate(rendered.cloud, g);
  const Vector3d axis_C = rendered.X_WC.rotation().conjugate() * Vector3d::UnitZ();
  std::vector<double> kmin, kmax, along;
  for (const auto* s : facing_samples(g, rendered, 1)) {
    kmin.push_back(s->kappa_min);
    kmax.push_back(s->kappa_max);
    along.push_back(std::abs(s->direction_max.cast<double>().dot(axis_C)));
  }
  ASSERT_GT(kmin.size(), 100u);
  EXPECT_NEAR(median(kmin), -1.0 / r, 0.1 / r);
  EXPECT_NEAR(median(kmax), 0.0, 0.1 / r);
  EXPECT_GT(median(along), 0.99);  // within 8 degrees
}

// With Kinect noise the curvature is noisy but its sign and magnitude survive: the median of a
// can's kappa_min stays within 30 % (noise of 1.5 mm over a 2 cm bandwidth).
TEST(SurfaceGeometry, NoisyCylinderKeepsItsCurvature) {
  Scene scene;
  const double r = 0.05;
  scene.shapes.push_back(shape(Shape::Kind::Cylinder, at({0, 0, 0}), {r, r, 0.3}, 1));
  const auto rendered = render(scene, {-0.8, 0, 0.1}, {0, 0, 0}, true);
  SurfaceGeometry g;
  SurfaceEstimator().estimate(rendered.cloud, g);
  std::vector<double> kmin;
  for (const auto* s : facing_samples(g, rendered, 1)) kmin.push_back(s->kappa_min);
  ASSERT_GT(kmin.size(), 30u);
  EXPECT_NEAR(median(kmin), -1.0 / r, 0.3 / r);
}

TEST(SurfaceGeometry, PlaneHasItsNormalAndNoCurvature) {
  Scene scene;
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0, 0, 0}), {0.01, 0.6, 0.6}, 1));
  const auto rendered = render(scene, {-1.2, 0.3, 0.4}, {0, 0, 0}, true);
  SurfaceGeometry g;
  SurfaceEstimator().estimate(rendered.cloud, g);
  const Vector3d n_C = rendered.X_WC.rotation().conjugate() * -Vector3d::UnitX();
  std::vector<double> angle, curvature;
  for (const auto* s : facing_samples(g, rendered, 1)) {
    angle.push_back(std::acos(std::min(1.0, s->normal.cast<double>().dot(n_C))) * 180.0 / M_PI);
    curvature.push_back(std::abs(s->kappa_min) + std::abs(s->kappa_max));
  }
  ASSERT_GT(angle.size(), 1000u);
  EXPECT_LT(median(angle), 2.0);
  // Kinect noise sigma ~ 2.5 mm at 1.3 m: a second derivative estimated over a bandwidth of
  // w ~ 3 cm has a noise of ~ sigma / w^2 ~ 3 1/m. 5 1/m is a quarter of a 5 cm can's 20 1/m.
  EXPECT_LT(median(curvature), 5.0);
}

// w(u) (eq. 5) grows with the layer range Gamma, i.e. with z^2.
TEST(SurfaceGeometry, BandwidthFollowsTheLayerRange) {
  SurfaceGeometryParams params;
  const DepthModel model;
  const SurfaceEstimator estimator(params, model);
  for (double z : {0.5, 1.0, 2.0, 4.0}) {
    const double g = model.layer_range(model.layer(z));
    EXPECT_NEAR(estimator.bandwidth(z), params.a0 + params.a1 * g, 1e-12) << z;
  }
  EXPECT_LT(estimator.bandwidth(0.5), estimator.bandwidth(2.0));
}

TEST(SurfaceGeometry, RejectsAnUnorganizedCloud) {
  afford::cloud::Cloud cloud;
  cloud.points.resize(100);
  cloud.points.width = 100;
  cloud.points.height = 1;
  SurfaceGeometry g;
  EXPECT_THROW(SurfaceEstimator().estimate(cloud, g), afford::InvalidInput);
  SurfaceGeometryParams zero_stride;
  zero_stride.stride = 0;
  EXPECT_THROW(SurfaceEstimator{zero_stride}, afford::InvalidInput);
}

// ---- Primitives ----

namespace {

// A wall, a disc-shaped plate (a valve-like wheel seen face on) and a square plate in front.
Scene plates_scene() {
  Scene scene;
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0.3, 0, 0}), {0.01, 1.2, 1.0}, 1));
  // Cylinder axes along world x (towards the camera): its face is a disc.
  const Pose3 disc(afford::geometry::rotation_from_z_and_x_hint(Vector3d::UnitX(), Vector3d::UnitY()),
                   {0, -0.3, 0});
  scene.shapes.push_back(shape(Shape::Kind::Cylinder, disc, {0.15, 0.15, 0.02}, 2));
  // The square's face 10 cm behind the disc's: not coplanar, so not merged with it.
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0.1, 0.3, 0}), {0.02, 0.14, 0.14}, 3));
  return scene;
}

const Primitive* majority_primitive(const std::vector<Primitive>& primitives, const Rendered& r,
                                    std::uint32_t object) {
  const Primitive* best = nullptr;
  std::size_t best_count = 0;
  for (const auto& p : primitives) {
    std::size_t n = 0;
    for (auto i : p.pixels) n += r.object[i] == object;
    if (n * 2 > p.pixels.size() && n > best_count) best = &p, best_count = n;
  }
  return best;
}

double polygon_area(const std::vector<Vector3d>& polygon, const Vector3d& normal) {
  Vector3d sum = Vector3d::Zero();
  for (std::size_t i = 0; i < polygon.size(); ++i) sum += polygon[i].cross(polygon[(i + 1) % polygon.size()]);
  return 0.5 * sum.dot(normal);  // positive when counter-clockwise about the normal
}

}  // namespace

TEST(Primitives, DiscIsCircularSquareIsNot) {
  const auto r = render(plates_scene(), {-1.2, 0, 0}, {0, 0, 0}, true);
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(r.cloud, std::nullopt, r.X_WC, frame);
  ASSERT_TRUE(frame.rejected.empty()) << frame.rejected;
  const auto* disc = majority_primitive(frame.primitives, r, 2);
  const auto* square = majority_primitive(frame.primitives, r, 3);
  ASSERT_NE(disc, nullptr);
  ASSERT_NE(square, nullptr);
  EXPECT_EQ(disc->type, Primitive::Type::Plane);
  EXPECT_GT(disc->circular, 0.8);
  EXPECT_LT(square->circular, 0.25);
  for (const auto* p : {disc, square}) {
    EXPECT_GT(p->planar, 0.9);
    EXPECT_EQ(p->cylindrical, 0.0);
    // Normal towards the camera: world -x.
    EXPECT_GT(p->normal().dot(-Vector3d::UnitX()), std::cos(2.0 * M_PI / 180.0));
  }
  // The square's extents: 28 cm on a side, less the pixels the boundary loses (one 2.4 mm pixel
  // each side at 1.2 m) — 1.5 cm covers it.
  EXPECT_NEAR(square->extents.x(), 0.28, 0.015);
  EXPECT_NEAR(square->extents.y(), 0.28, 0.015);
  EXPECT_NEAR(square->area, 0.28 * 0.28, 0.1 * 0.28 * 0.28);
  EXPECT_NEAR(disc->area, M_PI * 0.15 * 0.15, 0.1 * M_PI * 0.15 * 0.15);
}

TEST(Primitives, BoundaryIsACounterClockwisePolygonOnThePlane) {
  const auto r = render(plates_scene(), {-1.2, 0, 0}, {0, 0, 0}, true);
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(r.cloud, std::nullopt, r.X_WC, frame);
  const auto* square = majority_primitive(frame.primitives, r, 3);
  ASSERT_NE(square, nullptr);
  ASSERT_GE(square->boundary.size(), 4u);
  const Vector3d n = square->normal();
  const double d = square->parameters[3];
  for (const auto& b : square->boundary) EXPECT_NEAR(n.dot(b) + d, 0.0, 1e-6);
  const double area = polygon_area(square->boundary, n);
  EXPECT_GT(area, 0.0);  // counter-clockwise about the normal
  // The outer polygon of a full square encloses the area its pixels cover.
  EXPECT_NEAR(area, square->area, 0.1 * square->area);
  // World frame: the plane parameters agree with the pose.
  EXPECT_NEAR(n.dot(square->pose.translation()) + d, 0.0, 1e-9);
  EXPECT_NEAR(Vector3d(square->parameters[0], square->parameters[1], square->parameters[2]).dot(n), 1.0,
              1e-9);
}

// The synthetic table scene with IMU gravity: the table top is found in the world frame, its
// normal is up, and up(p) (eq. 3) is ~0 for it and ~pi/2 for a vertical face.
TEST(Primitives, TableTopIsUpInTheWorldFrame) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "table";
  afford::scene_source::FrameSource source(params);
  const auto frame_in = source.frame(0);
  const auto cloud = afford::cloud::decode(frame_in.cloud);
  ASSERT_TRUE(frame_in.linear_acceleration_C.has_value());
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(cloud, frame_in.linear_acceleration_C, source.X_WC(), frame);
  EXPECT_EQ(frame.up_source, UpSource::Imu);
  EXPECT_GT(frame.up_W.dot(Vector3d::UnitZ()), std::cos(0.5 * M_PI / 180.0));
  // The table top (world z = 0.75: the largest plane there) is a plane whose up(p) is below 2
  // degrees.
  const Primitive* top = nullptr;
  for (const auto& p : frame.primitives) {
    if (p.type == Primitive::Type::Plane && std::abs(p.pose.translation().z() - 0.75) < 0.02 &&
        (top == nullptr || p.pixels.size() > top->pixels.size())) {
      top = &p;
    }
  }
  ASSERT_NE(top, nullptr);
  EXPECT_LT(up_angle(*top), 2.0 * M_PI / 180.0);
  EXPECT_NEAR(top->up.dot(Vector3d::UnitZ()), 1.0, 1e-4);
  bool vertical = false;
  for (const auto& p : frame.primitives) {
    if (p.type == Primitive::Type::Plane && std::abs(up_angle(p) - M_PI / 2) < 5.0 * M_PI / 180.0)
      vertical = true;
  }
  EXPECT_TRUE(vertical);  // the box on the table shows a vertical face
}

// Boundary edges that are not free edges: the table top's rim facing the camera is free (beyond
// it the camera sees the top's front face and the floor, behind the plane's extension); the
// floor's boundary is mostly where it leaves the view or disappears behind the table and the
// steps of its legs, not where it ends.
TEST(Primitives, FreeEdgesAreToldFromOcclusionAndViewBoundaries) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "table";
  afford::scene_source::FrameSource source(params);
  const auto frame_in = source.frame(0);
  const auto cloud = afford::cloud::decode(frame_in.cloud);
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(cloud, frame_in.linear_acceleration_C, source.X_WC(), frame);
  const Primitive *top = nullptr, *floor = nullptr;
  for (const auto& p : frame.primitives) {
    if (p.type != Primitive::Type::Plane || p.normal().z() < 0.99) continue;
    if (std::abs(p.pose.translation().z() - 0.75) < 0.02) top = &p;
    if (std::abs(p.pose.translation().z()) < 0.02 && (floor == nullptr || p.area > floor->area)) floor = &p;
  }
  ASSERT_NE(top, nullptr);
  ASSERT_NE(floor, nullptr);
  for (const Primitive* p : {top, floor}) ASSERT_EQ(p->boundary_occluded.size(), p->boundary.size());
  // The top's rim nearest the camera (x = -0.5; the camera is at x = -1.1): free, by length.
  double front = 0.0, front_free = 0.0;
  for (std::size_t i = 0; i < top->boundary.size(); ++i) {
    const Vector3d a = top->boundary[i], b = top->boundary[(i + 1) % top->boundary.size()];
    if (std::max(a.x(), b.x()) > -0.45) continue;
    front += (b - a).norm();
    front_free += top->boundary_occluded[i] ? 0.0 : (b - a).norm();
  }
  ASSERT_GT(front, 0.5);  // most of the 0.8 m rim
  EXPECT_GT(front_free / front, 0.8);
  double length = 0.0, hidden = 0.0;
  for (std::size_t i = 0; i < floor->boundary.size(); ++i) {
    const double l = (floor->boundary[(i + 1) % floor->boundary.size()] - floor->boundary[i]).norm();
    length += l;
    hidden += floor->boundary_occluded[i] ? l : 0.0;
  }
  EXPECT_GT(hidden / length, 0.9);
}

// A real floor seen at a grazing angle (the NYU basement: the camera 1.46 m up, the floor out to
// 5 m): where its segmented region stops, more of the same floor goes on within its noise, which
// lies far "behind" the plane's extension along the rays but not beneath it. Those are view
// boundaries, not free edges where a hand could wrap around the floor: at most a tenth of its
// boundary is free (the synthetic floor above: likewise), where judged along the ray alone 28 %
// (7 of 25 m) was.
TEST(Primitives, AFloorSeenAtAGrazingAngleHasNoFreeEdgeWhereItGoesOn) {
  AFFORD_REQUIRE_DATA("nyu_depth_v2/depth.pgm");
  afford::scene_source::SceneSourceParams params;
  params.inputs = {data_path.string()};
  params.intrinsics = {582.6, 582.7, 313.0, 238.4};
  params.depth.kind = "kinect_disparity";
  afford::scene_source::FrameSource source(params);
  const auto frame_in = source.frame(0);
  ASSERT_TRUE(frame_in.X_WC.has_value()) << frame_in.pose_source;
  const auto cloud = afford::cloud::decode(frame_in.cloud);
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(cloud, std::nullopt, *frame_in.X_WC, frame);
  const Primitive* floor = nullptr;
  for (const auto& p : frame.primitives) {
    if (p.type != Primitive::Type::Plane || p.normal().z() < 0.98 ||
        std::abs(p.pose.translation().z()) > 0.05)
      continue;
    if (floor == nullptr || p.area > floor->area) floor = &p;
  }
  ASSERT_NE(floor, nullptr) << "no level plane at the floor's height";
  ASSERT_EQ(floor->boundary_occluded.size(), floor->boundary.size());
  double length = 0.0, free_length = 0.0;
  for (std::size_t i = 0; i < floor->boundary.size(); ++i) {
    const double l = (floor->boundary[(i + 1) % floor->boundary.size()] - floor->boundary[i]).norm();
    length += l;
    free_length += floor->boundary_occluded[i] ? 0.0 : l;
  }
  ASSERT_GT(length, 2.0) << "the floor's boundary";
  EXPECT_LT(free_length / length, 0.1) << free_length << " m of " << length << " m free";
}

// The valve scene's wheel — an 18 cm ring of 1.5 cm tube with thin spokes, a few pixels wide at
// 2 m, which no plane cell or cylinder fits — is found as a plate of its rim, spokes and hub, and
// the plate described as the ring it is: a torus about the wheel's axis. The veil of mixed pixels
// along the rim's silhouette must not cut the rim, so in every frame there is one, seen from the
// scene's camera, from straight in front (where mixed pixels below the rim stick out of its
// outline in some frames) and from three slanted poses: from the side above, where a 7-10 cm
// "cylinder" fits the tube's front along an arc (it lies flat on the plate's plane and joins
// it), and from high on either side, where the stem shows behind the hub and runs back to the
// wall (its points are left out of the plate's plane). Tolerances: the rim's pixels give its
// radii to a few millimetres (3.6 mm pixels at 1.9 m, their silhouette's mixed pixels); the
// other scenes hold no ring.
TEST(Primitives, AValveWheelOfThinPartsIsOneRing) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "valve";
  struct View {
    std::vector<double> camera;  // empty: the scene's
    std::uint64_t frames;
    double min_circular;  // the share of the rim's 72 sectors its pixels cover
    bool hub_apart;       // the hub's face may be a plate of its own (seen at a slant)
  };
  // Seen from in front or at a slant, in some frames a stretch of the rim holds no pixel of it
  // (0.88-0.89 covered).
  const std::vector<View> views = {{{}, 5, 0.9, false},
                                   {{-1.2, 0.0, 1.2}, 4, 0.85, false},
                                   {{-0.5, 0.5, 1.3}, 3, 0.85, true},
                                   {{0.0, -0.6, 1.6}, 3, 0.85, true},
                                   {{-0.3, -0.9, 1.8}, 3, 0.85, true}};
  PerceptionParams pp;
  pp.up = {0, 0, 1};
  PerceptionPipeline pipeline(pp);
  PerceptionFrame frame;
  const auto count_rings = [](const PerceptionFrame& f) {
    return std::count_if(f.primitives.begin(), f.primitives.end(),
                         [](const Primitive& p) { return p.type == Primitive::Type::Torus; });
  };
  for (const View& view : views) {
    afford::scene_source::SceneSourceParams from_params = params;
    from_params.camera_position = view.camera;
    afford::scene_source::FrameSource from(from_params);
    for (std::uint64_t k = 0; k < view.frames; ++k) {
      SCOPED_TRACE("camera " +
                   (view.camera.empty()
                        ? std::string("of the scene")
                        : std::to_string(view.camera[0]) + " " + std::to_string(view.camera[1]) + " " +
                              std::to_string(view.camera[2])) +
                   ", frame " + std::to_string(k));
      pipeline.process(afford::cloud::decode(from.frame(k).cloud), std::nullopt, from.X_WC(), frame);
      ASSERT_EQ(count_rings(frame), 1);
      const Primitive& ring =
          *std::find_if(frame.primitives.begin(), frame.primitives.end(),
                        [](const Primitive& p) { return p.type == Primitive::Type::Torus; });
      ASSERT_EQ(ring.parameters.size(), 8u);
      EXPECT_LT(
          (Vector3d(ring.parameters[0], ring.parameters[1], ring.parameters[2]) - Vector3d(1.05, 0.0, 1.2))
              .norm(),
          0.01);
      EXPECT_GT(-ring.parameters[3], std::cos(5.0 * M_PI / 180.0)) << "the axis, towards the camera";
      EXPECT_NEAR(ring.parameters[6], 0.18, 0.005);
      EXPECT_NEAR(ring.parameters[7], 0.015, 0.003);
      EXPECT_GT(ring.circular, view.min_circular);
      EXPECT_LT(ring.fit_residual, 0.005);
      for (const auto& p : frame.primitives) {
        const Vector3d t = p.pose.translation();
        const bool at_wheel = std::abs(t.x() - 1.05) < 0.03 && std::hypot(t.y(), t.z() - 1.2) < 0.1;
        const bool hub = std::hypot(t.y(), t.z() - 1.2) < 0.01 && p.area < 0.005;  // its 3 cm face
        EXPECT_FALSE(p.type == Primitive::Type::Plane && at_wheel && !(view.hub_apart && hub))
            << "a plate at the wheel besides the ring, area " << p.area;
      }
    }
  }
  afford::scene_source::FrameSource source(params);
  pp.find_plates = false;
  PerceptionPipeline without(pp);
  without.process(afford::cloud::decode(source.frame(0).cloud), std::nullopt, source.X_WC(), frame);
  EXPECT_EQ(count_rings(frame), 0);
  for (const auto& name : afford::scene_source::scene_names()) {
    if (name == "valve") continue;
    afford::scene_source::SceneSourceParams other;
    other.scene = name;
    afford::scene_source::FrameSource other_source(other);
    pipeline.process(afford::cloud::decode(other_source.frame(0).cloud), std::nullopt, other_source.X_WC(),
                     frame);
    EXPECT_EQ(count_rings(frame), 0) << name;
  }
}

TEST(Primitives, UpVectorPrecedenceImuThenConfiguredThenSupportPlane) {
  const Pose3 X_WC = afford::geometry::look_at({-1, 0, 1.5}, {0, 0, 0.7});
  Primitive floor;
  floor.type = Primitive::Type::Plane;
  floor.area = 2.0;
  const Vector3d up_C = X_WC.rotation().conjugate() * Vector3d::UnitZ();
  floor.pose =
      Pose3(afford::geometry::rotation_from_z_and_x_hint(up_C, Vector3d::UnitX()), Vector3d(0, 0, 2));
  Vector3d u;
  EXPECT_EQ(choose_up(Vector3d(0, -9.81, 0), Vector3d::UnitZ(), X_WC, {floor}, u), UpSource::Imu);
  EXPECT_TRUE(u.isApprox(-Vector3d::UnitY()));
  EXPECT_EQ(choose_up(std::nullopt, Vector3d::UnitZ(), X_WC, {floor}, u), UpSource::Configured);
  EXPECT_TRUE(u.isApprox(up_C, 1e-9));
  EXPECT_EQ(choose_up(std::nullopt, std::nullopt, X_WC, {floor}, u), UpSource::SupportPlane);
  EXPECT_TRUE(u.isApprox(up_C, 1e-9));
  EXPECT_EQ(choose_up(std::nullopt, std::nullopt, X_WC, {}, u), UpSource::None);
}

TEST(Primitives, CylinderAxisPointsUpAndShapeScoresTellItFromAPlane) {
  Scene scene;
  scene.shapes.push_back(shape(Shape::Kind::Cylinder, at({0, 0, 0.2}), {0.04, 0.04, 0.15}, 1));
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0, 0, 0.0}), {0.5, 0.5, 0.05}, 2));
  const auto r = render(scene, {-0.9, 0, 0.6}, {0, 0, 0.2}, true);
  PerceptionParams params;
  params.up = {0, 0, 1};
  PerceptionPipeline pipeline(params);
  PerceptionFrame frame;
  pipeline.process(r.cloud, std::nullopt, r.X_WC, frame);
  EXPECT_EQ(frame.up_source, UpSource::Configured);
  const auto* can = majority_primitive(frame.primitives, r, 1);
  ASSERT_NE(can, nullptr);
  ASSERT_EQ(can->type, Primitive::Type::Cylinder);
  EXPECT_GT(can->normal().dot(Vector3d::UnitZ()), std::cos(3.0 * M_PI / 180.0));  // axis up
  EXPECT_NEAR(can->parameters[6], 0.04, 0.005);
  EXPECT_GT(can->cylindrical, 0.8);
  EXPECT_LT(can->planar, 0.5);
  EXPECT_LT(can->circular, 0.1);  // 30 cm long, 8 cm across: a handle, not a knob
  // Its frame's x axis points from the axis towards the camera.
  const Vector3d to_camera = (r.X_WC.translation() - can->pose.translation()).normalized();
  EXPECT_GT(can->pose.rotation_matrix().col(0).dot(to_camera), 0.7);
}

// ---- Patches ----

namespace {

Scene patches_scene() {
  Scene scene;
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0, 0, -0.05}), {0.6, 0.6, 0.05}, 1));  // top at z = 0
  scene.shapes.push_back(shape(Shape::Kind::Cylinder, at({0, -0.15, 0.15}), {0.05, 0.05, 0.15}, 2));
  scene.shapes.push_back(shape(Shape::Kind::Sphere, at({0, 0.15, 0.08}), {0.08, 0, 0}, 3));
  return scene;
}

}  // namespace

TEST(SurfacePatches, LocalCurvatureFramesFollowTheSurface) {
  const auto r = render(patches_scene(), {-0.8, 0, 0.5}, {0, 0, 0.1}, false);
  PerceptionParams params;
  params.up = {0, 0, 1};
  params.surface.stride = 2;
  params.patches.seed_resolution = 0.04;
  PerceptionPipeline pipeline(params);
  PerceptionFrame frame;
  pipeline.process(r.cloud, std::nullopt, r.X_WC, frame);
  ASSERT_FALSE(frame.patches.empty());
  const Vector3d axis = Vector3d::UnitZ();
  std::size_t on_cylinder = 0, on_sphere = 0, on_table = 0;
  for (const auto& p : frame.patches) {
    const auto R = p.local_curvature_frame.rotation_matrix();
    // Patches seen face on (away from silhouettes, where neighbourhoods are one-sided).
    const bool facing = p.normal.dot((r.X_WC.translation() - p.centroid).normalized()) > 0.5;
    EXPECT_TRUE((R.transpose() * R).isIdentity(1e-9));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
    EXPECT_TRUE(R.col(2).isApprox(p.normal, 1e-9));
    EXPECT_TRUE(R.col(1).isApprox(p.direction_min, 1e-9));
    const Vector3d c_C = r.X_WC.inverse() * p.centroid;
    const std::uint32_t pixel_object = [&] {
      // The object under the centroid's pixel.
      const double f = 580.0;
      const int u = int(std::lround(f * c_C.x() / c_C.z() + 319.5)),
                v = int(std::lround(f * c_C.y() / c_C.z() + 239.5));
      if (u < 0 || v < 0 || u >= 640 || v >= 480) return 0u;
      return r.object[std::size_t(v) * 640 + u];
    }();
    if (!facing) continue;
    if (pixel_object == 2 && std::abs(p.normal.dot(axis)) < 0.3) {
      ++on_cylinder;
      // kappa_min runs around the can: its direction is perpendicular to the axis.
      EXPECT_LT(std::abs(p.direction_min.dot(axis)), 0.3);
      EXPECT_LT(p.kappa_min, -10.0);  // -1/r = -20
      // K = kappa_min kappa_max ~ 0 on the mantle — away from the rim at z = 0.3 and the crease
      // with the table at z = 0, which neighbourhoods of 2-3 cm and patches of 4 cm reach.
      if (p.centroid.z() > 0.06 && p.centroid.z() < 0.24) {
        EXPECT_LT(std::abs(p.gaussian_curvature), 0.3 * 400.0);
      }
    } else if (pixel_object == 3 && p.normal.dot((p.centroid - Vector3d(0, 0.15, 0.08)).normalized()) > 0.9) {
      ++on_sphere;
      EXPECT_NEAR(p.gaussian_curvature, 1.0 / (0.08 * 0.08), 0.3 / (0.08 * 0.08));
    } else if (pixel_object == 1 && std::abs(p.centroid.z()) < 0.005) {
      ++on_table;
      EXPECT_GT(p.normal.dot(axis), 0.999);
      EXPECT_NE(p.primitive_id, 0xFFFFFFFFu);  // lies on the table's plane
    }
  }
  EXPECT_GE(on_cylinder, 3u);
  EXPECT_GE(on_sphere, 3u);
  EXPECT_GE(on_table, 20u);
}

TEST(SurfacePatches, AreDeterministic) {
  const auto r = render(patches_scene(), {-0.8, 0, 0.5}, {0, 0, 0.1}, true);
  PerceptionPipeline a, b;
  PerceptionFrame fa, fb;
  a.process(r.cloud, std::nullopt, r.X_WC, fa);
  b.process(r.cloud, std::nullopt, r.X_WC, fb);
  ASSERT_EQ(fa.patches.size(), fb.patches.size());
  for (std::size_t i = 0; i < fa.patches.size(); ++i) {
    EXPECT_TRUE(fa.patches[i].centroid.isApprox(fb.patches[i].centroid));
    EXPECT_EQ(fa.patches[i].point_count, fb.patches[i].point_count);
  }
}

// ---- Bad input ----

TEST(Pipeline, BadCloudsGiveAnEmptyFrameWithAReason) {
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  afford::cloud::Cloud empty;
  pipeline.process(empty, std::nullopt, Pose3(), frame);
  EXPECT_EQ(frame.rejected, "empty cloud");

  afford::cloud::Cloud nan;
  nan.points.resize(640 * 480);
  nan.points.width = 640;
  nan.points.height = 480;
  for (auto& p : nan.points) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  pipeline.process(nan, std::nullopt, Pose3(), frame);
  EXPECT_EQ(frame.rejected, "no finite points");
  EXPECT_TRUE(frame.primitives.empty());

  afford::cloud::Cloud flat;
  flat.points.resize(1000);
  flat.points.width = 1000;
  flat.points.height = 1;
  pipeline.process(flat, std::nullopt, Pose3(), frame);
  EXPECT_NE(frame.rejected.find("unorganized"), std::string::npos) << frame.rejected;

  PerceptionParams small;
  small.max_points = 1000;
  PerceptionPipeline limited(small);
  limited.process(nan, std::nullopt, Pose3(), frame);
  EXPECT_NE(frame.rejected.find("max_points"), std::string::npos) << frame.rejected;
}

// Independent random depths per pixel: no surface anywhere, so no primitive — and no crash.
TEST(Pipeline, NoiseWithoutStructureGivesNoPrimitives) {
  afford::cloud::Cloud noise;
  noise.points.resize(640 * 480);
  noise.points.width = 640;
  noise.points.height = 480;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> depth(0.5f, 4.0f);
  for (std::size_t i = 0; i < noise.points.size(); ++i) {
    const float z = depth(rng);
    noise.points[i].x = (float(i % 640) - 319.5f) * z / 525.0f;
    noise.points[i].y = (float(i / 640) - 239.5f) * z / 525.0f;
    noise.points[i].z = z;
  }
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(noise, std::nullopt, Pose3(), frame);
  EXPECT_TRUE(frame.rejected.empty());
  EXPECT_TRUE(frame.primitives.empty());
}

TEST(Pipeline, RejectsMalformedParameters) {
  PerceptionParams bad_up;
  bad_up.up = {0, 0};
  EXPECT_THROW(PerceptionPipeline{bad_up}, afford::InvalidInput);
  PerceptionParams bad_pose;
  bad_pose.camera_pose = {0, 0, 0, 0, 0, 0, 2};
  EXPECT_THROW(PerceptionPipeline{bad_pose}, afford::InvalidInput);
  PerceptionParams pose;
  pose.camera_pose = {1, 2, 3, 0, 0, 0, 1};
  EXPECT_TRUE(PerceptionPipeline(pose).configured_camera_pose().translation().isApprox(Vector3d(1, 2, 3)));
}

// A ball on a table is a sphere of its radius, not a short cylinder over its cap: the segment's
// principal curvatures agree, so the sphere is tried first.
TEST(Primitives, BallIsASphere) {
  Scene scene;
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0, 0, -0.05}), {0.5, 0.5, 0.05}, 1));
  scene.shapes.push_back(shape(Shape::Kind::Sphere, at({0, 0, 0.07}), {0.07, 0, 0}, 2));
  const auto r = render(scene, {-0.8, 0, 0.5}, {0, 0, 0.05}, true);
  PerceptionParams params;
  params.up = {0, 0, 1};
  PerceptionPipeline pipeline(params);
  PerceptionFrame frame;
  pipeline.process(r.cloud, std::nullopt, r.X_WC, frame);
  const auto* ball = majority_primitive(frame.primitives, r, 2);
  ASSERT_NE(ball, nullptr);
  ASSERT_EQ(ball->type, Primitive::Type::Sphere);
  EXPECT_NEAR(ball->parameters[3], 0.07, 0.007);  // 10 %: RANSAC band 8 mm over a cap
  EXPECT_TRUE(Vector3d(ball->parameters[0], ball->parameters[1], ball->parameters[2])
                  .isApprox(Vector3d(0, 0, 0.07), 0.1));
  EXPECT_GT(ball->spherical, 0.8);
  EXPECT_EQ(ball->cylindrical, 0.0);
}

// A pack of seven bottles (7 cm cylinders standing side by side, hexagonally, on a table) looks
// like a bumpy dome, which a sphere of the pack's size fits within the RANSAC band over much of
// it. No sphere may stand for it, from the side or from above: the bottles are cylinders (seen
// from the side, the three of the front row, of their radius to 5 mm: the fits' band) or planes
// (their tops), and no curved primitive spans two of them (its pixels at least 90 % one bottle's).
TEST(Primitives, APackOfBottlesIsNoBall) {
  Scene scene;
  scene.shapes.push_back(shape(Shape::Kind::Box, at({0, 0, -0.05}), {0.5, 0.5, 0.05}, 1));
  const double r = 0.035, half = 0.12;
  std::uint32_t id = 2;
  scene.shapes.push_back(shape(Shape::Kind::Cylinder, at({0, 0, half}), {r, r, half}, id++));
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3;
    scene.shapes.push_back(shape(Shape::Kind::Cylinder, at({2 * r * std::cos(a), 2 * r * std::sin(a), half}),
                                 {r, r, half}, id++));
  }
  PerceptionParams params;
  params.up = {0, 0, 1};
  PerceptionPipeline pipeline(params);
  PerceptionFrame frame;
  for (const Vector3d& camera :
       {Vector3d(-0.8, 0, 0.6), Vector3d(-0.5, -0.3, 0.9), Vector3d(-0.2, 0.1, 1.0)}) {
    SCOPED_TRACE("camera at " + std::to_string(camera.x()) + " " + std::to_string(camera.y()) + " " +
                 std::to_string(camera.z()));
    const auto rendered = render(scene, camera, {0, 0, 0.15}, true);
    pipeline.process(rendered.cloud, std::nullopt, rendered.X_WC, frame);
    std::size_t bottles = 0;
    for (const auto& p : frame.primitives) {
      EXPECT_NE(p.type, Primitive::Type::Sphere) << "a sphere of radius " << p.parameters.back() << " m";
      if (p.type == Primitive::Type::Plane || p.pixels.empty()) continue;
      std::map<std::uint32_t, std::size_t> votes;
      for (auto i : p.pixels) votes[rendered.object[i]]++;
      std::size_t best = 0;
      for (const auto& [object, n] : votes) best = std::max(best, n);
      EXPECT_GE(double(best), 0.9 * double(p.pixels.size())) << "a curved primitive over several bottles";
      bottles += p.type == Primitive::Type::Cylinder && std::abs(p.parameters[6] - r) < 0.005;
    }
    if (camera.z() < 0.7) {
      EXPECT_GE(bottles, 3u);  // the front row's, which the others stand behind
    }
  }
}

// The buffers the pipeline reuses grow with the largest frame; release_buffers gives them back,
// and the next frame is processed exactly as before.
TEST(PerceptionPipeline, ReleasedBuffersGoAndTheNextFrameIsTheSame) {
  const auto scene = plates_scene();
  const auto X_WC = afford::geometry::look_at({-1.2, 0, 0}, {0, 0, 0});
  const auto capture = [&](std::uint32_t scale) {
    afford::scene_source::SensorModel sensor;
    sensor.noise = false;
    sensor.width *= scale;
    sensor.height *= scale;
    sensor.intrinsics = {sensor.intrinsics.fx * scale, sensor.intrinsics.fy * scale, (sensor.width - 1) / 2.0,
                         (sensor.height - 1) / 2.0};
    return afford::cloud::decode(afford::scene_source::simulate_sensor(
        afford::scene_source::render_exact(scene, X_WC, sensor), sensor, 7, 0));
  };
  const auto usual = capture(1), outsized = capture(2);
  PerceptionPipeline pipeline;
  PerceptionFrame first, big, after;
  pipeline.process(usual, std::nullopt, X_WC, first);
  ASSERT_TRUE(first.rejected.empty()) << first.rejected;
  const std::size_t usual_bytes = pipeline.retained_bytes();
  // Per pixel at least the plane labels and layers (8 bytes).
  EXPECT_GE(usual_bytes, 640u * 480u * 8u);
  pipeline.process(outsized, std::nullopt, X_WC, big);
  ASSERT_TRUE(big.rejected.empty()) << big.rejected;
  EXPECT_GE(pipeline.retained_bytes(), 3 * usual_bytes)
      << "four times the pixels: about four times the buffers";
  pipeline.release_buffers();
  EXPECT_EQ(pipeline.retained_bytes(), 0u);
  pipeline.process(usual, std::nullopt, X_WC, after);
  EXPECT_LE(pipeline.retained_bytes(), usual_bytes + usual_bytes / 4);
  ASSERT_EQ(after.primitives.size(), first.primitives.size());
  for (std::size_t i = 0; i < first.primitives.size(); ++i) {
    EXPECT_EQ(after.primitives[i].type, first.primitives[i].type);
    EXPECT_EQ(after.primitives[i].inlier_count, first.primitives[i].inlier_count);
    EXPECT_TRUE(after.primitives[i].pose.is_approx(first.primitives[i].pose, 1e-12));
  }
}

// An unorganized cloud (the table scene without its invalid points, in reverse order) is
// organized and perceived: the table top is found level at its height, as in the organized frame.
TEST(PerceptionPipeline, AnUnorganizedCloudIsOrganizedAndPerceived) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "table";
  afford::scene_source::FrameSource source(params);
  const auto frame_in = source.frame(0);
  const auto organized = afford::cloud::decode(frame_in.cloud);
  afford::cloud::Cloud unorganized;
  for (const auto& p : organized.points)
    if (std::isfinite(p.z)) unorganized.points.push_back(p);
  std::reverse(unorganized.points.points.begin(), unorganized.points.points.end());
  ASSERT_EQ(unorganized.points.height, 1u);
  PerceptionPipeline pipeline;
  PerceptionFrame frame;
  pipeline.process(unorganized, frame_in.linear_acceleration_C, source.X_WC(), frame);
  ASSERT_TRUE(frame.rejected.empty()) << frame.rejected;
  EXPECT_NE(frame.organized.find("organized as a"), std::string::npos);
  const Primitive* top = nullptr;
  for (const auto& p : frame.primitives) {
    if (p.type == Primitive::Type::Plane && std::abs(p.pose.translation().z() - 0.75) < 0.02 &&
        p.normal().z() > std::cos(2.0 * M_PI / 180.0))
      top = &p;
  }
  ASSERT_NE(top, nullptr) << "no level table top at 0.75 m among " << frame.primitives.size()
                          << " primitives (" << frame.organized << ")";
  // Its area as in the organized frame's (within 15 %: pixels lost to the z-buffer and holes).
  PerceptionFrame reference;
  pipeline.process(organized, frame_in.linear_acceleration_C, source.X_WC(), reference);
  for (const auto& p : reference.primitives) {
    if (p.type == Primitive::Type::Plane && std::abs(p.pose.translation().z() - 0.75) < 0.02 &&
        p.normal().z() > 0.999) {
      EXPECT_NEAR(top->area, p.area, 0.15 * p.area);
    }
  }
}

// The valve's rim in front of the wall leaves a veil of mixed pixels along its silhouette (the
// sensor model interpolates across depth edges, as a structured-light camera does); cells on it
// fit planes seen within a few degrees of edge-on, holding rim and wall pixels. Those are veils:
// the segmentation keeps them (so their pixels stay out of the plates and cylinders), but no
// primitive is one.
TEST(PerceptionPipeline, VeilsAlongDepthEdgesAreNoPrimitives) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "valve";
  afford::scene_source::FrameSource source(params);
  const auto cloud = afford::cloud::decode(source.frame(1).cloud);
  PerceptionParams perception;
  perception.up = {0, 0, 1};
  PerceptionPipeline pipeline(perception);
  PerceptionFrame frame;
  pipeline.process(cloud, std::nullopt, source.X_WC(), frame);
  ASSERT_TRUE(frame.rejected.empty()) << frame.rejected;
  std::size_t veils = 0;
  for (const auto& plane : pipeline.planes().planes) veils += plane.veil;
  EXPECT_GE(veils, 1u) << "the rim's veils are planes of the segmentation, flagged";
  const double cos_edge_on = std::cos(perception.planes.max_incidence_deg * M_PI / 180.0);
  const Eigen::Vector3d camera = source.X_WC().translation();
  for (const auto& p : frame.primitives) {
    if (p.type != Primitive::Type::Plane || p.inlier_count < 200) continue;
    // Plates (seen within 70 deg) and segmented planes alike face the camera by more than 10 deg.
    const Eigen::Vector3d ray = (p.pose.translation() - camera).normalized();
    EXPECT_GE(std::abs(p.normal().dot(ray)), cos_edge_on - 0.02)
        << "plane " << p.id << " of " << p.inlier_count << " px at " << p.pose.translation().transpose();
  }
}
