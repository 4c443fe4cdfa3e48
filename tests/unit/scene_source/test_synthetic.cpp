// The synthetic scenes and the structured-light sensor model against exact geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/scene_source/source.hpp"
#include "afford/scene_source/synthetic.hpp"

using namespace afford::scene_source;
using afford::geometry::look_at;
using Eigen::Vector3d;

namespace {

// The "wall" scene seen head-on from 1 m: the wall's front face is the plane x = 1.0.
struct HeadOnWall {
  Scene scene = make_scene("wall");
  afford::geometry::Pose3 X_WC = look_at(Vector3d(0.0, 0.0, 1.2), Vector3d(1.0, 0.0, 1.2));
  SensorModel sensor;
};

}  // namespace

TEST(Synthetic, ExactRenderHitsTheAnalyticWall) {
  HeadOnWall w;
  const RayHits hits = render_exact(w.scene, w.X_WC, w.sensor);
  const std::size_t centre = 240 * 640 + 320;
  EXPECT_NEAR(hits.depth[centre], 1.0, 1e-5);
  EXPECT_EQ(hits.label[centre], 21u);  // object 2 (wall), part 1 (the -x face)
  EXPECT_NEAR(hits.cos_incidence[centre], 1.0, 1e-4);
  // Every wall pixel back-projects onto x = 1 in the world.
  w.sensor.noise = false;
  const auto cloud = afford::cloud::decode(simulate_sensor(hits, w.sensor, 1, 0));
  std::size_t checked = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (hits.label[i] != 21u) continue;
    const auto& p = cloud.points[i];
    const Vector3d p_W = w.X_WC * Vector3d(p.x, p.y, p.z);
    ASSERT_NEAR(p_W.x(), 1.0, 2e-6) << i;  // float32 coordinates at 1 m: ~1e-7 relative
    ++checked;
  }
  EXPECT_GT(checked, 100000u);
  EXPECT_DOUBLE_EQ(cloud.find_extra("label")->values[centre], 21.0);
}

TEST(Synthetic, DepthsFallOnIsoDisparityLayers) {
  HeadOnWall w;
  w.sensor.disparity_noise = 0.0;
  const RayHits hits = render_exact(w.scene, w.X_WC, w.sensor);
  const auto cloud = afford::cloud::decode(simulate_sensor(hits, w.sensor, 1, 0));
  const double fb = w.sensor.intrinsics.fx * w.sensor.baseline;
  std::size_t n = 0;
  for (const auto& p : cloud.points) {
    if (!std::isfinite(p.z)) continue;
    const double steps = fb / p.z * w.sensor.disparity_subpixel;  // an integer on a layer
    ASSERT_NEAR(steps, std::round(steps), 2e-3) << p.z;           // float32 depth: 1e-7 relative
    ++n;
  }
  EXPECT_GT(n, 100000u);
}

TEST(Synthetic, LayerRangeMatchesThePapersDepthModel) {
  // Whole-body paper, Fig. 3: at 605 mm the layer range Gamma(i) = Lambda^-1(i+1) - Lambda^-1(i-1)
  // (eq. 2) is 2 mm for an Xtion. Our model: two disparity steps of 1/8 px at f b = 43.5 px m.
  const SensorModel sensor;
  const double fb = sensor.intrinsics.fx * sensor.baseline;
  const double d = std::round(fb / 0.605 * 8.0) / 8.0;
  const double gamma = fb / (d - 1.0 / 8.0) - fb / (d + 1.0 / 8.0);
  EXPECT_NEAR(gamma, 0.002, 0.0003);
  EXPECT_NEAR(quantize_depth(0.605, sensor), 0.605, 0.5 * gamma);
}

TEST(Synthetic, DisparityNoiseHasTheModelledSpread) {
  HeadOnWall w;
  const RayHits hits = render_exact(w.scene, w.X_WC, w.sensor);
  const auto cloud = afford::cloud::decode(simulate_sensor(hits, w.sensor, 7, 0));
  // Centre region, where the wall is at z ~ 1 m: sigma_z = z^2 / (f b) * sigma_d = 1.15 mm from
  // noise, combined with quantization steps of 2.9 mm (uniform: 0.83 mm). Expect 1-2 mm.
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int v = 200; v < 280; ++v) {
    for (int u = 280; u < 360; ++u) {
      const std::size_t i = std::size_t(v) * 640 + u;
      const auto& p = cloud.points[i];
      if (!std::isfinite(p.z)) continue;
      const double residual = p.z - hits.depth[i];
      sum += residual;
      sum2 += residual * residual;
      ++n;
    }
  }
  ASSERT_GT(n, 6000);
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.0003);
  EXPECT_GT(sigma, 0.0008);
  EXPECT_LT(sigma, 0.0022);
}

TEST(Synthetic, NoiseIsSeededAndChangesPerFrame) {
  HeadOnWall w;
  const RayHits hits = render_exact(w.scene, w.X_WC, w.sensor);
  const auto a = simulate_sensor(hits, w.sensor, 5, 3);
  const auto b = simulate_sensor(hits, w.sensor, 5, 3);
  const auto c = simulate_sensor(hits, w.sensor, 5, 4);
  const auto d = simulate_sensor(hits, w.sensor, 6, 3);
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, c.data);
  EXPECT_NE(a.data, d.data);
}

TEST(Synthetic, GrazingAndEdgePixelsAreDropped) {
  const Scene scene = make_scene("table");
  SensorModel sensor;
  const auto X_WC = look_at(scene.camera_position, scene.camera_target);
  const RayHits hits = render_exact(scene, X_WC, sensor);
  const auto cloud = afford::cloud::decode(simulate_sensor(hits, sensor, 1, 0));
  const double cos_end = std::cos(sensor.grazing_end * M_PI / 180.0);
  std::size_t grazing = 0, grazing_kept = 0, hit = 0, kept = 0;
  for (std::size_t i = 0; i < hits.depth.size(); ++i) {
    if (hits.depth[i] <= 0) continue;
    ++hit;
    const bool valid = std::isfinite(cloud.points[i].z);
    kept += valid;
    if (hits.cos_incidence[i] < cos_end) {
      ++grazing;
      grazing_kept += valid;
    }
  }
  EXPECT_EQ(grazing_kept, 0u) << grazing << " grazing pixels";
  // Some, not most, of what the camera sees is lost (Kinect v1 on a table: a few percent).
  EXPECT_LT(kept, hit);
  EXPECT_GT(double(kept) / double(hit), 0.85);
}

TEST(Synthetic, EveryExpectedAffordanceRegionIsInViewOfTheDefaultCamera) {
  for (const auto& name : scene_names()) {
    const Scene scene = make_scene(name);
    SensorModel sensor;
    const auto X_WC = look_at(scene.camera_position, scene.camera_target);
    const RayHits hits = render_exact(scene, X_WC, sensor);
    const nlohmann::json gt = ground_truth(scene, X_WC, sensor, hits);
    EXPECT_EQ(gt["scene"], name);
    for (const auto& object : gt["objects"]) {
      if (object["expected_affordances"].empty()) continue;
      std::size_t visible = 0;
      for (const auto& p : object["primitives"]) visible += p.value("visible_pixels", 0u);
      EXPECT_GT(visible, 200u) << name << ": " << object["name"] << " is hardly in view";
    }
  }
  EXPECT_THROW(make_scene("kitchen"), afford::InvalidInput);
}

TEST(Synthetic, GroundTruthPrimitivesAndLabelsAreExact) {
  const Scene scene = make_scene("table");
  SensorModel sensor;
  const auto X_WC = look_at(scene.camera_position, scene.camera_target);
  const RayHits hits = render_exact(scene, X_WC, sensor);
  const nlohmann::json gt = ground_truth(scene, X_WC, sensor, hits);
  // The table top's upper face: label 24 (object 2, +z face), the plane z = 0.75.
  bool found = false;
  for (const auto& object : gt["objects"]) {
    if (object["name"] != "table_top") continue;
    EXPECT_NE(std::find(object["expected_affordances"].begin(), object["expected_affordances"].end(), "Sp"),
              object["expected_affordances"].end());
    for (const auto& p : object["primitives"]) {
      if (p["label"] != 24) continue;
      found = true;
      EXPECT_EQ(p["type"], "plane");
      EXPECT_NEAR(p["normal"][2].get<double>(), 1.0, 1e-12);
      EXPECT_NEAR(p["d"].get<double>(), -0.75, 1e-12);
      EXPECT_EQ(p["polygon"].size(), 4u);
      EXPECT_GT(p["visible_pixels"].get<int>(), 10000);
    }
  }
  EXPECT_TRUE(found);
  // The run-length labels decode to the render's labels.
  ASSERT_EQ(gt["labels_rle"].size(), 480u);
  for (std::size_t v = 0; v < 480; ++v) {
    const auto& row = gt["labels_rle"][v];
    std::size_t u = 0;
    for (std::size_t k = 0; k + 1 < row.size(); k += 2) {
      for (std::uint32_t c = 0; c < row[k + 1].get<std::uint32_t>(); ++c, ++u) {
        ASSERT_EQ(hits.label[v * 640 + u], row[k].get<std::uint32_t>());
      }
    }
    ASSERT_EQ(u, 640u);
  }
  // Gravity in the camera frame points along world up, as an IMU at rest measures.
  SceneSourceParams params;
  FrameSource source(params);
  const Frame frame = source.frame(0);
  ASSERT_TRUE(frame.linear_acceleration_C.has_value());
  const Vector3d up_W = source.X_WC().rotation() * *frame.linear_acceleration_C;
  EXPECT_NEAR(up_W.z(), 9.80665, 1e-9);
}

TEST(Synthetic, FrameSourceHonoursLoopCountAndCameraOverrides) {
  SceneSourceParams params;
  params.loop = false;
  FrameSource once(params);
  EXPECT_TRUE(once.has_frame(0));
  EXPECT_FALSE(once.has_frame(1));
  params.loop = true;
  params.count = 3;
  FrameSource three(params);
  EXPECT_TRUE(three.has_frame(2));
  EXPECT_FALSE(three.has_frame(3));
  params.camera_position = {0.0, 0.0, 2.0};
  params.camera_target = {0.0, 0.0, 0.0};  // straight down: parallel to up
  EXPECT_THROW(FrameSource{params}, afford::InvalidInput);
  params.camera_target = {1.0, 0.0};
  EXPECT_THROW(FrameSource{params}, afford::InvalidInput);
  params = SceneSourceParams{};
  params.rate_hz = 0.0;
  EXPECT_THROW(FrameSource{params}, afford::InvalidInput);
}
