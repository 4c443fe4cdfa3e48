// The OctoMap of occupied and free space: rays from the camera make the space in front of a
// surface free, the surface occupied and what lies behind it unknown; the octomap_msgs binary
// encoding round-trips and malformed maps are refused.
#include <gtest/gtest.h>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/occupancy.hpp"
#include "afford/scene_source/synthetic.hpp"

using namespace afford::perception;
using Eigen::Vector3d;

namespace {

// A wall 2 m in front of a camera at the world origin looking along world +x.
struct WallView {
  afford::cloud::Cloud cloud;
  afford::geometry::Pose3 X_WC;
};

WallView wall_view() {
  afford::scene_source::Scene scene;
  scene.shapes.push_back({afford::scene_source::Shape::Kind::Box,
                          afford::geometry::Pose3(Eigen::Quaterniond::Identity(), Vector3d(2.0, 0, 0)),
                          Vector3d(0.01, 2.0, 2.0), 1, 0xFFFFFF});
  afford::scene_source::SensorModel sensor;
  sensor.noise = false;
  WallView v;
  v.X_WC = afford::geometry::look_at({0, 0, 0}, {1, 0, 0});
  const auto hits = afford::scene_source::render_exact(scene, v.X_WC, sensor);
  v.cloud = afford::cloud::decode(afford::scene_source::simulate_sensor(hits, sensor, 1, 0));
  return v;
}

}  // namespace

TEST(Occupancy, RaysMakeFreeSpaceInFrontOfTheWallAndUnknownBehindIt) {
  const auto view = wall_view();
  OccupancyMap map;
  // The wall fills the view: one ray per 8x8 pixels, 80 x 60 of them, less the grazing border.
  EXPECT_GT(map.insert(view.cloud, view.X_WC), 4000u);
  // The wall's near face is at x = 1.99; leaves are 2 cm, so cells at x >= 1.98 may be hit.
  EXPECT_EQ(map.query({1.0, 0.1, -0.2}), Occupancy::Free);
  EXPECT_EQ(map.query({0.3, 0.0, 0.0}), Occupancy::Free);
  EXPECT_EQ(map.query({1.99, 0.05, 0.05}), Occupancy::Occupied);
  EXPECT_EQ(map.query({2.5, 0.0, 0.0}), Occupancy::Unknown);
  EXPECT_EQ(map.query({-0.5, 0.0, 0.0}), Occupancy::Unknown);  // behind the camera
  EXPECT_GT(map.occupied_leaves(), 100u);
  EXPECT_GT(map.free_leaves(), map.occupied_leaves());
}

TEST(Occupancy, MovedCameraMapsTheSameWorld) {
  auto view = wall_view();
  // The same cloud seen from a camera 1 m further back: the wall is then at x = 0.99.
  const afford::geometry::Pose3 back(view.X_WC.rotation(), Vector3d(-1.0, 0, 0));
  OccupancyMap map;
  map.insert(view.cloud, back);
  EXPECT_EQ(map.query({0.99, 0.05, 0.05}), Occupancy::Occupied);
  EXPECT_EQ(map.query({0.2, 0.0, 0.0}), Occupancy::Free);
  EXPECT_EQ(map.query({1.99, 0.05, 0.05}), Occupancy::Unknown);
}

TEST(Occupancy, BinaryEncodingRoundTrips) {
  const auto view = wall_view();
  OccupancyMap map;
  map.insert(view.cloud, view.X_WC);
  const auto data = map.serialize();
  ASSERT_FALSE(data.empty());
  const OccupancyMap copy = OccupancyMap::deserialize(OccupancyMap::tree_type(), map.resolution(), data);
  EXPECT_EQ(copy.occupied_leaves(), map.occupied_leaves());
  EXPECT_EQ(copy.free_leaves(), map.free_leaves());
  EXPECT_EQ(copy.query({1.99, 0.05, 0.05}), Occupancy::Occupied);
  EXPECT_EQ(copy.query({1.0, 0.1, -0.2}), Occupancy::Free);
}

TEST(Occupancy, MalformedMapsAreRefused) {
  const auto view = wall_view();
  OccupancyMap map;
  map.insert(view.cloud, view.X_WC);
  auto data = map.serialize();
  EXPECT_THROW(OccupancyMap::deserialize("ColorOcTree", 0.02, data), afford::InvalidInput);
  EXPECT_THROW(OccupancyMap::deserialize("OcTree", 0.0, data), afford::InvalidInput);
  EXPECT_THROW(OccupancyMap::deserialize("OcTree", std::nan(""), data), afford::InvalidInput);
  data.resize(data.size() / 2);
  EXPECT_THROW(OccupancyMap::deserialize("OcTree", 0.02, data), afford::InvalidInput);
  OccupancyParams bad;
  bad.resolution = -1;
  EXPECT_THROW(OccupancyMap{bad}, afford::InvalidInput);
}

TEST(Occupancy, EmptyAndAllNanCloudsCastNoRay) {
  OccupancyMap map;
  afford::cloud::Cloud empty;
  EXPECT_EQ(map.insert(empty, afford::geometry::Pose3()), 0u);
  afford::cloud::Cloud nan;
  nan.points.resize(64 * 48);
  nan.points.width = 64;
  nan.points.height = 48;
  for (auto& p : nan.points) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(map.insert(nan, afford::geometry::Pose3()), 0u);
  EXPECT_EQ(map.occupied_leaves(), 0u);
}
