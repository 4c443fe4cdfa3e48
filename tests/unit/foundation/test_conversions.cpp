// Round trips of every IDL <-> domain conversion in afford/dds/conversions.hpp and
// afford/dds/domain_messages.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <type_traits>

#include "afford/common/error.hpp"
#include "afford/dds/affordance_array.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/participant.hpp"
#include "afford/dds/ports.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/GraspDemonstrationPubSubTypes.h"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/ReachRequestPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

using namespace afford;

TEST(Conversions, StampRoundTripKeepsNanoseconds) {
  const auto t =
      std::chrono::system_clock::time_point(std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::seconds(1765680000) + std::chrono::nanoseconds(123456789)));
  builtin_interfaces::msg::Time stamp;
  afford::dds::set_stamp(stamp, t);
  EXPECT_EQ(stamp.sec(), 1765680000);
  EXPECT_EQ(stamp.nanosec(), 123456789u);
  EXPECT_EQ(afford::dds::to_time_point(stamp), t);
}

TEST(Conversions, PoseRoundTripAndRejection) {
  const geometry::Pose3 x(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                          Eigen::Vector3d(0.5, -1.25, 2.0));
  geometry_msgs::msg::Pose m;
  afford::dds::to_msg(x, m);
  EXPECT_TRUE(afford::dds::from_msg(m).is_approx(x, 1e-12));
  // A slightly denormalized quaternion (as ROS tools write them) is normalized ...
  m.orientation().w(m.orientation().w() * (1.0 + 5e-4));
  EXPECT_TRUE(afford::dds::from_msg(m).is_valid());
  // ... an invalid one, or NaN, is refused with the values.
  m.orientation().w(2.0);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  afford::dds::to_msg(x, m);
  m.position().y(std::nan(""));
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  // With a field name, the error says which field.
  try {
    afford::dds::from_msg(m, "hypothesis 7: samples[1]");
    ADD_FAILURE() << "a NaN pose was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("hypothesis 7: samples[1]: Pose has non-finite values", 0), 0u)
        << e.what();
  }
  afford::dds::to_msg(x, m);
  EXPECT_TRUE(afford::dds::from_msg(m, "pose").is_approx(x, 1e-12));
}

namespace {
cloud::CloudMessage sample_cloud() {
  cloud::CloudMessage c;
  c.stamp_sec = 12;
  c.stamp_nanosec = 34;
  c.frame_id = "camera_optical";
  c.height = 2;
  c.width = 3;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"label", 12, 6, 1}};
  c.point_step = 16;
  c.row_step = 48;
  c.data.resize(96);
  for (std::size_t i = 0; i < c.data.size(); ++i) c.data[i] = std::uint8_t(i * 7);
  c.is_dense = true;
  return c;
}

void expect_same(const cloud::CloudMessage& a, const cloud::CloudMessage& b) {
  EXPECT_EQ(a.stamp_sec, b.stamp_sec);
  EXPECT_EQ(a.stamp_nanosec, b.stamp_nanosec);
  EXPECT_EQ(a.frame_id, b.frame_id);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.width, b.width);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t i = 0; i < a.fields.size(); ++i) {
    EXPECT_EQ(a.fields[i].name, b.fields[i].name);
    EXPECT_EQ(a.fields[i].offset, b.fields[i].offset);
    EXPECT_EQ(a.fields[i].datatype, b.fields[i].datatype);
    EXPECT_EQ(a.fields[i].count, b.fields[i].count);
  }
  EXPECT_EQ(a.point_step, b.point_step);
  EXPECT_EQ(a.row_step, b.row_step);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.is_dense, b.is_dense);
}
}  // namespace

TEST(Conversions, PointCloud2CopyAndMoveRoundTrips) {
  const cloud::CloudMessage original = sample_cloud();
  sensor_msgs::msg::PointCloud2 m;
  afford::dds::to_msg(original, m);
  cloud::CloudMessage back;
  afford::dds::to_cloud_message(m, back);  // moves the data out of m
  expect_same(back, original);
  EXPECT_TRUE(m.data().empty());

  // move_to_msg: same message, and the caller's buffer comes back as the message's old one.
  sensor_msgs::msg::PointCloud2 reused;
  reused.data().assign(500, 1);
  const auto* old_buffer = reused.data().data();
  cloud::CloudMessage moving = sample_cloud();
  afford::dds::move_to_msg(moving, reused);
  EXPECT_EQ(moving.data.data(), old_buffer);
  cloud::CloudMessage again;
  afford::dds::to_cloud_message(reused, again);
  expect_same(again, original);
}

TEST(Conversions, PoseToTransformKeepsEveryComponent) {
  const afford::geometry::Pose3 X(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
      Eigen::Vector3d(0.1, -2.5, 3e3));
  geometry_msgs::msg::Transform t;
  afford::dds::to_msg(X, t);
  const afford::geometry::Pose3 back(
      Eigen::Quaterniond(t.rotation().w(), t.rotation().x(), t.rotation().y(), t.rotation().z()),
      Eigen::Vector3d(t.translation().x(), t.translation().y(), t.translation().z()));
  EXPECT_TRUE(back.is_approx(X, 1e-15));
}

// An AffordanceArray's pose table: each pose once however many affordances use it, read back by
// index; a bad index or pose is refused with the affordance, index and reason named.
TEST(AffordanceArray, ThePoseTableHoldsEachPoseOnceAndReadsItBackByIndex) {
  using afford::geometry::Pose3;
  afford_msgs::msg::AffordanceArray array;
  afford::dds::AffordancePoseTable table;
  table.reset(array, 3);
  const Pose3 a(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(1, 2, 3));
  const Pose3 b(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0.4, 1));
  EXPECT_EQ(table.index(2, a), 0u);
  EXPECT_EQ(table.index(0, b), 1u);
  EXPECT_EQ(table.index(2, a), 0u);  // the same key: the same entry
  EXPECT_EQ(table.index(7, b), 2u);  // keys past the reset count grow the table
  ASSERT_EQ(array.poses().size(), 3u);
  for (const auto& [label, indices] :
       {std::pair<std::string, std::vector<std::uint32_t>>{"G-Pr", {0}}, {"Bi-G-Pr", {0, 1}}, {"Sp", {0}}}) {
    array.affordances().emplace_back();
    array.affordances().back().label(label);
    array.affordances().back().pose_indices(indices);
  }
  const afford::dds::AffordancePoses poses(array);
  EXPECT_EQ(poses.size(), 3u);
  ASSERT_EQ(poses.of(array.affordances()[1]).size(), 2u);
  EXPECT_LT((poses.of(array.affordances()[1])[1].translation() - b.translation()).norm(), 1e-12);
  EXPECT_LT(
      afford::geometry::so3_log((poses.of(array.affordances()[0])[0].rotation().conjugate() * a.rotation()))
          .norm(),
      1e-9);
  const auto error_of = [&](const afford::dds::AffordancePoses& p, const afford_msgs::msg::Affordance& x) {
    try {
      p.of(x);
    } catch (const afford::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  afford_msgs::msg::Affordance bad;
  bad.label("Hd");
  bad.pose_indices({0, 1, 2});
  EXPECT_NE(error_of(poses, bad).find("affordance 'Hd': pose_indices has 3 entries"), std::string::npos);
  bad.pose_indices({5});
  EXPECT_NE(error_of(poses, bad).find("pose_indices[0] = 5 is past the array's 3 poses"), std::string::npos);
  array.poses()[1].orientation().w(std::nan(""));
  const afford::dds::AffordancePoses broken(array);
  EXPECT_EQ(error_of(broken, array.affordances()[0]), "accepted");  // pose 0 is fine
  EXPECT_NE(error_of(broken, array.affordances()[1]).find("poses[1]"), std::string::npos);
}

// The project's ports: ROS 2 names under /afford, a QoS profile each, and a Reader or Writer of
// another type cannot be made from one.
TEST(Ports, AreRos2NamesWithAProfileAndTheirTypeIsChecked) {
  namespace ports = afford::dds::ports;
  using afford::dds::Reader;
  using afford::dds::Writer;
  static_assert(std::is_constructible_v<Writer<afford_msgs::msg::PrimitiveArrayPubSubType>,
                                        afford::dds::Participant&, decltype(ports::kPrimitives)>);
  static_assert(!std::is_constructible_v<Writer<afford_msgs::msg::HypothesisArrayPubSubType>,
                                         afford::dds::Participant&, decltype(ports::kPrimitives)>);
  static_assert(!std::is_constructible_v<Reader<afford_msgs::msg::HypothesisArrayPubSubType>,
                                         afford::dds::Participant&, decltype(ports::kTask),
                                         Reader<afford_msgs::msg::HypothesisArrayPubSubType>::Callback>);
  std::set<std::string> topics;
  for (const auto& port : ports::kAll) {
    const std::string topic = port.topic, qos = port.qos;
    EXPECT_EQ(topic.rfind("/afford/", 0), 0u) << topic;
    EXPECT_EQ(afford::dds::ros_to_dds_topic(topic), "rt" + topic);
    EXPECT_TRUE(qos == "state" || qos == "command" || qos == "status" || qos == "sensor_stream")
        << topic << ": " << qos;
    EXPECT_TRUE(topics.insert(topic).second) << topic << " is two ports";
  }
  EXPECT_EQ(topics.size(), std::size(ports::kAll));
  // Each port's type name is its PubSubType's, as ROS 2 maps it ("pkg/msg/Name" is DDS's
  // "pkg::msg::dds_::Name_").
  const auto expect_type = [](const auto& port, auto pub_sub_type) {
    std::string name = port.type;
    name.replace(name.find("/msg/"), 5, "::msg::dds_::");
    EXPECT_EQ(pub_sub_type.getName(), name + "_") << port.topic;
  };
  expect_type(ports::kCameraPoints, sensor_msgs::msg::PointCloud2PubSubType());
  expect_type(ports::kCameraImu, sensor_msgs::msg::ImuPubSubType());
  expect_type(ports::kCameraPose, geometry_msgs::msg::PoseStampedPubSubType());
  expect_type(ports::kPrimitives, afford_msgs::msg::PrimitiveArrayPubSubType());
  expect_type(ports::kPatches, afford_msgs::msg::SurfacePatchArrayPubSubType());
  expect_type(ports::kOccupancy, octomap_msgs::msg::OctomapPubSubType());
  expect_type(ports::kAffordances, afford_msgs::msg::AffordanceArrayPubSubType());
  expect_type(ports::kLearnedGrasps, afford_msgs::msg::AffordanceArrayPubSubType());
  expect_type(ports::kGraspDemonstrations, afford_msgs::msg::GraspDemonstrationPubSubType());
  expect_type(ports::kHypotheses, afford_msgs::msg::HypothesisArrayPubSubType());
  expect_type(ports::kReachable, afford_msgs::msg::HypothesisArrayPubSubType());
  expect_type(ports::kTask, afford_msgs::msg::TaskRequestPubSubType());
  expect_type(ports::kReachRequest, afford_msgs::msg::ReachRequestPubSubType());
  expect_type(ports::kReachPlan, afford_msgs::msg::ReachPlanPubSubType());
  expect_type(ports::kBasePose, geometry_msgs::msg::PoseStampedPubSubType());
  expect_type(ports::kMarkers, visualization_msgs::msg::MarkerArrayPubSubType());
  expect_type(ports::kReachabilityMarkers, visualization_msgs::msg::MarkerArrayPubSubType());
  expect_type(ports::kStatus, afford_msgs::msg::ComponentStatusPubSubType());
}

namespace {

std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> cells;
  std::stringstream in(row.substr(1));
  std::string cell;
  while (std::getline(in, cell, '|')) cells.push_back(cell);
  if (!cells.empty() && cells.back().find_first_not_of(" \t") == std::string::npos) cells.pop_back();
  return cells;
}

std::vector<std::string> afford_topics_in(const std::string& cell) {
  std::vector<std::string> topics;
  static const std::regex quoted("`(/afford/[a-z_/]+)`");
  for (auto it = std::sregex_iterator(cell.begin(), cell.end(), quoted); it != std::sregex_iterator(); ++it) {
    topics.push_back((*it)[1]);
  }
  return topics;
}

}  // namespace

// Every component's README lists its ports in a table: "| in | `topic` | type | qos |" or
// "| in `topic` | type | qos | what |". Each /afford/ topic there is a port of ports.hpp, with its
// profile, and its type when the row names one topic alone; and every port is in some README.
TEST(Ports, EveryComponentReadmeNamesItsPortsAsPortsHppDoes) {
  namespace ports = afford::dds::ports;
  std::map<std::string, afford::dds::PortName> by_topic;
  for (const auto& p : ports::kAll) by_topic[p.topic] = p;
  std::set<std::string> documented;
  std::size_t rows = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(AFFORD_SOURCE_DIR) + "/components")) {
    const auto readme = entry.path() / "README.md";
    if (!entry.is_directory()) continue;
    ASSERT_TRUE(std::filesystem::exists(readme)) << entry.path() << " has no README naming its ports";
    std::ifstream in(readme);
    std::string line;
    bool has_ports = false;
    while (std::getline(in, line)) {
      if (line.rfind("| in", 0) != 0 && line.rfind("| out", 0) != 0) continue;
      const auto cells = cells_of(line);
      if (cells.size() < 3) continue;
      // Which shape: the topic in the first cell, or in the second.
      const bool topic_first = !afford_topics_in(cells[0]).empty();
      const std::string& topic_cell = topic_first ? cells[0] : cells[1];
      const std::string& type_cell = topic_first ? cells[1] : cells[2];
      const std::string& qos_cell = topic_first ? cells[2] : cells.back();
      const auto topics = afford_topics_in(topic_cell);
      if (topics.empty()) continue;
      has_ports = true;
      ++rows;
      for (const auto& topic : topics) {
        const auto port = by_topic.find(topic);
        ASSERT_NE(port, by_topic.end())
            << readme << ": " << topic << " is not a port of afford/dds/ports.hpp";
        documented.insert(topic);
        EXPECT_NE(qos_cell.find(port->second.qos), std::string::npos)
            << readme << ": " << topic << " has profile " << port->second.qos << ", the README says"
            << qos_cell;
        if (topics.size() == 1 && std::count(topic_cell.begin(), topic_cell.end(), '`') == 2) {  // one topic
          std::string type = port->second.type;  // "pkg/msg/Name": the README may leave out "msg/"
          const std::string short_type = type.substr(0, type.find('/')) + type.substr(type.find("/msg/") + 4);
          const std::string name = type.substr(type.rfind('/') + 1);
          const bool named = type_cell.find(type) != std::string::npos ||
                             type_cell.find(short_type) != std::string::npos ||
                             type_cell.find(" " + name) == 0;
          EXPECT_TRUE(named) << readme << ": " << topic << " is a " << type << ", the README says"
                             << type_cell;
        }
      }
    }
    EXPECT_TRUE(has_ports) << readme << " has no table of /afford/ ports";
  }
  EXPECT_GT(rows, 40u);
  for (const auto& p : ports::kAll)
    EXPECT_TRUE(documented.count(p.topic)) << p.topic << " is in no component's README";
}

TEST(Conversions, PrimitiveRoundTripsAndBadMessagesNameTheField) {
  domain::Primitive p;
  p.id = 4;
  p.type = domain::Primitive::Type::Cylinder;
  p.parameters = {1, 2, 3, 0, 0, 1, 0.04};
  p.pose = geometry::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())), {1, 2, 3});
  p.extents = {0.08, 0.08, 0.3};
  p.cylindrical = 0.9;
  p.area = 0.02;
  p.inlier_count = 900;
  afford_msgs::msg::Primitive m;
  afford::dds::to_msg(p, m);
  const auto back = afford::dds::from_msg(m);
  EXPECT_EQ(back.type, p.type);
  EXPECT_EQ(back.parameters, p.parameters);
  EXPECT_TRUE(back.pose.is_approx(p.pose, 1e-12));
  EXPECT_DOUBLE_EQ(back.cylindrical, 0.9);
  EXPECT_EQ(back.inlier_count, 900u);

  m.parameters().pop_back();
  try {
    afford::dds::from_msg(m);
    FAIL() << "accepted a cylinder with 6 parameters";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("parameters"), std::string::npos) << e.what();
  }
  m.type(9);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  // Values no stage can use are refused by name.
  afford::dds::to_msg(p, m);
  m.extents().y(std::nan(""));
  try {
    afford::dds::from_msg(m);
    FAIL() << "accepted non-finite extents";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("extents"), std::string::npos) << e.what();
  }
  afford::dds::to_msg(p, m);
  m.pose().position().x(3e38);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  afford::dds::to_msg(p, m);
  m.cylindrical_score(2.0);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  afford::dds::to_msg(p, m);
  m.area(std::numeric_limits<double>::infinity());
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);

  // A plane's per-edge boundary flags travel with it and must match its edges.
  domain::Primitive plane;
  plane.parameters = {0, 0, 1, 0};
  plane.boundary = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  plane.boundary_occluded = {0, 1, 1, 0};
  afford::dds::to_msg(plane, m);
  EXPECT_EQ(afford::dds::from_msg(m).boundary_occluded, plane.boundary_occluded);
  m.boundary_occluded().pop_back();
  try {
    afford::dds::from_msg(m);
    FAIL() << "accepted 3 boundary flags for 4 edges";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("boundary_occluded"), std::string::npos) << e.what();
  }
}

TEST(Conversions, SurfacePatchRoundTripsAndBadOnesNameTheField) {
  domain::SurfacePatch p;
  p.id = 5;
  p.local_curvature_frame =
      geometry::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())), {1, 2, 3});
  p.centroid = {1, 2, 3};
  p.normal = {0, 0, 1};
  p.direction_min = {0, 1, 0};
  p.direction_max = {1, 0, 0};
  p.kappa_min = -10.0, p.kappa_max = -2.0;
  p.area = 0.01, p.radius = 0.05;
  p.point_count = 40;
  p.primitive_id = 7;
  afford_msgs::msg::SurfacePatch m;
  afford::dds::to_msg(p, m);
  const domain::SurfacePatch back = afford::dds::from_msg(m);
  EXPECT_EQ(back.id, 5u);
  EXPECT_TRUE(back.local_curvature_frame.is_approx(p.local_curvature_frame, 1e-12));
  EXPECT_EQ(back.centroid, p.centroid);
  EXPECT_EQ(back.direction_min, p.direction_min);
  EXPECT_EQ(back.direction_max, p.direction_max);
  EXPECT_EQ(back.kappa_min, -10.0);
  EXPECT_EQ(back.kappa_max, -2.0);
  EXPECT_EQ(back.area, 0.01);
  EXPECT_EQ(back.radius, 0.05);
  EXPECT_EQ(back.point_count, 40u);
  EXPECT_EQ(back.primitive_id, 7u);

  m.normal().z(2.0);
  EXPECT_NEAR(afford::dds::from_msg(m).normal.z(), 1.0, 1e-12);  // normalized
  m.curvature_max(std::nan(""));
  try {
    afford::dds::from_msg(m);
    FAIL() << "a NaN curvature was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("SurfacePatch 5: curvature_max"), std::string::npos) << e.what();
  }
  afford::dds::to_msg(p, m);
  m.normal().z(0.0);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  afford::dds::to_msg(p, m);
  m.radius(-1.0);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  afford::dds::to_msg(p, m);
  m.local_curvature_frame().orientation().w(3.0);
  try {
    afford::dds::from_msg(m);
    FAIL() << "a non-unit frame was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("local_curvature_frame"), std::string::npos) << e.what();
  }
}

// The one decoder of afford_msgs/Hypothesis (fusion's and reachability's outputs): every field of
// the view, and refusals naming the hypothesis and the field.
TEST(Conversions, HypothesisDecodesToItsViewAndBadOnesNameTheField) {
  afford_msgs::msg::Hypothesis h;
  h.id(5);
  h.primitive_ids({2, 3});
  const afford::geometry::Pose3 X(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX())),
                                  Eigen::Vector3d(0.3, -0.1, 0.9));
  geometry_msgs::msg::Pose pose;
  afford::dds::to_msg(X, pose);
  h.end_effector_poses({pose});
  afford_msgs::msg::AffordanceBelief b;
  b.label("Sp");
  b.certainty(0.6);
  b.existence(0.9);
  h.affordances({b});
  afford_msgs::msg::EndEffectorStability s;
  s.end_effector("right_hand");
  s.stability(0.4);
  s.reachable(true);
  h.stability({s});
  h.hotspot(true);
  afford_msgs::msg::ActionSample sample;
  sample.end_effector_poses({pose});
  sample.certainty(0.5);
  sample.stability({s});
  h.samples({sample});

  const afford::domain::HypothesisView v = afford::dds::from_msg(h);
  EXPECT_EQ(v.id, 5u);
  EXPECT_EQ(v.primitive_ids, (std::vector<std::uint32_t>{2, 3}));
  ASSERT_EQ(v.end_effector_poses.size(), 1u);
  EXPECT_TRUE(v.end_effector_poses[0].is_approx(X, 1e-12));
  ASSERT_EQ(v.beliefs.size(), 1u);
  EXPECT_EQ(v.beliefs[0].label, "Sp");
  EXPECT_DOUBLE_EQ(v.beliefs[0].certainty, 0.6);
  EXPECT_DOUBLE_EQ(v.beliefs[0].existence, 0.9);
  ASSERT_EQ(v.stability.size(), 1u);
  EXPECT_EQ(v.stability[0].end_effector, "right_hand");
  EXPECT_TRUE(v.stability[0].reachable);
  EXPECT_TRUE(v.hotspot);
  ASSERT_EQ(v.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(v.samples[0].certainty, 0.5);
  EXPECT_DOUBLE_EQ(v.samples[0].stability[0].stability, 0.4);

  const auto error_of = [](const afford_msgs::msg::Hypothesis& m) {
    try {
      afford::dds::from_msg(m);
    } catch (const afford::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto two = h;
  two.samples()[0].end_effector_poses().push_back(pose);
  EXPECT_NE(error_of(two).find("hypothesis 5: samples[0] has 2 end-effector poses, end_effector_poses 1"),
            std::string::npos)
      << error_of(two);
  auto nan = h;
  nan.affordances()[0].existence(std::nan(""));
  EXPECT_NE(error_of(nan).find("affordance 'Sp' has a non-finite certainty or existence"), std::string::npos);
  auto empty = h;
  empty.end_effector_poses().clear();
  EXPECT_NE(error_of(empty).find("hypothesis 5: no end_effector_poses"), std::string::npos);
}
