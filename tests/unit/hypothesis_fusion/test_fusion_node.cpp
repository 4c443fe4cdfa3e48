// The afford_hypothesis_fusion node over DDS: affordances published in the camera frame by a
// moving camera fuse into one hypothesis with a stable id in the world frame; a malformed
// affordance is skipped and counted; a frame in an unknown frame is rejected and the node keeps
// fusing; patches become hypotheses at their Local Curvature Frame. And the message conversions.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/hypothesis_fusion/fusion_messages.hpp"
#include "afford/hypothesis_fusion/fusion_node.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "dds_test_support.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "test_support.hpp"

namespace hf = afford::hypothesis_fusion;
using afford::geometry::Pose3;
using afford::test::eventually;
using Eigen::Vector3d;

namespace {

// The other side of the node: writes its inputs, keeps every HypothesisArray.
struct Peer {
  explicit Peer(int domain)
      : participant(afford::test::loopback_participant(domain)),
        affordances(participant, "/afford/affordances", "state"),
        patches(participant, "/afford/patches", "state"),
        camera(participant, "/afford/camera/pose", "state"),
        hypotheses(participant, "/afford/hypotheses", "state", inbox.callback()) {}
  bool matched() {
    return affordances.matched_readers() > 0 && patches.matched_readers() > 0 &&
           camera.matched_readers() > 0 && hypotheses.matched_writers() > 0;
  }
  bool received_at_least(std::size_t n) { return inbox.at_least(n); }
  afford_msgs::msg::HypothesisArray last() { return inbox.last(); }
  afford::dds::Participant participant;
  afford::test::Inbox<afford_msgs::msg::HypothesisArray> inbox;
  afford::dds::Writer<afford_msgs::msg::AffordanceArrayPubSubType> affordances;
  afford::dds::Writer<afford_msgs::msg::SurfacePatchArrayPubSubType> patches;
  afford::dds::Writer<geometry_msgs::msg::PoseStampedPubSubType> camera;
  afford::dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType> hypotheses;
};

// Appends an affordance at X_CE to `m`, its pose a new entry of the table; returns the affordance.
afford_msgs::msg::Affordance& add_affordance(afford_msgs::msg::AffordanceArray& m, const std::string& label,
                                             const Pose3& X_CE, double certainty) {
  afford_msgs::msg::Affordance a;
  a.label(label);
  a.certainty(certainty);
  a.primitive_ids().push_back(4);
  a.pose_indices().push_back(std::uint32_t(m.poses().size()));
  m.poses().emplace_back();
  afford::dds::to_msg(X_CE, m.poses().back());
  m.affordances().push_back(a);
  return m.affordances().back();
}

}  // namespace

TEST(FusionNode, FusesAMovingCamerasObservationsIntoOneWorldHypothesisWithAStableId) {
  hf::FusionNode node(hf::FusionNodeParams{}, afford::test::loopback_node(140));
  std::thread worker([&] { node.run(); });
  Peer peer(140);
  ASSERT_TRUE(eventually([&] { return peer.matched(); }));

  const Pose3 X_WA(afford::geometry::so3_exp(Vector3d(0.0, 0.0, 0.4)), Vector3d(0.6, 0.1, 0.8));
  for (int f = 0; f < 3; ++f) {
    const Pose3 X_WC = afford::geometry::look_at(Vector3d(-1.0, -0.4 + 0.4 * f, 1.5), X_WA.translation());
    geometry_msgs::msg::PoseStamped pose;
    pose.header().stamp().sec(100 + f);
    pose.header().frame_id("world");
    afford::dds::to_msg(X_WC, pose.pose());
    peer.camera.write(pose);
    // The node looks camera poses up by stamp: wait until this one has arrived.
    ASSERT_TRUE(
        eventually([&] { return node.node().counter("camera_poses_received") >= std::uint64_t(f + 1); },
                   std::chrono::seconds(60)))
        << "the node received " << node.node().counter("camera_poses_received") << " of " << f + 1
        << " camera poses within 60 s";
    afford_msgs::msg::AffordanceArray m;
    m.header().stamp().sec(100 + f);
    m.header().frame_id("camera_optical");
    m.embodiment("armar3");
    add_affordance(m, "G-Pr", X_WC.inverse() * X_WA, 0.8);
    add_affordance(m, "Hd", X_WC.inverse() * X_WA, 0.7).pose_indices()[0] = 0;  // the same pose, shared
    m.poses().pop_back();
    add_affordance(m, "Sp", Pose3(), 0.9);
    m.poses().back().orientation().w(std::nan(""));  // a broken pose: its affordance is skipped
    peer.affordances.write(m);
    ASSERT_TRUE(peer.received_at_least(std::size_t(f + 1))) << "frame " << f;
  }
  node.stop();
  worker.join();

  // The two labels at the shared pose are two actions, each tracked with a stable id.
  std::vector<std::vector<std::uint64_t>> ids;
  {
    for (const auto& m : peer.inbox.all()) {
      EXPECT_EQ(m.header().frame_id(), "world");
      ASSERT_EQ(m.hypotheses().size(), 2u);
      ids.push_back({m.hypotheses()[0].id(), m.hypotheses()[1].id()});
    }
  }
  EXPECT_EQ(ids.front(), ids.back());
  const auto last = peer.last();
  EXPECT_EQ(last.header().stamp().sec(), 102);
  const auto& h = last.hypotheses()[0];
  EXPECT_EQ(last.hypotheses()[1].affordances().at(0).label(), "Hd");
  const Pose3 mean = afford::dds::from_msg(h.pose().pose());
  EXPECT_LT((mean.translation() - X_WA.translation()).norm(), 1e-6);
  EXPECT_LT(mean.rotation().angularDistance(X_WA.rotation()), 1e-6);
  // Covariance in ROS order: x y z first (1 cm^2 shrunk by three observations), rotations last.
  EXPECT_LT(h.pose().covariance()[0], 1e-4);
  EXPECT_GT(h.pose().covariance()[35], 1e-3);
  ASSERT_EQ(h.affordances().size(), 1u);
  EXPECT_EQ(h.affordances()[0].label(), "G-Pr");
  EXPECT_EQ(h.affordances()[0].observation_count(), 3u);
  EXPECT_DOUBLE_EQ(h.affordances()[0].certainty(), 0.8);
  EXPECT_GT(h.affordances()[0].existence(), 0.85);
  ASSERT_EQ(h.end_effector_poses().size(), 1u);
  // A single pose is an action of one sample: the hypothesis itself.
  ASSERT_EQ(h.samples().size(), 1u);
  EXPECT_TRUE(afford::dds::from_msg(h.samples()[0].end_effector_poses().at(0))
                  .is_approx(afford::dds::from_msg(h.end_effector_poses()[0]), 1e-12));
  EXPECT_DOUBLE_EQ(h.samples()[0].certainty(), 0.8);
  EXPECT_EQ(h.first_seen().sec(), 100);
  EXPECT_EQ(h.last_seen().sec(), 102);
  EXPECT_EQ(node.node().counter("bad_inputs"), 3u);  // the broken affordance, each frame
  EXPECT_EQ(node.node().counter("frames_processed"), 3u);
  EXPECT_EQ(node.node().counter("created"), 2u);
}

TEST(FusionNode, RejectsAFrameItCannotPlaceAndKeepsFusing) {
  hf::FusionNode node(hf::FusionNodeParams{}, afford::test::loopback_node(141));
  std::thread worker([&] { node.run(); });
  Peer peer(141);
  ASSERT_TRUE(eventually([&] { return peer.matched(); }));
  afford_msgs::msg::AffordanceArray m;
  m.header().stamp().sec(5);
  m.header().frame_id("camera_optical");  // no camera pose known: cannot be placed
  add_affordance(m, "G-Pr", Pose3(), 0.8);
  peer.affordances.write(m);
  ASSERT_TRUE(eventually([&] { return node.node().counter("frames_rejected") == 1; }));
  m.header().stamp().sec(6);
  m.header().frame_id("world");
  peer.affordances.write(m);
  ASSERT_TRUE(peer.received_at_least(1));
  node.stop();
  worker.join();
  EXPECT_EQ(peer.last().hypotheses().size(), 1u);
  EXPECT_EQ(node.node().counter("frames_rejected"), 1u);
  EXPECT_EQ(node.node().counter("frames_processed"), 1u);
}

TEST(FusionNode, PatchesBecomeHypothesesAtTheirLocalCurvatureFrame) {
  hf::FusionNodeParams params;
  params.inputs = {"patches", "affordances"};
  hf::FusionNode node(params, afford::test::loopback_node(142));
  std::thread worker([&] { node.run(); });
  Peer peer(142);
  ASSERT_TRUE(eventually([&] { return peer.matched(); }))
      << peer.affordances.matched_readers() << peer.patches.matched_readers() << peer.camera.matched_readers()
      << peer.hypotheses.matched_writers();
  afford_msgs::msg::SurfacePatchArray m;
  m.header().stamp().sec(9);
  m.header().frame_id("world");
  m.patches().resize(1);
  auto& top = m.patches()[0];  // a flat patch facing up: placeable
  top.id(2);
  top.normal().z(1.0);
  top.local_curvature_frame().position().x(0.3);
  top.local_curvature_frame().position().z(0.75);
  top.local_curvature_frame().orientation().w(1.0);
  top.area(0.004);
  top.radius(0.035);
  top.primitive_id(0xFFFFFFFFu);
  peer.patches.write(m);
  ASSERT_TRUE(peer.received_at_least(1));
  node.stop();
  worker.join();
  const auto last = peer.last();
  ASSERT_EQ(last.hypotheses().size(), 1u);
  const auto& h = last.hypotheses()[0];
  EXPECT_NEAR(h.pose().pose().position().x(), 0.3, 1e-12);
  EXPECT_NEAR(h.pose().pose().position().z(), 0.75, 1e-12);
  ASSERT_FALSE(h.affordances().empty());
  EXPECT_EQ(h.affordances()[0].label(), "Sp");
  // The end effector is the LCF turned into the surface: its z points down.
  const Pose3 X_WE = afford::dds::from_msg(h.end_effector_poses()[0]);
  EXPECT_NEAR((X_WE.rotation() * Vector3d::UnitZ()).z(), -1.0, 1e-9);
}

TEST(FusionNode, BadParametersAreRefusedNamingThem) {
  auto error_of = [](hf::FusionNodeParams params) {
    try {
      hf::FusionNode node(params, afford::test::loopback_node(143));
    } catch (const afford::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  hf::FusionNodeParams p;
  p.inputs = {"radar"};
  EXPECT_NE(error_of(p).find("'radar'"), std::string::npos);
  p = {};
  p.camera_pose = {1, 2, 3};
  EXPECT_NE(error_of(p).find("camera_pose"), std::string::npos);
  p = {};
  p.fusion.removal_threshold = 2.0;
  EXPECT_NE(error_of(p).find("removal_threshold"), std::string::npos);
}

TEST(FusionMessages, AffordancesDecodeAndBadOnesNameTheField) {
  afford_msgs::msg::AffordanceArray m;
  add_affordance(m, "G-Pr", Pose3(), 0.5);
  const auto ok = hf::from_msg(m.affordances()[0], afford::dds::AffordancePoses(m));
  EXPECT_EQ(ok.label, "G-Pr");
  ASSERT_EQ(ok.X_FE.size(), 1u);
  // A bimanual affordance on the one pose and a second one.
  add_affordance(m, "Bi-G-Pr", Pose3(Eigen::Quaterniond::Identity(), Vector3d(0, 0.4, 0)), 0.5)
      .pose_indices()
      .insert(m.affordances().back().pose_indices().begin(), 0u);
  const auto pair = hf::from_msg(m.affordances()[1], afford::dds::AffordancePoses(m));
  ASSERT_EQ(pair.X_FE.size(), 2u);
  EXPECT_DOUBLE_EQ(pair.X_FE[1].translation().y(), 0.4);
  auto error_of = [](const afford_msgs::msg::AffordanceArray& array) {
    try {
      hf::from_msg(array.affordances().back(), afford::dds::AffordancePoses(array));
    } catch (const afford::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const auto one = [](const std::string& label, double certainty) {
    afford_msgs::msg::AffordanceArray array;
    add_affordance(array, label, Pose3(), certainty);
    return array;
  };
  auto a = one("G-Pr", 1.5);
  EXPECT_NE(error_of(a).find("certainty"), std::string::npos);
  a = one("G-Pr", 0.5);
  a.affordances()[0].pose_indices().clear();
  EXPECT_NE(error_of(a).find("pose_indices has 0"), std::string::npos);
  a = one("G-Pr", 0.5);
  a.affordances()[0].pose_indices()[0] = 3;
  EXPECT_NE(error_of(a).find("pose_indices[0] = 3 is past the array's 1 poses"), std::string::npos);
  a = one("G-Pr", 0.5);
  a.poses()[0].position().y(INFINITY);
  EXPECT_NE(error_of(a).find("poses[0]"), std::string::npos);
  a = one("", 0.5);
  EXPECT_NE(error_of(a).find("label"), std::string::npos);
}

TEST(FusionMessages, StampsConvertBothWays) {
  builtin_interfaces::msg::Time t;
  hf::set_seconds(t, 1765700000.25);
  EXPECT_EQ(t.sec(), 1765700000);
  EXPECT_EQ(t.nanosec(), 250000000u);
  EXPECT_NEAR(hf::to_seconds(t), 1765700000.25, 1e-6);
  hf::set_seconds(t, 3.9999999999);
  EXPECT_EQ(t.sec(), 4);
  EXPECT_EQ(t.nanosec(), 0u);
}

// A fusion restart keeps what was fused: the stopped node saves its snapshot, the new one restores
// it and publishes the same hypotheses before any new input; a corrupt snapshot is reported and
// the node fuses from scratch.
TEST(FusionNode, HypothesesSurviveARestartThroughTheSnapshot) {
  const std::string file =
      ::testing::TempDir() + "/afford_fusion_node_" + std::to_string(::getpid()) + ".snapshot";
  std::filesystem::remove(file);
  hf::FusionNodeParams params;
  params.camera_pose = {0, 0, 0, 0, 0, 0, 1};  // the camera at the world origin
  params.snapshot_file = file;
  std::vector<std::uint64_t> before;
  {
    hf::FusionNode node(params, afford::test::loopback_node(144));
    std::thread worker([&] { node.run(); });
    Peer peer(144);
    ASSERT_TRUE(eventually([&] { return peer.matched(); }));
    afford_msgs::msg::AffordanceArray m;
    m.header().stamp().sec(10);
    m.header().frame_id("world");
    add_affordance(m, "G-Pr", Pose3(Eigen::Quaterniond::Identity(), Vector3d(0.5, 0, 1)), 0.8);
    add_affordance(m, "Sp", Pose3(Eigen::Quaterniond::Identity(), Vector3d(1, 0.5, 0.7)), 0.9);
    peer.affordances.write(m);
    ASSERT_TRUE(peer.received_at_least(1));
    node.stop();
    worker.join();  // run() saves on the way out
    const auto last = peer.last();
    for (const auto& h : last.hypotheses()) before.push_back(h.id());
  }
  ASSERT_EQ(before.size(), 2u);
  ASSERT_TRUE(std::filesystem::exists(file));
  {
    hf::FusionNode restarted(params, afford::test::loopback_node(145));
    Peer peer(145);  // a late joiner: the restored array arrives through transient local
    ASSERT_TRUE(peer.received_at_least(1));
    std::vector<std::uint64_t> after;
    const auto last = peer.last();
    for (const auto& h : last.hypotheses()) after.push_back(h.id());
    EXPECT_EQ(after, before);
    EXPECT_EQ(restarted.node().counter("restored"), 2u);
  }
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x7f');  // corrupt the payload
  }
  hf::FusionNode fresh(params, afford::test::loopback_node(146));
  EXPECT_EQ(fresh.node().counter("snapshot_errors"), 1u);
  EXPECT_EQ(fresh.node().counter("restored"), 0u);
  std::filesystem::remove(file);
}
