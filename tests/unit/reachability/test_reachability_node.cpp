// The afford_reachability node over DDS: hypotheses in the world frame are scored with the
// hands' maps; H_R (eq. 13) comes out with stability per end effector and hotspots; a new base
// pose re-scores the same hypotheses; bad hypotheses and base poses are counted and skipped; a
// map of another robot is refused at start. And the message conversions.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>

#include <fstream>
#include <mutex>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/reachability/map_builder.hpp"
#include "afford/reachability/reachability_messages.hpp"
#include "afford/reachability/reachability_node.hpp"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "dds_test_support.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "test_support.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

namespace ra = afford::reachability;
using afford::geometry::Pose3;
using afford::test::eventually;
using Eigen::Vector3d;

namespace {

// The map files this process built, removed when it ends.
struct MapFiles {
  std::map<std::string, std::string> paths;
  ~MapFiles() {
    for (const auto& [hand, path] : paths) std::remove(path.c_str());
  }
};

// Maps of both hands, built once for the test process (a few seconds at 0.1 m voxels).
const std::string& map_path(const std::string& hand) {
  static MapFiles files;
  auto& paths = files.paths;
  if (!paths.count(hand)) {
    ra::MapBuildParams p;
    p.end_effector = hand;
    p.tip_link = hand == "left_hand" ? "l_hand_tcp" : "r_hand_tcp";
    // Under the sanitizers only the refusals run (the scoring test is skipped there), and they
    // need a map of the right robot and hand, not a dense one: 16 times fewer samples.
    const bool sanitized = afford::test::kSlowdown > 1.0;
    p.samples = sanitized ? 4096 : 65536;
    p.position_resolution = 0.10;
    p.prepass_samples = sanitized ? 1024 : 8192;
    p.threads = 2;
    const auto model = afford::robot::RobotModel::from_urdf_file(afford::robot::default_robot_path());
    // One file per test process: ctest runs this file's cases in parallel processes.
    const std::string path =
        ::testing::TempDir() + "/afford_node_" + std::to_string(::getpid()) + "_" + hand + ".map";
    ra::MapBuilder(model, p).build().save(path);
    paths[hand] = path;
  }
  return paths[hand];
}

ra::ReachabilityNodeParams params() {
  ra::ReachabilityNodeParams p;
  p.left_hand.map = map_path("left_hand");
  p.right_hand.map = map_path("right_hand");
  return p;
}

struct Peer {
  explicit Peer(int domain)
      : participant(afford::test::loopback_participant(domain)),
        hypotheses(participant, "/afford/hypotheses", "state"),
        base(participant, "/afford/robot/base_pose", "state"),
        reachable(participant, "/afford/reachable", "state", inbox.callback()),
        markers(participant, "/afford/reachability/markers", "state", marker_inbox.callback()) {}
  bool matched() {
    return hypotheses.matched_readers() > 0 && base.matched_readers() > 0 && reachable.matched_writers() > 0;
  }
  bool received_at_least(std::size_t n) { return inbox.at_least(n); }
  afford_msgs::msg::HypothesisArray last() { return inbox.last(); }
  afford::dds::Participant participant;
  afford::test::Inbox<afford_msgs::msg::HypothesisArray> inbox;
  afford::test::Inbox<visualization_msgs::msg::MarkerArray> marker_inbox;
  afford::dds::Writer<afford_msgs::msg::HypothesisArrayPubSubType> hypotheses;
  afford::dds::Writer<geometry_msgs::msg::PoseStampedPubSubType> base;
  afford::dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType> reachable;
  afford::dds::Reader<visualization_msgs::msg::MarkerArrayPubSubType> markers;
};

afford_msgs::msg::Hypothesis hypothesis(std::uint64_t id, const std::string& label,
                                        const std::vector<Pose3>& X_WE, std::uint32_t primitive) {
  afford_msgs::msg::Hypothesis h;
  h.id(id);
  afford::dds::to_msg(X_WE[0], h.pose().pose());
  for (const auto& X : X_WE) {
    h.end_effector_poses().emplace_back();
    afford::dds::to_msg(X, h.end_effector_poses().back());
  }
  h.primitive_ids().push_back(primitive);
  afford_msgs::msg::AffordanceBelief b;
  b.label(label);
  b.certainty(0.9);
  b.existence(0.8);
  h.affordances().push_back(b);
  return h;
}

// The centre of the left-hand map's most stable cell, in B: a pose the map says is reachable.
Pose3 reachable_left_hand() {
  const auto map = ra::StabilityMap::load(map_path("left_hand"));
  const auto& cells = map.stability_cells();
  const std::size_t best = std::max_element(cells.begin(), cells.end()) - cells.begin();
  const auto& h = map.header();
  const std::size_t orientations = h.orientation_count();
  const std::size_t voxel = best / orientations, o = best % orientations;
  const int iz = voxel % h.position_cells[2], iy = (voxel / h.position_cells[2]) % h.position_cells[1],
            ix = voxel / (h.position_cells[2] * h.position_cells[1]);
  const int iyaw = o % h.orientation_cells[2], ipitch = (o / h.orientation_cells[2]) % h.orientation_cells[1],
            iroll = o / (h.orientation_cells[2] * h.orientation_cells[1]);
  return Pose3(map.bin_rotation(iroll, ipitch, iyaw), map.voxel_center(ix, iy, iz));
}

// The left hand's pose hanging beside the hip, in B.
Pose3 hanging_left_hand() {
  Eigen::Matrix3d R;
  R.col(0) = -Vector3d::UnitX();
  R.col(1) = -Vector3d::UnitZ();
  R.col(2) = -Vector3d::UnitY();
  return Pose3(R, Vector3d(0.0, 0.18, 0.74));
}

// A hypothesis as reachability reads it: the one decoder, then its candidate.
ra::Candidate candidate(const afford_msgs::msg::Hypothesis& h) {
  return ra::candidate_of(afford::dds::from_msg(h));
}

}  // namespace

TEST(ReachabilityMessages, CandidateFromAHypothesis) {
  auto h = hypothesis(9, "G-Pr", {hanging_left_hand()}, 3);
  afford_msgs::msg::AffordanceBelief weaker;
  weaker.label("Hd");
  weaker.certainty(0.5);
  weaker.existence(0.5);
  h.affordances().push_back(weaker);
  const ra::Candidate c = candidate(h);
  EXPECT_EQ(c.id, 9u);
  EXPECT_EQ(c.label, "G-Pr");  // 0.72 beats 0.25
  EXPECT_EQ(c.primitive, 3u);
  ASSERT_EQ(c.end_effector_poses.size(), 1u);
  EXPECT_TRUE(c.end_effector_poses[0].is_approx(hanging_left_hand(), 1e-9));
  auto no_pose = h;
  no_pose.end_effector_poses().clear();
  EXPECT_THROW(candidate(no_pose), afford::InvalidInput);
  auto no_affordance = h;
  no_affordance.affordances().clear();
  EXPECT_THROW(candidate(no_affordance), afford::InvalidInput);
  auto nan = h;
  nan.end_effector_poses()[0].position().x(std::nan(""));
  EXPECT_THROW(candidate(nan), afford::InvalidInput);
}

// An action's samples: read with the hypothesis (a broken one named), and once scored the most
// stable sample goes first, its poses the hypothesis's, every sample with its own stability.
TEST(ReachabilityMessages, AnActionsMostStableSampleBecomesItsPose) {
  auto h = hypothesis(9, "G-Pr", {hanging_left_hand()}, 3);
  for (const auto& X : {hanging_left_hand(), reachable_left_hand()}) {
    afford_msgs::msg::ActionSample sample;
    sample.end_effector_poses().emplace_back();
    afford::dds::to_msg(X, sample.end_effector_poses().back());
    sample.certainty(0.9);
    h.samples().push_back(sample);
  }
  const ra::Candidate c = candidate(h);
  ASSERT_EQ(c.samples.size(), 2u);
  EXPECT_TRUE(c.samples[1][0].is_approx(reachable_left_hand(), 1e-9));
  ra::ScoredCandidate scored;
  scored.best_sample = 1;
  scored.sample_scores = {{{"left_hand", 0.0, 0.0, false, Pose3()}},
                          {{"left_hand", 0.7, 0.1, true, Pose3()}}};
  scored.scores = scored.sample_scores[1];
  scored.stability = 0.7;
  auto out = h;
  ra::annotate(scored, out);
  EXPECT_TRUE(afford::dds::from_msg(out.end_effector_poses().at(0)).is_approx(reachable_left_hand(), 1e-9));
  ASSERT_EQ(out.samples().size(), 2u);
  EXPECT_TRUE(afford::dds::from_msg(out.samples()[0].end_effector_poses().at(0))
                  .is_approx(reachable_left_hand(), 1e-9));
  ASSERT_EQ(out.samples()[0].stability().size(), 1u);
  EXPECT_DOUBLE_EQ(out.samples()[0].stability()[0].stability(), 0.7);
  EXPECT_FALSE(out.samples()[1].stability()[0].reachable());
  auto broken = h;
  broken.samples()[1].end_effector_poses()[0].orientation().w(std::nan(""));
  try {
    candidate(broken);
    ADD_FAILURE() << "a broken sample pose was accepted";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("samples[1]"), std::string::npos) << e.what();
  }
}

TEST(ReachabilityNode, ScoresHypothesesAndReScoresWhenTheBaseMoves) {
  AFFORD_SKIP_UNDER_SANITIZERS(
      "scores well-formed hypotheses on maps it builds; the node's refusals are tested beside it");
  ra::ReachabilityNode node(params(), afford::test::loopback_node(150));
  std::thread worker([&] { node.run(); });
  Peer peer(150);
  ASSERT_TRUE(eventually([&] { return peer.matched(); }));

  // The robot stands at (2, 1) in the world, turned 90 degrees: B's x is the world's y.
  const Pose3 X_WB(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ())),
                   Vector3d(2.0, 1.0, 0.0));
  geometry_msgs::msg::PoseStamped base;
  base.header().frame_id("world");
  afford::dds::to_msg(X_WB, base.pose());
  peer.base.write(base);
  ASSERT_TRUE(eventually([&] { return node.node().counter("base_pose_updates") == 1; }));
  // The maps' eq. 11 voxels, one CUBE_LIST per hand, placed at the new base pose.
  ASSERT_TRUE(eventually([&] {
    if (!peer.marker_inbox.at_least(1)) return false;
    const auto last = peer.marker_inbox.last();
    return last.markers().size() == 2 && std::abs(last.markers()[0].pose().position().x() - 2.0) < 1e-9;
  }));
  {
    const auto last = peer.marker_inbox.last();
    const auto& marker = last.markers()[0];
    EXPECT_EQ(marker.ns(), "stability/left_hand");
    EXPECT_EQ(marker.type(), visualization_msgs::msg::Marker_Constants::CUBE_LIST);
    EXPECT_EQ(marker.points().size(), ra::StabilityMap::load(map_path("left_hand")).filled_voxels());
    EXPECT_EQ(marker.colors().size(), marker.points().size());
  }

  afford_msgs::msg::HypothesisArray in;
  in.header().frame_id("world");
  in.header().stamp().sec(5);
  in.hypotheses().push_back(hypothesis(1, "G-Pr", {X_WB * reachable_left_hand()}, 7));
  // Three metres away: not in H_R.
  in.hypotheses().push_back(
      hypothesis(2, "G-Pr", {Pose3(Eigen::Quaterniond::Identity(), Vector3d(5, 5, 1))}, 8));
  auto broken = hypothesis(3, "G-Pr", {X_WB * hanging_left_hand()}, 7);
  broken.end_effector_poses()[0].orientation().w(std::nan(""));
  in.hypotheses().push_back(broken);
  peer.hypotheses.write(in);
  ASSERT_TRUE(peer.received_at_least(1));
  auto out = peer.last();
  EXPECT_EQ(out.header().stamp().sec(), 5);
  EXPECT_EQ(out.header().frame_id(), "world");
  ASSERT_EQ(out.hypotheses().size(), 1u);
  const auto& h = out.hypotheses()[0];
  EXPECT_EQ(h.id(), 1u);
  ASSERT_EQ(h.stability().size(), 2u);  // both hands score unimanual grasps
  EXPECT_EQ(h.stability()[0].end_effector(), "left_hand");
  EXPECT_TRUE(h.stability()[0].reachable());
  EXPECT_GT(h.stability()[0].stability(), 0.5);  // the map's best cell
  EXPECT_GT(h.stability()[0].manipulability(), 0.0);
  EXPECT_TRUE(h.hotspot());  // the only reachable point of primitive 7
  EXPECT_EQ(node.node().counter("bad_inputs"), 1u);
  EXPECT_EQ(node.node().counter("reachable"), 1u);

  // The robot walks 3 m away: the same hypotheses, re-scored, leave H_R; nothing is dropped from
  // the node's input, so walking back brings hypothesis 1 back without a new HypothesisArray.
  afford::dds::to_msg(Pose3(X_WB.rotation(), Vector3d(2.0, -2.0, 0.0)), base.pose());
  peer.base.write(base);
  ASSERT_TRUE(peer.received_at_least(2));
  EXPECT_TRUE(eventually([&] { return peer.last().hypotheses().empty(); }));
  afford::dds::to_msg(X_WB, base.pose());
  peer.base.write(base);
  ASSERT_TRUE(peer.received_at_least(3));
  EXPECT_TRUE(eventually([&] { return peer.last().hypotheses().size() == 1; }));

  // A bad base pose is counted and ignored; a frame in another frame is rejected.
  base.pose().orientation().w(std::nan(""));
  peer.base.write(base);
  ASSERT_TRUE(eventually([&] { return node.node().counter("bad_inputs") == 2; }));
  in.header().frame_id("camera");
  peer.hypotheses.write(in);
  ASSERT_TRUE(eventually([&] { return node.node().counter("frames_rejected") == 1; }));
  node.stop();
  worker.join();
}

// X_WB from /tf (world <- base_footprint, the newest): the node's base_pose parameter is the
// identity, so only /tf puts the robot where the hypothesis is reachable; a base that moves on
// /tf re-scores the hypotheses.
TEST(ReachabilityNode, TakesTheBasePoseFromTfBeforeThePoseTopic) {
  AFFORD_SKIP_UNDER_SANITIZERS(
      "scores well-formed hypotheses on maps it builds; the node's refusals are tested beside it");
  constexpr int kDomain = 217;
  ra::ReachabilityNode node(params(), afford::test::loopback_node(kDomain));
  std::thread worker([&] { node.run(); });
  Peer peer(kDomain);
  afford::dds::Writer<tf2_msgs::msg::TFMessagePubSubType> tf(peer.participant, "/tf", "tf");
  ASSERT_TRUE(eventually([&] { return peer.matched() && tf.matched_readers() > 0; }))
      << "waited for the node's readers";
  const auto send_base = [&](const Pose3& X_WB, std::int32_t sec) {
    auto m = afford::test::tf_message("world", "base_footprint", X_WB, sec);
    tf.write(m);
  };
  const Pose3 X_WB(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ())),
                   Vector3d(2.0, 1.0, 0.0));
  send_base(X_WB, 10);
  afford_msgs::msg::HypothesisArray in;
  in.header().frame_id("world");
  in.header().stamp().sec(10);
  in.hypotheses().push_back(hypothesis(1, "G-Pr", {X_WB * reachable_left_hand()}, 7));
  peer.hypotheses.write(in);
  ASSERT_TRUE(eventually([&] { return peer.received_at_least(1) && peer.last().hypotheses().size() == 1; }))
      << "waited for the hypothesis to be reachable from the base pose on /tf";
  // /tf moves the base 3 m away: re-scored, the hypothesis leaves H_R; back again, it returns.
  send_base(Pose3(X_WB.rotation(), Vector3d(2.0, -2.0, 0.0)), 11);
  ASSERT_TRUE(eventually([&] { return peer.last().hypotheses().empty(); }))
      << "waited for the re-score after /tf moved";
  send_base(X_WB, 12);
  ASSERT_TRUE(eventually([&] { return peer.last().hypotheses().size() == 1; }))
      << "waited for the re-score back";
  EXPECT_EQ(node.node().counter("tf_lookup_failures"), 0u);
  node.stop();
  worker.join();
}

TEST(ReachabilityNode, RefusesAMapOfAnotherRobotOrEndEffector) {
  auto p = params();
  std::swap(p.left_hand.map, p.right_hand.map);
  try {
    ra::ReachabilityNode node(p, afford::test::loopback_node(151));
    FAIL() << "a right-hand map was accepted for the left hand";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("right_hand"), std::string::npos) << e.what();
  }
  // Another robot: the humanoid with a heavier torso.
  std::ifstream in(afford::robot::default_robot_path());
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  urdf.replace(urdf.find("<mass value=\"15.0\"/>"), 20, "<mass value=\"25.0\"/>");
  const std::string other = ::testing::TempDir() + "/afford_heavy.urdf";
  std::ofstream(other) << urdf;
  p = params();
  p.robot = other;
  try {
    ra::ReachabilityNode node(p, afford::test::loopback_node(151));
    FAIL() << "a map of another robot was accepted";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("built for robot"), std::string::npos) << e.what();
  }
  p = ra::ReachabilityNodeParams{};
  EXPECT_THROW(ra::ReachabilityNode(p, afford::test::loopback_node(151)),
               afford::InvalidInput);  // no map at all
}
