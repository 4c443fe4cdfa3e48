// The afford_affordance_hierarchy node over DDS: primitives in, affordances out with the
// primitives' stamp and ids; a malformed primitive is skipped and counted while the others are
// used; every extractor contributes with its source; max_published keeps the most certain.
#include <gtest/gtest.h>

#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "afford/affordance_hierarchy/affordance_messages.hpp"
#include "afford/affordance_hierarchy/hierarchy_node.hpp"
#include "afford/common/error.hpp"
#include "afford/perception/perception_messages.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "shapes.hpp"
#include "dds_test_support.hpp"
#include "test_support.hpp"

namespace ah = afford::affordance_hierarchy;
using afford::test::eventually;
using Eigen::Vector3d;
namespace Constants = afford_msgs::msg::Affordance_Constants;

namespace {

afford_msgs::msg::PrimitiveArray scene(std::int32_t sec) {
  afford_msgs::msg::PrimitiveArray m;
  m.header().stamp().sec(sec);
  m.header().frame_id("world");
  auto add = [&](afford::perception::Primitive p, std::uint32_t id, double area) {
    p.id = id;
    p.up = Vector3d::UnitZ();
    p.area = area;
    m.primitives().emplace_back();
    afford::perception::to_msg(p, m.primitives().back());
  };
  add(afford::test::disc(0.20, 1.2), 7, 0.126);                                           // a valve wheel
  add(afford::test::rectangle(1.0, 1.0, Vector3d::UnitZ(), Vector3d::UnitX(), {2, 0, 0}), 9, 1.0);  // a floor
  m.primitives().emplace_back();
  afford::perception::to_msg(afford::test::rectangle(0.2, 0.2), m.primitives().back());
  m.primitives().back().id(11);
  m.primitives().back().type(5);  // no such type: skipped and counted
  return m;
}

struct Latest {
  std::mutex mutex;
  std::optional<afford_msgs::msg::AffordanceArray> message;
};

// The other side of the node: writes primitives, keeps the newest AffordanceArray.
struct Peer {
  explicit Peer(int domain)
      : participant(afford::test::loopback_participant(domain)),
        primitives(participant, "/afford/primitives", "state"),
        affordances(participant, "/afford/affordances", "state",
                    [this](afford_msgs::msg::AffordanceArray& m, const auto&) {
                      std::lock_guard<std::mutex> lock(got.mutex);
                      got.message = m;
                    }) {}
  bool matched() { return primitives.matched_readers() > 0 && affordances.matched_writers() > 0; }
  bool received() {
    return eventually([&] {
      std::lock_guard<std::mutex> lock(got.mutex);
      return got.message.has_value();
    });
  }
  afford::dds::Participant participant;
  Latest got;
  afford::dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives;
  afford::dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType> affordances;
};

}  // namespace

TEST(HierarchyNode, PublishesTheHierarchysAffordancesForThePrimitivesAndSkipsBadOnes) {
  afford::dds::NodeOptions options;
  options.participant = afford::test::loopback_participant(114);
  options.status_period = 0;
  ah::HierarchyNodeParams params;
  params.extraction.threshold = 0.7;
  ah::HierarchyNode node(params, options);
  std::thread worker([&] { node.run(); });

  Peer peer(114);
  ASSERT_TRUE(eventually([&] { return peer.matched(); }));
  auto message = scene(42);
  peer.primitives.write(message);
  ASSERT_TRUE(peer.received());
  node.stop();
  worker.join();

  auto& got = peer.got;
  std::lock_guard<std::mutex> lock(got.mutex);
  const auto& m = *got.message;
  EXPECT_EQ(m.header().stamp().sec(), 42);
  EXPECT_EQ(m.header().frame_id(), "world");
  std::map<std::pair<std::string, std::uint32_t>, int> count;
  for (const auto& a : m.affordances()) {
    EXPECT_GE(a.certainty(), 0.7);
    EXPECT_LE(a.certainty(), 1.0);
    EXPECT_EQ(a.source(), Constants::SOURCE_HIERARCHY);
    EXPECT_EQ(a.embodiment(), "armar3");
    ASSERT_FALSE(a.primitive_ids().empty());
    EXPECT_EQ(a.end_effector_poses().size(), a.primitive_ids().size());
    EXPECT_NE(a.primitive_ids()[0], 11u);
    ++count[{a.label(), a.primitive_ids()[0]}];

  }
  EXPECT_GT((count[{"Bi-Tn", 7}]), 0);  // the valve
  EXPECT_GT((count[{"Sp", 9}]), 100);   // the floor
  EXPECT_EQ((count[{"Sp", 7}]), 0);
  EXPECT_GE(node.node().counter("bad_inputs"), 1u);
  EXPECT_EQ(node.node().counter("frames_processed"), 1u);
  EXPECT_EQ(node.node().counter("affordances_published"), m.affordances().size());
}

TEST(HierarchyNode, EveryExtractorContributesAndMaxPublishedKeepsEveryLabel) {
  afford::dds::NodeOptions options;
  options.participant = afford::test::loopback_participant(115);
  options.status_period = 0;
  ah::HierarchyNodeParams params;
  params.extractors = {"hierarchy", "whole_body_rules", "patch_heuristics"};
  params.max_published = 300;
  ah::HierarchyNode node(params, options);
  std::thread worker([&] { node.run(); });

  Peer peer(115);
  afford::dds::Writer<afford_msgs::msg::SurfacePatchArrayPubSubType> patches(peer.participant, "/afford/patches",
                                                                            "state");
  ASSERT_TRUE(eventually([&] { return peer.matched() && patches.matched_readers() > 0; }));
  afford_msgs::msg::SurfacePatchArray patch_message;
  patch_message.patches().resize(2);
  auto& wall = patch_message.patches()[0];  // a flat patch facing +x: pushable
  wall.id(3);
  wall.normal().x(1.0);
  wall.local_curvature_frame().orientation().w(1.0);
  wall.area(0.003);
  wall.radius(0.03);
  auto& broken = patch_message.patches()[1];  // a zero normal: skipped and counted
  broken.id(4);
  broken.local_curvature_frame().orientation().w(1.0);
  patches.write(patch_message);
  // The node uses the newest patches it has when primitives arrive: wait until they can have.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto message = scene(43);
  peer.primitives.write(message);
  ASSERT_TRUE(peer.received());
  node.stop();
  worker.join();

  auto& got = peer.got;
  std::lock_guard<std::mutex> lock(got.mutex);
  const auto& all = got.message->affordances();
  EXPECT_EQ(all.size(), 300u);
  EXPECT_GT(node.node().counter("affordances_truncated"), 0u);
  std::set<std::uint8_t> sources;
  std::set<std::pair<std::uint8_t, std::string>> labels;
  for (const auto& a : all) sources.insert(a.source()), labels.insert({a.source(), a.label()});
  // Of the ~10^5 found, 300 are kept, and labels with orientation terms (certainty <= 0.9992)
  // are among them next to the saturated grasps (exactly 1).
  EXPECT_TRUE(labels.count({Constants::SOURCE_HIERARCHY, "Bi-Tn"}));
  EXPECT_TRUE(labels.count({Constants::SOURCE_HIERARCHY, "Sp"}));
  EXPECT_TRUE(labels.count({Constants::SOURCE_RULE_SET, "Sp"}));
  EXPECT_TRUE(labels.count({Constants::SOURCE_PATCH, "Ps"}));
  EXPECT_TRUE(sources.count(Constants::SOURCE_HIERARCHY));
  EXPECT_TRUE(sources.count(Constants::SOURCE_RULE_SET));
  EXPECT_TRUE(sources.count(Constants::SOURCE_PATCH));
  EXPECT_GE(node.node().counter("bad_inputs"), 2u);  // the bad primitive and the bad patch
}

TEST(HierarchyNode, BadParametersAreRefusedNamingTheValue) {
  afford::dds::NodeOptions options;
  options.participant = afford::test::loopback_participant(116);
  options.status_period = 0;
  auto error_of = [&](ah::HierarchyNodeParams params) {
    try {
      ah::HierarchyNode node(params, options);
    } catch (const afford::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  ah::HierarchyNodeParams p;
  p.extractors = {"magic"};
  EXPECT_NE(error_of(p).find("'magic'"), std::string::npos);
  p = {};
  p.labels = {"Fly"};
  EXPECT_NE(error_of(p).find("'Fly'"), std::string::npos);
  p = {};
  p.embodiment = "/nonexistent/robot.yaml";
  EXPECT_NE(error_of(p).find("/nonexistent/robot.yaml"), std::string::npos);
  p = {};
  p.hierarchy_files = {"/nonexistent/mine.yaml"};
  EXPECT_NE(error_of(p).find("/nonexistent/mine.yaml"), std::string::npos);
}

TEST(AffordanceMessages, PatchesDecodeAndBadOnesNameTheField) {
  afford_msgs::msg::SurfacePatch m;
  m.id(5);
  m.normal().z(2.0);
  m.local_curvature_frame().orientation().w(1.0);
  m.curvature_min(-10.0);
  m.area(0.01);
  const auto p = ah::from_msg(m);
  EXPECT_NEAR(p.normal.z(), 1.0, 1e-12);  // normalized
  EXPECT_EQ(p.kappa_min, -10.0);
  m.curvature_max(std::nan(""));
  try {
    ah::from_msg(m);
    FAIL() << "a NaN curvature was accepted";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("SurfacePatch 5: curvature_max"), std::string::npos) << e.what();
  }
}

TEST(AffordanceMessages, TruncationSharesTheMaximumAmongLabelsMostCertainFirst) {
  std::vector<afford_msgs::msg::Affordance> a;
  auto add = [&](const std::string& label, double c) {
    a.emplace_back();
    a.back().label(label);
    a.back().certainty(c);
  };
  for (int i = 0; i < 10; ++i) add("G-Pl", 1.0);
  add("Sp", 0.8), add("Sp", 0.95), add("Sp", 0.9), add("Bi-Tn", 0.7);
  EXPECT_EQ(ah::keep_most_certain_per_label(a, 5), 9u);  // round robin: G-Pl Sp Bi-Tn, G-Pl Sp
  std::map<std::string, std::vector<double>> by_label;
  for (const auto& x : a) by_label[x.label()].push_back(x.certainty());
  EXPECT_EQ(by_label["Bi-Tn"].size(), 1u);
  EXPECT_EQ(by_label["Sp"], (std::vector<double>{0.95, 0.9}));  // its two most certain, in order
  EXPECT_EQ(by_label["G-Pl"].size(), 2u);
  EXPECT_EQ(ah::keep_most_certain_per_label(a, 0), 0u);
  EXPECT_EQ(a.size(), 5u);
}
