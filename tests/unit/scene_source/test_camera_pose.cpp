// A world frame for files without one: the camera pose from a configured value, a PCD's
// VIEWPOINT, or the support plane in view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/scene_source/camera_pose.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "test_support.hpp"

using namespace afford::scene_source;
using afford::geometry::Pose3;
using Eigen::Vector3d;
namespace fs = std::filesystem;

namespace {

constexpr double kDegree = M_PI / 180.0;

double angle(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// One noisy frame of a synthetic scene with the camera's true pose.
Frame synthetic_frame(const std::string& scene) {
  SceneSourceParams params;
  params.scene = scene;
  FrameSource source(params);
  return source.frame(0);
}

std::string temp_file(const std::string& name) {
  return (fs::temp_directory_path() / ("afford_camera_pose_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

}  // namespace

// Where the floor is in view, the estimate's up is the world's within the plane fit's accuracy
// (thousands of points with millimetre noise: well under a degree) and the camera's height above
// the floor is its true height within 2 cm (the depth noise at 2-3 m averaged over the plane).
// The ladder scene's camera looks almost level at a wall: its floor is 3 % of the view, a strip
// 4-8 m away seen at a grazing angle, where the sensor's depth steps tilt the local normals by
// several degrees. There no estimate is better than a wrong one: none is given.
TEST(CameraPoseEstimate, FindsUpAndHeightFromTheFloorOfEverySyntheticScene) {
  for (const auto& scene : scene_names()) {
    const Frame frame = synthetic_frame(scene);
    ASSERT_TRUE(frame.X_WC) << scene;
    const Vector3d true_up_C = frame.X_WC->rotation().conjugate() * Vector3d::UnitZ();
    const auto estimate = estimate_camera_pose(frame.cloud, std::nullopt, CameraPoseEstimation{});
    if (scene == "ladder") {
      EXPECT_FALSE(estimate) << estimate->describe();
      continue;
    }
    ASSERT_TRUE(estimate) << scene;
    EXPECT_EQ(estimate->up_from, "support plane") << scene;
    EXPECT_LT(angle(estimate->up_C, true_up_C), 1.0 * kDegree) << scene << ": " << estimate->describe();
    EXPECT_NEAR(estimate->height, frame.X_WC->translation().z(), 0.02)
        << scene << ": " << estimate->describe();
    // The world frame built from it: z up, the camera straight above the origin, looking along +x.
    const Pose3& X_WC = estimate->X_WC;
    EXPECT_LT(angle(X_WC.rotation() * estimate->up_C, Vector3d::UnitZ()), 1e-9) << scene;
    EXPECT_NEAR(X_WC.translation().x(), 0.0, 1e-12);
    EXPECT_NEAR(X_WC.translation().y(), 0.0, 1e-12);
    const Vector3d optical_W = X_WC.rotation() * Vector3d::UnitZ();
    EXPECT_NEAR(optical_W.y(), 0.0, 1e-9) << scene;
    EXPECT_GT(optical_W.x(), 0.0) << scene;
    // The same pitch as the true camera: only the yaw about up and the origin on the floor differ.
    EXPECT_NEAR(optical_W.z(), (frame.X_WC->rotation() * Vector3d::UnitZ()).z(), std::sin(1.0 * kDegree))
        << scene;
  }
}

// With an IMU, up is gravity's and the plane only gives the height; a plane that gravity says is
// tilted beyond imu_max_angle does not count.
TEST(CameraPoseEstimate, AnImuGivesUpAndThePlaneTheHeight) {
  const Frame frame = synthetic_frame("table");
  const Vector3d true_up_C = frame.X_WC->rotation().conjugate() * Vector3d::UnitZ();
  // An accelerometer 3 degrees off: the estimate follows it, not the floor.
  const Vector3d tilted = Eigen::AngleAxisd(3.0 * kDegree, Vector3d::UnitX()) * true_up_C * 9.81;
  const auto estimate = estimate_camera_pose(frame.cloud, tilted, CameraPoseEstimation{});
  ASSERT_TRUE(estimate);
  EXPECT_EQ(estimate->up_from, "IMU");
  EXPECT_LT(angle(estimate->up_C, tilted), 1e-9);
  // Height along gravity's up: the floor's distance over cos(3 deg).
  EXPECT_NEAR(estimate->height, frame.X_WC->translation().z(), 0.03);
  // An IMU mounted upside down (gravity's up where the floor's down is): the camera would see the
  // floor from below, so no plane in view is one to stand on.
  EXPECT_FALSE(estimate_camera_pose(frame.cloud, Vector3d(-9.81 * true_up_C), CameraPoseEstimation{}));
}

// A wall facing the camera and nothing else: no support plane, no pose, and the source says why.
TEST(CameraPoseEstimate, NoPlaneToStandOnGivesNoPoseAndTheReason) {
  afford::cloud::Cloud c;
  c.points = pcl::PointCloud<pcl::PointXYZRGBA>(160, 120);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      auto& p = c.points.at(u, v);
      p.x = (u - 80) * 0.01f, p.y = (v - 60) * 0.01f, p.z = 2.0f;
    }
  const auto message = afford::cloud::encode(c);
  EXPECT_FALSE(estimate_camera_pose(message, std::nullopt, CameraPoseEstimation{}));
  const std::string path = temp_file("wall.pcd");
  write_pcd_file(message, Pose3::identity(), path);
  SceneSourceParams params;
  params.inputs = {path};
  FrameSource source(params);
  const Frame frame = source.frame(0);
  EXPECT_FALSE(frame.X_WC);
  EXPECT_TRUE(frame.first_read);
  EXPECT_NE(frame.pose_source.find("no plane facing the camera's up"), std::string::npos)
      << frame.pose_source;
  EXPECT_FALSE(source.frame(1).first_read);
  fs::remove(path);
}

// The order of precedence for a file: configured pose, then a VIEWPOINT that is not the
// identity, then the estimate. The pose is found once per file, not per frame.
TEST(CameraPoseEstimate, ConfiguredPoseThenViewpointThenEstimate) {
  const Frame synthetic = synthetic_frame("staircase");
  const std::string plain = temp_file("plain.pcd"), viewpoint = temp_file("viewpoint.pcd");
  write_pcd_file(synthetic.cloud, Pose3::identity(), plain);
  write_pcd_file(synthetic.cloud, *synthetic.X_WC, viewpoint);
  SceneSourceParams params;
  params.inputs = {plain, viewpoint};
  {
    FrameSource source(params);
    const Frame a = source.frame(0);
    ASSERT_TRUE(a.X_WC);
    EXPECT_EQ(a.pose_source.rfind("estimated: up from the support plane", 0), 0u) << a.pose_source;
    EXPECT_NEAR(a.X_WC->translation().z(), synthetic.X_WC->translation().z(), 0.02);
    const Frame b = source.frame(1);
    ASSERT_TRUE(b.X_WC);
    EXPECT_EQ(b.pose_source, "the PCD's VIEWPOINT");
    // written with 9 significant digits
    EXPECT_TRUE(b.X_WC->is_approx(*synthetic.X_WC, 1e-6));
    EXPECT_TRUE(source.frame(2).X_WC->is_approx(*a.X_WC, 0.0));  // the first file again, its pose kept
  }
  params.camera_pose = {1, 2, 3, 0, 0, 0, 1};
  {
    FrameSource source(params);
    for (std::uint64_t i : {0, 1}) {
      const Frame f = source.frame(i);
      ASSERT_TRUE(f.X_WC);
      EXPECT_TRUE(f.X_WC->is_approx(Pose3(Eigen::Quaterniond::Identity(), Vector3d(1, 2, 3))));
      EXPECT_EQ(f.pose_source, "camera_pose (configured)");
    }
  }
  params.camera_pose.clear();
  params.pose_estimation.enabled = false;
  EXPECT_FALSE(FrameSource(params).frame(0).X_WC);
  params.pose_estimation.enabled = true;
  params.pose_estimation.support_height = 0.75;
  const Frame raised = FrameSource(params).frame(0);
  EXPECT_NEAR(raised.X_WC->translation().z(), synthetic.X_WC->translation().z() + 0.75, 0.02);
  // Bad parameters are refused by name before any file is read.
  params.pose_estimation.max_tilt = 95.0;
  EXPECT_NE(afford::test::invalid_input_message([&] { FrameSource{params}; }).find("max_tilt"),
            std::string::npos);
  params.pose_estimation.max_tilt = 60.0;
  params.camera_pose = {1, 2, 3, 0, 0, 0};
  EXPECT_NE(afford::test::invalid_input_message([&] { FrameSource{params}; }).find("camera_pose"),
            std::string::npos);
  fs::remove(plain);
  fs::remove(viewpoint);
}

TEST(CameraPoseEstimate, AViewpointThatIsNoPoseIsRefusedNamingTheLine) {
  const std::string path = temp_file("bad_viewpoint.pcd");
  for (const char* viewpoint : {"0 0 0 2 0 0 0", "0 0 nan 1 0 0 0", "0 0 x 1 0 0 0"}) {
    std::ofstream(path)
        << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
           "VIEWPOINT "
        << viewpoint << "\nPOINTS 1\nDATA ascii\n0 0 1\n";
    const std::string message = afford::test::invalid_input_message([&] { read_cloud_file(path); });
    EXPECT_NE(message.find(path + ":8: VIEWPOINT"), std::string::npos) << viewpoint << ": " << message;
  }
  fs::remove(path);
}

// On a real tabletop scan (mOSD learn0, Kinect class sensor, floor cropped away) the support
// plane found is the labelled table: its points lie at the table height the estimate gives a
// table top seen from 0.6 m, within the sensor's noise (the data's own note: the table fits one
// plane to 1 cm).
TEST(CameraPoseEstimate, TheTableOfARealScanIsTheSupportPlane) {
  AFFORD_REQUIRE_DATA("mosd/learn/learn0.pcd");
  SceneSourceParams params;
  params.inputs = {data_path.string()};
  FrameSource source(params);
  const Frame frame = source.frame(0);
  ASSERT_TRUE(frame.X_WC) << frame.pose_source;
  const afford::cloud::Cloud cloud = afford::cloud::decode(frame.cloud);
  const auto* label = cloud.find_extra("label");
  ASSERT_NE(label, nullptr);
  std::vector<double> heights;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& p = cloud.points[i];
    const int l = int(label->values[i]);
    if (!std::isfinite(p.z) || l < 1 || l > 9) continue;
    heights.push_back((*frame.X_WC * Vector3d(p.x, p.y, p.z)).z());
  }
  ASSERT_GT(heights.size(), 10000u);
  std::sort(heights.begin(), heights.end());
  EXPECT_NE(frame.pose_source.find("taken for a table top at 0.72 m"), std::string::npos)
      << frame.pose_source;
  const double table = CameraPoseEstimation{}.table_height;
  EXPECT_NEAR(heights[heights.size() / 2], table, 0.01) << frame.pose_source;
  EXPECT_NEAR(heights[heights.size() / 20], table, 0.02) << frame.pose_source;
  EXPECT_NEAR(heights[heights.size() * 19 / 20], table, 0.02) << frame.pose_source;
  // Told it is the floor, the estimate puts it at 0.
  params.pose_estimation.table_camera_height = 0.0;
  const Frame floor = FrameSource(params).frame(0);
  EXPECT_NEAR(floor.X_WC->translation().z(), frame.X_WC->translation().z() - table, 1e-9);
}

// A PCD written without its invalid points (height 1, as other tools write it) is organized again
// from its origin, so that its pose is estimated as for the organized original, and the rows and
// columns of the image it becomes are the camera's (focal length within the 15 % widening).
TEST(CameraPoseEstimate, AnUnorganizedPcdIsOrganizedAndItsPoseEstimated) {
  const Frame synthetic = synthetic_frame("table");
  afford::cloud::Cloud dense = afford::cloud::decode(synthetic.cloud);
  pcl::PointCloud<pcl::PointXYZRGBA> kept;
  for (const auto& p : dense.points)
    if (std::isfinite(p.z)) kept.push_back(p);           // width = size, height = 1
  std::reverse(kept.points.begin(), kept.points.end());  // the order says nothing either
  dense.points = kept;
  dense.extras.clear();
  const std::string path = temp_file("unorganized.pcd");
  write_pcd_file(afford::cloud::encode(dense), Pose3::identity(), path);
  SceneSourceParams params;
  params.inputs = {path};
  FrameSource source(params);
  const Frame frame = source.frame(0);
  EXPECT_GT(frame.cloud.height, 100u) << frame.note;
  EXPECT_NE(frame.note.find("organized as a"), std::string::npos) << frame.note;
  ASSERT_TRUE(frame.X_WC) << frame.pose_source;
  EXPECT_NEAR(frame.X_WC->translation().z(), synthetic.X_WC->translation().z(), 0.03) << frame.pose_source;
  const Vector3d up_C = frame.X_WC->rotation().inverse() * Vector3d::UnitZ();
  const Vector3d true_up_C = synthetic.X_WC->rotation().inverse() * Vector3d::UnitZ();
  EXPECT_GT(up_C.dot(true_up_C), std::cos(1.5 * M_PI / 180.0)) << "up off by more than 1.5 degrees";
  fs::remove(path);
}

TEST(CameraPoseEstimate, AScanAllAroundItsOriginIsNotOrganized) {
  afford::cloud::Cloud ring;
  for (int i = 0; i < 20000; ++i) {
    const double a = 2.0 * M_PI * i / 20000.0;
    pcl::PointXYZRGBA p;
    p.x = float(3.0 * std::cos(a)), p.y = float(0.001 * (i % 100)), p.z = float(3.0 * std::sin(a));
    ring.points.push_back(p);
  }
  afford::cloud::Cloud out;
  const auto result = afford::cloud::organize(ring, out);
  EXPECT_NE(result.refused.find("not in front of its frame"), std::string::npos) << result.refused;
}

// The same on a real scan: mOSD learn0 without its invalid points gets the pose its organized
// original gets (camera height within 2 cm, up within 1.5 degrees).
TEST(CameraPoseEstimate, AnUnorganizedRealScanGetsThePoseOfItsOrganizedOriginal) {
  AFFORD_REQUIRE_DATA("mosd/learn/learn0.pcd");
  SceneSourceParams params;
  params.inputs = {data_path.string()};
  const Frame original = FrameSource(params).frame(0);
  ASSERT_TRUE(original.X_WC) << original.pose_source;
  afford::cloud::Cloud dense = afford::cloud::decode(original.cloud);
  pcl::PointCloud<pcl::PointXYZRGBA> kept;
  for (const auto& p : dense.points)
    if (std::isfinite(p.z)) kept.push_back(p);
  dense.points = kept;
  dense.extras.clear();
  const std::string path = temp_file("learn0_unorganized.pcd");
  write_pcd_file(afford::cloud::encode(dense), Pose3::identity(), path);
  params.inputs = {path};
  const Frame frame = FrameSource(params).frame(0);
  fs::remove(path);
  ASSERT_TRUE(frame.X_WC) << frame.note << "; " << frame.pose_source;
  EXPECT_NEAR(frame.X_WC->translation().z(), original.X_WC->translation().z(), 0.02) << frame.pose_source;
  const Vector3d up = frame.X_WC->rotation().inverse() * Vector3d::UnitZ();
  const Vector3d true_up = original.X_WC->rotation().inverse() * Vector3d::UnitZ();
  EXPECT_GT(up.dot(true_up), std::cos(1.5 * M_PI / 180.0)) << frame.note << "; " << frame.pose_source;
}
