// The afford_perception node over DDS: a cloud in, primitives, patches and an occupancy map out
// in the world frame with the cloud's stamp; a malformed cloud gives an empty PrimitiveArray, a
// counted error in ComponentStatus, and the node goes on with the next valid cloud.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include <mutex>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/perception/perception_node.hpp"
#include "afford/scene_source/source.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "dds_test_support.hpp"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "test_support.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace perception = afford::perception;
namespace scene_source = afford::scene_source;
namespace geometry = afford::geometry;
namespace domain = afford::domain;
using afford::InvalidInput;
using afford::test::eventually;
using namespace std::chrono_literals;

namespace {

afford::dds::ParticipantOptions participant_options() { return afford::test::loopback_participant(113); }

struct Received {
  std::mutex mutex;
  std::map<std::int32_t, afford_msgs::msg::PrimitiveArray> primitives;  // by stamp sec
  std::map<std::int32_t, afford_msgs::msg::SurfacePatchArray> patches;
  std::optional<octomap_msgs::msg::Octomap> occupancy;
  std::string last_error;
};

}  // namespace

TEST(PerceptionNode, PublishesPrimitivesPatchesAndOccupancyAndSurvivesBadClouds) {
  scene_source::SceneSourceParams source_params;
  source_params.scene = "table";
  scene_source::FrameSource source(source_params);
  const auto frame = source.frame(0);

  perception::PerceptionParams params;
  const auto X_WC = source.X_WC();
  const auto q = X_WC.rotation();
  params.camera_pose = {
      X_WC.translation().x(), X_WC.translation().y(), X_WC.translation().z(), q.x(), q.y(), q.z(), q.w()};
  params.up = {0, 0, 1};
  params.occupancy_every = 1;
  afford::dds::NodeOptions node_options;
  node_options.participant = participant_options();
  node_options.status_period = 0.2;
  perception::PerceptionNode node(params, node_options);
  std::thread worker([&] { node.run(); });

  afford::dds::Participant peer(participant_options());
  Received got;
  afford::dds::Writer<sensor_msgs::msg::PointCloud2PubSubType> points(peer, "/afford/camera/points",
                                                                      "sensor_stream");
  afford::dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(
      peer, "/afford/primitives", "state", [&](afford_msgs::msg::PrimitiveArray& m, const auto&) {
        std::lock_guard<std::mutex> lock(got.mutex);
        got.primitives[m.header().stamp().sec()] = m;
      });
  afford::dds::Reader<afford_msgs::msg::SurfacePatchArrayPubSubType> patches(
      peer, "/afford/patches", "state", [&](afford_msgs::msg::SurfacePatchArray& m, const auto&) {
        std::lock_guard<std::mutex> lock(got.mutex);
        got.patches[m.header().stamp().sec()] = m;
      });
  afford::dds::Reader<octomap_msgs::msg::OctomapPubSubType> occupancy(
      peer, "/afford/occupancy", "state", [&](octomap_msgs::msg::Octomap& m, const auto&) {
        std::lock_guard<std::mutex> lock(got.mutex);
        got.occupancy = m;
      });
  afford::dds::Reader<afford_msgs::msg::ComponentStatusPubSubType> status(
      peer, "/afford/status", "status", [&](afford_msgs::msg::ComponentStatus& m, const auto&) {
        std::lock_guard<std::mutex> lock(got.mutex);
        if (m.component_name() == "perception") got.last_error = m.last_error();
      });
  ASSERT_TRUE(eventually([&] { return points.matched_readers() > 0 && primitives.matched_writers() > 0; }));

  sensor_msgs::msg::PointCloud2 valid;
  afford::dds::to_msg(frame.cloud, valid);
  // Sends `m` with stamp `sec` until the node answered it (best effort may drop a sample).
  auto exchange = [&](sensor_msgs::msg::PointCloud2 m, std::int32_t sec) {
    m.header().stamp().sec(sec);
    return eventually(
        [&] {
          points.write(m);
          std::this_thread::sleep_for(200ms);
          std::lock_guard<std::mutex> lock(got.mutex);
          return got.primitives.count(sec) > 0;
        },
        120s);  // a frame takes ~40 ms here, seconds under the sanitizers on a loaded machine
  };

  ASSERT_TRUE(exchange(valid, 100));
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    const auto& a = got.primitives[100];
    EXPECT_EQ(a.header().frame_id(), "world");
    ASSERT_FALSE(a.primitives().empty());
    bool table_top = false;
    for (const auto& p : a.primitives()) {
      const auto primitive = afford::dds::from_msg(p);  // valid by construction
      if (p.type() == afford_msgs::msg::Primitive_Constants::PLANE &&
          std::abs(primitive.pose.translation().z() - 0.75) < 0.02 && primitive.normal().z() > 0.999) {
        table_top = true;
        EXPECT_GE(p.boundary().size(), 4u);
        EXPECT_NEAR(p.up().z(), 1.0, 1e-9);
      }
    }
    EXPECT_TRUE(table_top);
  }
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(got.mutex);
    return got.patches.count(100) > 0 && got.occupancy.has_value();
  }));
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    EXPECT_GT(got.patches[100].patches().size(), 20u);
    EXPECT_EQ(got.occupancy->id(), "OcTree");
    const auto map = perception::OccupancyMap::deserialize(got.occupancy->id(), got.occupancy->resolution(),
                                                           got.occupancy->data());
    EXPECT_GT(map.occupied_leaves(), 100u);
  }
  EXPECT_GT(node.node().counter("stage_us_total"), 0u);
  EXPECT_GT(node.node().counter("stage_us_planes"), 0u);

  // A cloud whose point_step is too small for its fields.
  sensor_msgs::msg::PointCloud2 bad = valid;
  bad.point_step(4);
  ASSERT_TRUE(exchange(bad, 200));
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    EXPECT_TRUE(got.primitives[200].primitives().empty());
  }
  EXPECT_GE(node.node().counter("bad_inputs"), 1u);
  EXPECT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(got.mutex);
    return got.last_error.find("/afford/camera/points") != std::string::npos;
  }));

  // Extreme finite input over a band of rows: +-3e38, +-Inf, 1e-40 coordinates. Whatever
  // perception makes of it, everything it publishes is what a reader accepts.
  sensor_msgs::msg::PointCloud2 extreme = valid;
  {
    std::vector<std::uint32_t> offsets;
    for (const auto& f : extreme.fields()) {
      if (f.name() == "x" || f.name() == "y" || f.name() == "z") offsets.push_back(f.offset());
    }
    ASSERT_EQ(offsets.size(), 3u);
    const float values[] = {3e38f, -3e38f, std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), 1e-40f};
    std::size_t k = 0;
    for (std::uint32_t r = extreme.height() / 3; r < extreme.height() / 2; ++r) {
      for (std::uint32_t c = 0; c < extreme.width(); ++c) {
        for (std::uint32_t o : offsets) {
          const float v = values[(k++ / 7) % 5];
          std::memcpy(extreme.data().data() + std::size_t(r) * extreme.row_step() +
                          std::size_t(c) * extreme.point_step() + o,
                      &v, sizeof(v));
        }
      }
    }
  }
  ASSERT_TRUE(exchange(extreme, 250));
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    for (const auto& m : got.primitives[250].primitives()) {
      domain::Primitive decoded;
      EXPECT_NO_THROW(decoded = afford::dds::from_msg(m)) << "perception published a primitive it refuses";
      EXPECT_FALSE(domain::degenerate_plane(decoded)) << "a plane without boundary or extent was published";
    }
  }

  // ... and the next valid cloud is processed as before.
  ASSERT_TRUE(exchange(valid, 300));
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    EXPECT_FALSE(got.primitives[300].primitives().empty());
  }
  node.stop();
  worker.join();
}

// X_WC from /tf: the world frame <- the cloud's frame at the cloud's stamp, through a moving
// base and a fixed camera mount; a cloud newer than the robot's last /tf by more than the
// tolerance gets no camera pose from it (counted, with the stale link named).
TEST(PerceptionNode, TakesTheCameraPoseFromTfAtTheCloudsStamp) {
  scene_source::SceneSourceParams source_params;
  source_params.scene = "table";
  scene_source::FrameSource source(source_params);
  const auto frame = source.frame(0);
  const geometry::Pose3 X_WC = source.X_WC();
  // world -> base_footprint moving (/tf), base_footprint -> camera_optical fixed (/tf_static).
  const geometry::Pose3 X_WB(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
                             {0.3, -0.2, 0.0});
  const geometry::Pose3 X_BC = X_WB.inverse() * X_WC;

  perception::PerceptionParams params;
  params.up = {0, 0, 1};
  params.occupancy_every = 0;
  params.find_patches = false;
  constexpr int kDomain = 216;
  perception::PerceptionNode node(params, afford::test::loopback_node(kDomain, 0.2));
  std::thread worker([&] { node.run(); });
  afford::dds::Participant peer(afford::test::loopback_participant(kDomain));
  afford::dds::Writer<sensor_msgs::msg::PointCloud2PubSubType> points(peer, "/afford/camera/points",
                                                                      "sensor_stream");
  afford::dds::Writer<tf2_msgs::msg::TFMessagePubSubType> tf(peer, "/tf", "tf"),
      tf_static(peer, "/tf_static", "tf_static");
  Received got;
  afford::dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(
      peer, "/afford/primitives", "state", [&](afford_msgs::msg::PrimitiveArray& m, const auto&) {
        std::lock_guard<std::mutex> lock(got.mutex);
        got.primitives[m.header().stamp().sec()] = m;
      });
  ASSERT_TRUE(eventually([&] {
    return points.matched_readers() > 0 && tf.matched_readers() > 0 && tf_static.matched_readers() > 0 &&
           primitives.matched_writers() > 0;
  })) << "waited for the node's readers and writer";
  using afford::test::tf_message;
  auto mount = tf_message("base_footprint", frame.cloud.frame_id, X_BC, 0);
  tf_static.write(mount);
  // The base at 99 s somewhere else, at 101 s where it is: the cloud at 100 s is between.
  const geometry::Pose3 X_WB_before(X_WB.rotation(), X_WB.translation() - Eigen::Vector3d(0.2, 0, 0));
  const geometry::Pose3 X_WB_after(X_WB.rotation(), X_WB.translation() + Eigen::Vector3d(0.2, 0, 0));
  auto before = tf_message("world", "base_footprint", X_WB_before, 99);
  auto after = tf_message("world", "base_footprint", X_WB_after, 101);
  tf.write(before);
  tf.write(after);

  sensor_msgs::msg::PointCloud2 cloud;
  afford::dds::to_msg(frame.cloud, cloud);
  ASSERT_EQ(cloud.header().frame_id(), "camera_optical");
  // Sends the cloud stamped `sec` until its primitives came (with `frame`, when given: /tf and
  // the cloud arrive on different topics, and a cloud taken before the transforms has none).
  auto exchange = [&](std::int32_t sec, const std::string& frame = "") {
    cloud.header().stamp().sec(sec);
    return eventually(
        [&] {
          points.write(cloud);
          std::this_thread::sleep_for(200ms);
          std::lock_guard<std::mutex> lock(got.mutex);
          const auto it = got.primitives.find(sec);
          return it != got.primitives.end() && (frame.empty() || it->second.header().frame_id() == frame);
        },
        120s);
  };
  ASSERT_TRUE(exchange(100, "world"))
      << "waited for the primitives of the cloud stamped 100 s in the world frame "
         "(for /tf to reach the node)";
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    const auto& a = got.primitives[100];
    EXPECT_EQ(a.header().frame_id(), "world");
    bool table_top = false;
    for (const auto& p : a.primitives()) {
      const auto primitive = afford::dds::from_msg(p);
      // The interpolated base pose is the true one: the table top at its height and level.
      if (p.type() == afford_msgs::msg::Primitive_Constants::PLANE &&
          std::abs(primitive.pose.translation().z() - 0.75) < 0.02 && primitive.normal().z() > 0.999) {
        table_top = true;
      }
    }
    EXPECT_TRUE(table_top) << "no level table top at 0.75 m: the camera pose from /tf is wrong";
  }
  // 5 s after the newest /tf: stale (tolerance 0.1 s), so no world frame.
  ASSERT_TRUE(exchange(106)) << "waited for the primitives of the cloud stamped 106 s";
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    EXPECT_EQ(got.primitives[106].header().frame_id(), "camera_optical");
  }
  EXPECT_GE(node.node().counter("tf_lookup_failures"), 1u);
  node.stop();
  worker.join();
}
