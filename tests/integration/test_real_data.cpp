// Every real frame in ../shared/data (or $AFFORD_DATA_DIR) through scene_source's readers,
// checked against the facts of that folder's README. Skipped, with a message, when absent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "afford/common/point_cloud.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "test_support.hpp"

using namespace afford::scene_source;
namespace fs = std::filesystem;

namespace {

struct Bounds {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(1e9f), max = Eigen::Vector3f::Constant(-1e9f);
  std::size_t finite = 0;
};

Bounds bounds_of(const afford::cloud::Cloud& c) {
  Bounds b;
  for (const auto& p : c.points) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    const Eigen::Vector3f v(p.x, p.y, p.z);
    b.min = b.min.cwiseMin(v);
    b.max = b.max.cwiseMax(v);
    ++b.finite;
  }
  return b;
}

}  // namespace

TEST(RealData, MosdLearnFramesAreOrganizedLabelledTabletops) {
  AFFORD_REQUIRE_DATA("mosd/learn");
  const auto files = list_directory_frames(data_path.string());
  ASSERT_EQ(files.size(), 45u) << "the README lists 45 learn frames";
  for (const auto& file : files) {
    const auto cloud = afford::cloud::decode(read_cloud_file(file));
    ASSERT_EQ(cloud.points.width, 640u) << file;
    ASSERT_EQ(cloud.points.height, 480u) << file;
    const auto* label = cloud.find_extra("label");
    ASSERT_NE(label, nullptr) << file;
    EXPECT_TRUE(cloud.has_color) << file;
    const Bounds b = bounds_of(cloud);
    EXPECT_GT(b.finite, 30000u) << file;
    // A tabletop seen by a Kinect v1: depths inside its range, metres, camera frame.
    EXPECT_GT(b.min.z(), 0.4f) << file;
    EXPECT_LT(b.max.z(), 3.5f) << file;
    std::size_t table = 0, objects = 0;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const double l = label->values[i];
      const bool finite = std::isfinite(cloud.points[i].z);
      if (l >= 1 && l <= 9) ++table;
      if (l >= 20) ++objects;
      if (!finite) {
        EXPECT_EQ(l, 0.0) << file << ": a label on an invalid point";
      }
    }
    EXPECT_GT(table, 5000u) << file << ": labels 1..9 are the supporting table";
    EXPECT_GT(objects, 500u) << file << ": labels 20+ are the objects";
  }
}

TEST(RealData, PclClassicScenes) {
  AFFORD_REQUIRE_DATA("pcl");
  for (const char* name : {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    const auto cloud = afford::cloud::decode(read_cloud_file((data_path / name).string()));
    EXPECT_EQ(cloud.points.width, 640u) << name;
    EXPECT_EQ(cloud.points.height, 480u) << name;
    EXPECT_TRUE(cloud.has_color) << name;
    const Bounds b = bounds_of(cloud);
    EXPECT_GT(b.finite, 100000u) << name;
    EXPECT_GT(b.min.z(), 0.3f) << name;
    EXPECT_LT(b.max.z(), 10.0f) << name;
  }
}

TEST(RealData, GrabberDepthTiffsReprojectToTheirPcdExactly) {
  AFFORD_REQUIRE_DATA("pcl/grabber_sequences");
  const auto tiffs = list_directory_frames((data_path / "tiff").string());
  ASSERT_EQ(tiffs.size(), 3u);  // three consecutive frames; the RGB TIFFs are skipped
  for (const auto& tiff : tiffs) {
    const std::string stem = fs::path(tiff).stem().string();  // frame_..._depth
    const std::string frame = stem.substr(0, stem.size() - std::string("_depth").size());
    const std::string xml = (data_path / "intrinsics" / (frame + ".xml")).string();
    const Intrinsics k = read_grabber_intrinsics(xml);
    EXPECT_DOUBLE_EQ(k.fx, 525.0);
    DepthEncoding encoding;
    encoding.scale = read_grabber_depth_scale(xml);
    const auto from_tiff = afford::cloud::decode(read_depth_image(tiff, k, encoding));
    const auto from_pcd =
        afford::cloud::decode(read_cloud_file((data_path / "pcd" / (frame + ".pcd")).string()));
    ASSERT_EQ(from_tiff.points.size(), from_pcd.points.size()) << frame;
    std::size_t compared = 0, mismatched_validity = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < from_tiff.points.size(); ++i) {
      const auto& a = from_tiff.points[i];
      const auto& b = from_pcd.points[i];
      const bool fa = std::isfinite(a.z), fb = std::isfinite(b.z);
      if (fa != fb) {
        ++mismatched_validity;
        continue;
      }
      if (!fa) continue;
      worst = std::max(
          {worst, double(std::abs(a.x - b.x)), double(std::abs(a.y - b.y)), double(std::abs(a.z - b.z))});
      ++compared;
    }
    EXPECT_GT(compared, 200000u) << frame;
    EXPECT_EQ(mismatched_validity, 0u) << frame;
    // "Exactly": both are float32 computations of the same formula; allow a few ulps at 4 m.
    EXPECT_LT(worst, 2e-6) << frame;
  }
}

TEST(RealData, StairsKinect2InvalidZerosBecomeNanAndImuShowsGravity) {
  AFFORD_REQUIRE_DATA("stairs_kinect2");
  for (const char* frame : {"0000", "0001"}) {
    const auto cloud =
        afford::cloud::decode(read_cloud_file((data_path / (std::string(frame) + "_cloud.pcd")).string()));
    EXPECT_EQ(cloud.points.width, 512u);
    EXPECT_EQ(cloud.points.height, 424u);
    EXPECT_FALSE(cloud.points.is_dense) << "the header claims dense; the (0,0,0) points are not";
    const Bounds b = bounds_of(cloud);
    EXPECT_LT(b.finite, cloud.points.size());
    EXPECT_GT(b.finite, 50000u);
    for (const auto& p : cloud.points) {
      if (std::isfinite(p.x)) {
        ASSERT_FALSE(p.x == 0.0f && p.y == 0.0f && p.z == 0.0f);
      }
    }
    // Kinect v2 range: 0.5-8 m (the frame is rotated, so check the distance, not z).
    const float reach = std::max(b.max.cwiseAbs().maxCoeff(), b.min.cwiseAbs().maxCoeff());
    EXPECT_LT(reach, 8.5f);
    const Eigen::Vector3d g = read_imu_acceleration((data_path / (std::string(frame) + "_imu.txt")).string());
    EXPECT_NEAR(g.norm(), 9.81, 0.5) << "an IMU at rest measures 1 g";
  }
}

TEST(RealData, TumFrameWithFreiburg3Intrinsics) {
  AFFORD_REQUIRE_DATA("tum_rgbd");
  Intrinsics k{535.4, 539.2, 320.1, 247.6};
  DepthEncoding encoding;
  encoding.scale = 1.0 / 5000.0;
  const auto cloud = afford::cloud::decode(
      read_depth_image((data_path / "depth.png").string(), k, encoding, (data_path / "color.png").string()));
  EXPECT_EQ(cloud.points.width, 640u);
  EXPECT_EQ(cloud.points.height, 480u);
  EXPECT_TRUE(cloud.has_color);
  const Bounds b = bounds_of(cloud);
  EXPECT_GT(b.finite, 150000u);
  EXPECT_GT(b.min.z(), 0.3f);
  EXPECT_LT(b.max.z(), 10.0f);
}

TEST(RealData, NyuRawDisparityFrame) {
  AFFORD_REQUIRE_DATA("nyu_depth_v2");
  Intrinsics k{582.6, 582.7, 313.0, 238.4};
  DepthEncoding encoding;
  encoding.kind = "kinect_disparity";
  const auto cloud = afford::cloud::decode(read_depth_image((data_path / "depth.pgm").string(), k, encoding));
  EXPECT_EQ(cloud.points.width, 640u);
  EXPECT_EQ(cloud.points.height, 480u);
  const Bounds b = bounds_of(cloud);
  EXPECT_GT(b.finite, 150000u);
  // z = 351.3 / (1092.5 - raw) for raw < 1092: never nearer than 351.3 / 1092.5 = 0.32 m.
  EXPECT_GT(b.min.z(), 0.32f);
  EXPECT_LT(b.max.z(), 10.0f);
}
