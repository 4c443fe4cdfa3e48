// Cell-based plane segmentation and the evaluation metrics, on synthetic scenes with exact
// ground truth and on the labelled mOSD frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "afford/common/error.hpp"
#include "afford/perception/curved_primitives.hpp"
#include "afford/perception/evaluation.hpp"
#include "afford/perception/plane_segmentation.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "test_support.hpp"

using namespace afford::perception;
namespace fs = std::filesystem;

namespace {

afford::cloud::Cloud synthetic_frame(const std::string& scene, bool noise) {
  afford::scene_source::SceneSourceParams params;
  params.scene = scene;
  params.sensor.noise = noise;
  afford::scene_source::FrameSource source(params);
  return afford::cloud::decode(source.frame(0).cloud);
}

std::vector<std::uint32_t> labels_of(const afford::cloud::Cloud& cloud) {
  std::vector<std::uint32_t> truth(cloud.points.size());
  const auto* label = cloud.find_extra("label");
  for (std::size_t i = 0; i < truth.size(); ++i) truth[i] = static_cast<std::uint32_t>(label->values[i]);
  return truth;
}

std::vector<DetectedPrimitive> as_detected(const PlaneSegmentation& s) {
  std::vector<DetectedPrimitive> out;
  for (const auto& plane : s.planes)
    out.push_back({DetectedPrimitive::Type::Plane, plane.pixels, plane.normal, 0.0});
  return out;
}

}  // namespace

TEST(PlaneSegmentation, FindsTheWallAndFloorOfTheWallScene) {
  const auto cloud = synthetic_frame("wall", true);
  PlaneSegmentation s;
  PlaneSegmenter().segment(cloud, s);
  const auto truth = labels_of(cloud);
  const FrameScore score = score_frame(cloud, truth, as_detected(s), 0);
  // Two surfaces (the floor's top, label 14, and the wall's front, label 21), both covered and
  // nothing mixed: the planes are far apart in normal.
  ASSERT_GE(s.planes.size(), 2u);
  for (double purity : score.purities) EXPECT_GT(purity, 0.98);
  EXPECT_GT(score.coverage.at(14), 0.9);
  EXPECT_GT(score.coverage.at(21), 0.9);
}

TEST(PlaneSegmentation, TablePlaneMatchesTheSceneGeometry) {
  const auto cloud = synthetic_frame("table", true);
  afford::scene_source::SceneSourceParams params;
  afford::scene_source::FrameSource source(params);
  PlaneSegmentation s;
  PlaneSegmenter().segment(cloud, s);
  const auto truth = labels_of(cloud);
  // The table top (label 24) is the plane z = 0.75 in the world: its normal in the camera frame
  // is R_CW * (0, 0, 1).
  const Eigen::Vector3d up_C = source.X_WC().rotation().conjugate() * Eigen::Vector3d::UnitZ();
  const PlaneRegion* table = nullptr;
  for (const auto& plane : s.planes) {
    std::size_t on = 0;
    for (auto i : plane.pixels) on += truth[i] == 24;
    if (on * 2 > plane.pixels.size() && (table == nullptr || plane.pixels.size() > table->pixels.size()))
      table = &plane;
  }
  ASSERT_NE(table, nullptr);
  // Noise sigma ~3 mm at 1.4 m averaged over ~80000 points: the normal is good to far below 0.1 deg.
  EXPECT_LT(std::acos(std::min(1.0, table->normal.dot(up_C))) * 180.0 / M_PI, 0.1);
  const Eigen::Vector3d p_W = source.X_WC() * table->centroid;
  EXPECT_NEAR(p_W.z(), 0.75, 0.002);
  EXPECT_LT(table->rms, 0.005);
}

TEST(PlaneSegmentation, BadInputGivesNoPlanesOrAClearError) {
  PlaneSegmentation s;
  afford::cloud::Cloud empty;
  PlaneSegmenter().segment(empty, s);
  EXPECT_TRUE(s.planes.empty());
  afford::cloud::Cloud nan_cloud;
  nan_cloud.points.resize(64 * 48);
  nan_cloud.points.width = 64;
  nan_cloud.points.height = 48;
  for (auto& p : nan_cloud.points) p.x = p.y = p.z = std::nanf("");
  PlaneSegmenter().segment(nan_cloud, s);
  EXPECT_TRUE(s.planes.empty());
  afford::cloud::Cloud unorganized;
  unorganized.points.resize(100);
  unorganized.points.width = 100;
  unorganized.points.height = 1;
  EXPECT_THROW(PlaneSegmenter().segment(unorganized, s), afford::InvalidInput);
}

// The same wall seen from 2.2 m and more, where a pixel's depth scatters by 7 mm and more
// (sigma_1m z^2) and an 8-pixel cell's normal by 5 degrees and more: still one plane. It fell
// into 38 pieces when growing held every cell to max_normal_angle_deg, however uncertain its
// normal, and only pieces within merge_offset of each other's plane merged.
TEST(PlaneSegmentation, AFarWallIsOnePlane) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "wall";
  params.camera_position = {-1.2, -0.5, 1.5};
  afford::scene_source::FrameSource source(params);
  const auto cloud = afford::cloud::decode(source.frame(0).cloud);
  PlaneSegmentation s;
  PlaneSegmenter().segment(cloud, s);
  const auto truth = labels_of(cloud);
  std::size_t wall_pixels = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    wall_pixels += truth[i] == 21 && std::isfinite(cloud.points[i].z);
  ASSERT_GT(wall_pixels, 100000u);
  std::size_t pieces = 0, largest = 0;
  for (const auto& plane : s.planes) {
    std::size_t on_wall = 0;
    for (auto i : plane.pixels) on_wall += truth[i] == 21;
    if (plane.veil || on_wall < plane.pixels.size() / 2) continue;
    ++pieces;
    largest = std::max(largest, on_wall);
  }
  EXPECT_LE(pieces, 3u);
  EXPECT_GT(double(largest), 0.9 * double(wall_pixels));
  const FrameScore score = score_frame(cloud, truth, as_detected(s), 0);
  EXPECT_GT(score.coverage.at(21), 0.9);
  EXPECT_GT(double(score.majority_pixels), 0.98 * double(score.scored_pixels));
}

TEST(Evaluation, PurityCoverageAndTableError) {
  afford::cloud::Cloud cloud;
  cloud.points.resize(1000);
  cloud.points.width = 1000;
  cloud.points.height = 1;
  std::vector<std::uint32_t> truth(1000, 0);
  for (std::size_t i = 0; i < 1000; ++i) {
    auto& p = cloud.points[i];
    // Region 1: the plane z = 1 (i < 600); region 2: points above it.
    p.x = float(i % 30) * 0.01f;
    p.y = float(i / 30) * 0.01f;
    p.z = i < 600 ? 1.0f : 0.8f;
    truth[i] = i < 600 ? 1 : 2;
  }
  DetectedPrimitive plane{
      DetectedPrimitive::Type::Plane, {}, Eigen::Vector3d(0, std::sin(0.01), std::cos(0.01)), 0};
  for (std::uint32_t i = 0; i < 550; ++i) plane.pixels.push_back(i);    // 550 table points ...
  for (std::uint32_t i = 600; i < 650; ++i) plane.pixels.push_back(i);  // ... and 50 of the object
  const FrameScore score = score_frame(cloud, truth, {plane}, 1);
  ASSERT_EQ(score.purities.size(), 1u);
  EXPECT_NEAR(score.purities[0], 550.0 / 600.0, 1e-12);
  EXPECT_EQ(score.scored_pixels, 600u);
  EXPECT_EQ(score.majority_pixels, 550u);
  EXPECT_NEAR(score.coverage.at(1), 550.0 / 600.0, 1e-12);
  EXPECT_NEAR(score.coverage.at(2), 0.0, 1e-12);
  ASSERT_TRUE(score.table_normal_error_deg.has_value());
  EXPECT_NEAR(*score.table_normal_error_deg, 0.01 * 180.0 / M_PI, 1e-3);
  EXPECT_TRUE(score.table_found);
}

TEST(PlaneSegmentationRealData, MosdTablesAreFoundWithPurePlanes) {
  AFFORD_REQUIRE_DATA("mosd/learn");
  const fs::path& dir = data_path;
  const PlaneSegmenter segmenter;
  PlaneSegmentation s;
  std::vector<double> purities;
  for (const char* frame : {"learn0.pcd", "learn20.pcd", "learn30.pcd", "learn40.pcd"}) {
    const auto cloud = afford::cloud::decode(afford::scene_source::read_cloud_file((dir / frame).string()));
    segmenter.segment(cloud, s);
    const FrameScore score = score_frame(cloud, mosd_regions(cloud), as_detected(s), 1);
    ASSERT_TRUE(score.table_normal_error_deg.has_value()) << frame;
    // The target: the table within 1 degree of the plane through its labelled points.
    EXPECT_LT(*score.table_normal_error_deg, 1.0) << frame;
    EXPECT_GT(score.coverage.at(1), 0.8) << frame << ": the table's coverage";
    purities.insert(purities.end(), score.purities.begin(), score.purities.end());
  }
  double mean = 0;
  for (double p : purities) mean += p / double(purities.size());
  EXPECT_GT(mean, 0.95);  // the target for mean purity
}

TEST(CurvedPrimitives, CansOfTheTableSceneAreCylindersOfTheirRadius) {
  const auto cloud = synthetic_frame("table", true);
  PlaneSegmentation planes;
  PlaneSegmenter().segment(cloud, planes);
  std::vector<afford::perception::CurvedPrimitive> curved;
  afford::perception::CurvedPrimitiveFinder().find(cloud, planes, curved);
  const auto truth = labels_of(cloud);
  // can_small (object 9, side = label 90): r = 33 mm; can_large (object 10, label 100): r = 45 mm.
  for (const auto& [label, radius] :
       std::vector<std::pair<std::uint32_t, double>>{{90, 0.033}, {100, 0.045}}) {
    const afford::perception::CurvedPrimitive* match = nullptr;
    for (const auto& c : curved) {
      std::size_t on = 0;
      for (auto i : c.pixels) on += truth[i] == label;
      if (c.type == afford::perception::CurvedPrimitive::Type::Cylinder && 2 * on > c.pixels.size())
        match = &c;
    }
    ASSERT_NE(match, nullptr) << "no cylinder on label " << label;
    // The target for the radius error is 5 mm; a partial view with 2-3 mm depth noise.
    EXPECT_NEAR(match->radius, radius, 0.005) << label;
    // Upright cans: the axis is the world's up-vector.
    afford::scene_source::SceneSourceParams params;
    afford::scene_source::FrameSource source(params);
    const Eigen::Vector3d up_C = source.X_WC().rotation().conjugate() * Eigen::Vector3d::UnitZ();
    EXPECT_GT(std::abs(match->axis.dot(up_C)), std::cos(5.0 * M_PI / 180.0)) << label;
  }
}

namespace {

// A 320x240 pinhole view (f = 262.5 px) of a box's vertical edge pointing at the camera (two
// faces 5 cm wide at 45 degrees to the view, 20 cm tall) beside a can of radius 3 cm, both about
// 1 m away, with the depth noise of a Kinect there (1.5 mm); nothing else in view.
afford::cloud::Cloud crease_and_can(std::uint64_t seed) {
  afford::cloud::Cloud c;
  const int w = 320, h = 240;
  const double f = 262.5, cx = 159.5, cy = 119.5, sigma = 0.0015;
  c.points.width = w;
  c.points.height = h;
  c.points.resize(std::size_t(w) * h);
  const Eigen::Vector3d edge(-0.1, 0.0, 1.0), can(0.1, 0.0, 1.03);
  const double s = std::sqrt(0.5), r = 0.03, half_height = 0.1;
  const Eigen::Vector3d face_dir[2] = {{-s, 0.0, s}, {s, 0.0, s}};
  std::uint64_t state = seed;
  const auto gaussian = [&] {  // Box-Muller on a 64-bit LCG
    const auto uniform = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return (double(state >> 11) + 0.5) / double(1ull << 53);
    };
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
  };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray((u - cx) / f, (v - cy) / f, 1.0);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& d : face_dir) {  // a face: edge + a d + b y, a in [0, 5 cm]
        const Eigen::Vector3d n = d.cross(Eigen::Vector3d::UnitY());
        const double t = n.dot(edge) / n.dot(ray);
        const Eigen::Vector3d x = t * ray;
        const double along = (x - edge).dot(d);
        if (t > 0 && along >= 0.0 && along <= 0.05 && std::abs(x.y()) <= half_height)
          best = std::min(best, t);
      }
      // The can: (t ray - can) across y has length r.
      const double a = ray.x() * ray.x() + ray.z() * ray.z(),
                   b = -2.0 * (ray.x() * can.x() + ray.z() * can.z()),
                   k = can.x() * can.x() + can.z() * can.z() - r * r, disc = b * b - 4 * a * k;
      if (disc >= 0.0) {
        const double t = (-b - std::sqrt(disc)) / (2 * a);
        if (std::abs(t * ray.y()) <= half_height) best = std::min(best, t);
      }
      auto& p = c.points[std::size_t(v) * w + u];
      if (!std::isfinite(best)) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const double z = best + sigma * gaussian();  // depth noise along z
      p.x = float(ray.x() * z), p.y = float(ray.y() * z), p.z = float(z);
    }
  }
  return c;
}

// The cylinders the finder reports when every pixel is a candidate (no planes).
std::vector<CurvedPrimitive> cylinders_of(const afford::cloud::Cloud& cloud, double max_crease_ratio) {
  PlaneSegmentation planes;
  planes.labels.assign(cloud.points.size(), -1);
  CurvedPrimitiveParams params;
  params.max_crease_ratio = max_crease_ratio;
  std::vector<CurvedPrimitive> curved, cylinders;
  CurvedPrimitiveFinder(params).find(cloud, planes, curved);
  for (auto& c : curved) {
    if (c.type == CurvedPrimitive::Type::Cylinder) cylinders.push_back(std::move(c));
  }
  return cylinders;
}

}  // namespace

TEST(CurvedPrimitives, ABoxEdgeIsNoCylinderACanBesideItIs) {
  // Without the crease test RANSAC takes the edge for a cylinder of a few centimetres in some of
  // the seeds; with it, never, and the can stays (its radius within 5 mm: the evaluation's mark).
  int creases_taken_without = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const auto cloud = crease_and_can(seed);
    for (const auto& c : cylinders_of(cloud, 0.0)) creases_taken_without += c.point.x() < 0.0;
    const auto cylinders = cylinders_of(cloud, CurvedPrimitiveParams{}.max_crease_ratio);
    int cans = 0;
    for (const auto& c : cylinders) {
      EXPECT_GT(c.point.x(), 0.0) << "seed " << seed << ": a cylinder of radius " << c.radius
                                  << " on the box's edge";
      if (c.point.x() > 0.0) {
        ++cans;
        EXPECT_NEAR(c.radius, 0.03, 0.005) << "seed " << seed;
      }
    }
    EXPECT_EQ(cans, 1) << "seed " << seed;
  }
  EXPECT_GT(creases_taken_without, 0) << "the scene does not provoke the false fit it is meant to test";
}

TEST(PlaneSegmentation, NoPlaneBridgesAnEdgeAlongTheImageRows) {
  // A cell that an edge cuts along its rows (the table's far edge above the floor, an object's
  // top edge in front of the table) holds two parallel strips of points at two depths, which a
  // plane tilted between them fits exactly; the steps between horizontal neighbours do not see
  // the edge, the steps down its columns do. Such cells grew into a plane of 433 pixels holding
  // table top, floor and an object with none of them a majority (purity 0.45). Every plane must
  // be mostly one surface.
  const auto cloud = synthetic_frame("table", true);
  PlaneSegmentation s;
  PlaneSegmenter().segment(cloud, s);
  const FrameScore score = score_frame(cloud, labels_of(cloud), as_detected(s), 0);
  ASSERT_FALSE(score.purities.empty());
  for (double purity : score.purities) EXPECT_GT(purity, 0.5);
}
