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
  for (const auto& plane : s.planes) out.push_back({DetectedPrimitive::Type::Plane, plane.pixels, plane.normal, 0.0});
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
    if (on * 2 > plane.pixels.size() && (table == nullptr || plane.pixels.size() > table->pixels.size())) table = &plane;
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
  DetectedPrimitive plane{DetectedPrimitive::Type::Plane, {}, Eigen::Vector3d(0, std::sin(0.01), std::cos(0.01)), 0};
  for (std::uint32_t i = 0; i < 550; ++i) plane.pixels.push_back(i);  // 550 table points ...
  for (std::uint32_t i = 600; i < 650; ++i) plane.pixels.push_back(i);  // ... and 50 of the object
  const FrameScore score = score_frame(cloud, truth, {plane}, 1);
  ASSERT_EQ(score.purities.size(), 1u);
  EXPECT_NEAR(score.purities[0], 550.0 / 600.0, 1e-12);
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
  for (const auto& [label, radius] : std::vector<std::pair<std::uint32_t, double>>{{90, 0.033}, {100, 0.045}}) {
    const afford::perception::CurvedPrimitive* match = nullptr;
    for (const auto& c : curved) {
      std::size_t on = 0;
      for (auto i : c.pixels) on += truth[i] == label;
      if (c.type == afford::perception::CurvedPrimitive::Type::Cylinder && 2 * on > c.pixels.size()) match = &c;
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
