// The afford_affordance_hierarchy node over DDS: primitives in, affordances out with the
// primitives' stamp and ids; a malformed primitive is skipped and counted while the others are
// used; every extractor contributes with its source; max_published keeps the most certain.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "afford/affordance_hierarchy/affordance_messages.hpp"
#include "afford/affordance_hierarchy/hierarchy_node.hpp"
#include "afford/common/error.hpp"
#include "afford/dds/affordance_array.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "dds_test_support.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "shapes.hpp"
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
  auto add = [&](afford::domain::Primitive p, std::uint32_t id, double area) {
    p.id = id;
    p.up = Vector3d::UnitZ();
    p.area = area;
    m.primitives().emplace_back();
    afford::dds::to_msg(p, m.primitives().back());
  };
  add(afford::test::disc(0.20, 1.2), 7, 0.126);  // a valve wheel
  add(afford::test::rectangle(1.0, 1.0, Vector3d::UnitZ(), Vector3d::UnitX(), {2, 0, 0}), 9, 1.0);  // a floor
  m.primitives().emplace_back();
  afford::dds::to_msg(afford::test::rectangle(0.2, 0.2), m.primitives().back());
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
  EXPECT_EQ(m.embodiment(), "armar3");
  // Each pose once in the table: the hierarchy evaluates several labels at a pose.
  EXPECT_LT(m.poses().size(), m.affordances().size());
  std::map<std::pair<std::string, std::uint32_t>, int> count;
  std::set<std::uint32_t> floor_actions;
  for (const auto& a : m.affordances()) {
    EXPECT_GE(a.certainty(), 0.7);
    EXPECT_LE(a.certainty(), 1.0);
    EXPECT_EQ(a.source(), Constants::SOURCE_HIERARCHY);
    ASSERT_FALSE(a.primitive_ids().empty());
    EXPECT_EQ(a.pose_indices().size(), a.primitive_ids().size());
    for (const auto i : a.pose_indices()) EXPECT_LT(i, m.poses().size());
    EXPECT_NE(a.primitive_ids()[0], 11u);
    ++count[{a.label(), a.primitive_ids()[0]}];
    EXPECT_GT(a.action(), 0u);  // every sample is of an action
    if (a.label() == "Sp" && a.primitive_ids()[0] == 9) floor_actions.insert(a.action());
  }
  EXPECT_GT((count[{"Bi-Tn", 7}]), 0);  // the valve
  // The floor is one support action: its kept samples, spread over it.
  EXPECT_EQ((count[{"Sp", 9}]), int(ah::ActionParams{}.max_samples));
  EXPECT_EQ(floor_actions.size(), 1u);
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
  params.extractors = {"hierarchy", "whole_body_rules"};
  params.max_published = 300;
  ah::HierarchyNode node(params, options);
  std::thread worker([&] { node.run(); });

  Peer peer(115);
  ASSERT_TRUE(eventually([&] { return peer.matched(); }));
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
  EXPECT_TRUE(sources.count(Constants::SOURCE_HIERARCHY));
  EXPECT_TRUE(sources.count(Constants::SOURCE_RULE_SET));
  EXPECT_EQ(sources.size(), 2u);
  EXPECT_GE(node.node().counter("bad_inputs"), 1u);  // the bad primitive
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

// to_msg selects before it builds messages, by each pair's quota; a plain round robin over
// sorted groups, as the rule is stated, must keep the same ones, ties and all.
TEST(AffordanceMessages, TruncationKeepsWhatARoundRobinKeeps) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<ah::Extraction, 2> ex;
    const std::vector<std::uint32_t> ids = {9};
    std::vector<std::pair<int, std::uint32_t>> items;  // (source, pose index = x of its pose), in order
    for (int s = 0; s < 2; ++s) {
      ex[s].labels = {"G-Pl", "Sp", "Ln", "Bi-Tn", "Pu"};
      const int n = std::uniform_int_distribution<int>(0, 60)(rng);
      for (int i = 0; i < n; ++i) {
        // Skewed labels and a few certainty values, so groups differ in size and ties are common.
        const auto label =
            std::uint32_t(std::min(4.0, std::floor(std::exponential_distribution<double>(0.8)(rng))));
        const double c = 0.5 + 0.1 * std::uniform_int_distribution<int>(0, 5)(rng);
        const auto pose = std::uint32_t(ex[s].poses.size());
        ex[s].poses.push_back(
            {0, afford::geometry::Pose3(Eigen::Quaterniond::Identity(), Vector3d(pose, s, 0))});
        ex[s].affordances.push_back({label, 0, pose, ah::Extraction::kNone, c});
        items.emplace_back(s, pose);
      }
    }
    const std::size_t max = std::uniform_int_distribution<std::size_t>(1, 80)(rng);
    afford_msgs::msg::AffordanceArray got;
    const std::size_t dropped =
        ah::to_msg({{Constants::SOURCE_HIERARCHY, &ex[0], &ids}, {Constants::SOURCE_RULE_SET, &ex[1], &ids}},
                   "human", max, got);

    // The rule as stated: groups in order of first appearance, each sorted most certain first
    // (stable), taken rank by rank.
    std::vector<std::pair<int, std::uint32_t>> order;  // (source, label) of each group
    std::vector<std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const auto& a = ex[items[i].first].affordances[items[i].second];
      const auto key = std::make_pair(items[i].first, a.label);
      auto it = std::find(order.begin(), order.end(), key);
      if (it == order.end()) order.push_back(key), groups.emplace_back(), it = order.end() - 1;
      groups[std::size_t(it - order.begin())].push_back(i);
    }
    const auto certainty = [&](std::size_t i) {
      return ex[items[i].first].affordances[items[i].second].certainty;
    };
    for (auto& g : groups) {
      std::stable_sort(g.begin(), g.end(),
                       [&](std::size_t a, std::size_t b) { return certainty(a) > certainty(b); });
    }
    std::vector<char> keep(items.size(), items.size() <= max ? 1 : 0);
    for (std::size_t rank = 0, kept = 0; items.size() > max && kept < max; ++rank) {
      for (const auto& g : groups) {
        if (rank < g.size() && kept < max) keep[g[rank]] = 1, ++kept;
      }
    }
    std::vector<std::pair<int, std::uint32_t>> expected, kept_items;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (keep[i]) expected.push_back(items[i]);
    }
    for (const auto& m : got.affordances()) {
      const auto& p = got.poses().at(m.pose_indices().at(0)).position();
      kept_items.emplace_back(int(p.y()), std::uint32_t(p.x()));
    }
    ASSERT_EQ(kept_items, expected) << "trial " << trial << ", max " << max << ", " << items.size()
                                    << " candidates";
    EXPECT_EQ(dropped, items.size() - expected.size());
  }
}

TEST(AffordanceMessages, TruncationSharesTheMaximumAmongLabelsMostCertainFirst) {
  ah::Extraction hierarchy;
  hierarchy.labels = {"G-Pl", "Sp", "Bi-Tn"};
  hierarchy.poses.resize(2);
  hierarchy.poses[1].pose = afford::geometry::Pose3(Eigen::Quaterniond::Identity(), Vector3d(0.0, 0.3, 1.0));
  auto add = [](ah::Extraction& e, std::uint32_t label, double c, std::uint32_t e2 = ah::Extraction::kNone) {
    e.affordances.push_back({label, 1, 0, e2, c});
  };
  for (int i = 0; i < 10; ++i) add(hierarchy, 0, 1.0);
  add(hierarchy, 1, 0.8), add(hierarchy, 1, 0.95), add(hierarchy, 1, 0.9), add(hierarchy, 2, 0.7, 1);
  const std::vector<std::uint32_t> ids = {40, 41};
  const ah::SourceExtraction from_hierarchy{Constants::SOURCE_HIERARCHY, &hierarchy, &ids};

  afford_msgs::msg::AffordanceArray array;
  const auto& a = array.affordances();
  EXPECT_EQ(ah::to_msg({from_hierarchy}, "armar3", 5, array), 9u);  // round robin: G-Pl Sp Bi-Tn, G-Pl Sp
  std::map<std::string, std::vector<double>> by_label;
  for (const auto& x : a) by_label[x.label()].push_back(x.certainty());
  EXPECT_EQ(by_label["Bi-Tn"].size(), 1u);
  EXPECT_EQ(by_label["Sp"], (std::vector<double>{0.95, 0.9}));  // its two most certain, in order
  EXPECT_EQ(by_label["G-Pl"].size(), 2u);
  // Each kept one is its message: the primitive's id, both hands of a pair; the embodiment once,
  // and the two poses once each in the table though five affordances use them.
  ASSERT_EQ(a.size(), 5u);
  EXPECT_EQ(array.embodiment(), "armar3");
  ASSERT_EQ(array.poses().size(), 2u);
  for (const auto& x : a) {
    EXPECT_EQ(x.source(), Constants::SOURCE_HIERARCHY);
    const std::size_t hands = x.label() == "Bi-Tn" ? 2 : 1;
    EXPECT_EQ(x.primitive_ids(), std::vector<std::uint32_t>(hands, 41u));
    ASSERT_EQ(x.pose_indices().size(), hands);
    EXPECT_EQ(array.poses().at(x.pose_indices().back()).position().y(), hands == 2 ? 0.3 : 0.0);
  }
  EXPECT_EQ(afford::dds::AffordancePoses(array).of(a.back()).back().translation().z(),
            a.back().label() == "Bi-Tn" ? 1.0 : 0.0);

  // No maximum: all 14, in order.
  EXPECT_EQ(ah::to_msg({from_hierarchy}, "armar3", 0, array), 0u);
  ASSERT_EQ(a.size(), 14u);
  EXPECT_EQ(a[10].certainty(), 0.8);

  // A task's label first: all three Sp kept before the round robin shares the other two places;
  // with two places, its two most certain alone.
  const ah::AffordanceFilter sp = [](const ah::Extraction& e, const ah::Extraction::Affordance& x) {
    return e.label(x) == "Sp";
  };
  EXPECT_EQ(ah::to_msg({from_hierarchy}, "armar3", 5, array, sp), 9u);
  by_label.clear();
  for (const auto& x : a) by_label[x.label()].push_back(x.certainty());
  EXPECT_EQ(by_label["Sp"], (std::vector<double>{0.8, 0.95, 0.9}));
  EXPECT_EQ(by_label["G-Pl"].size(), 1u);
  EXPECT_EQ(by_label["Bi-Tn"].size(), 1u);
  EXPECT_EQ(ah::to_msg({from_hierarchy}, "armar3", 2, array, sp), 12u);
  by_label.clear();
  for (const auto& x : a) by_label[x.label()].push_back(x.certainty());
  EXPECT_EQ(by_label.size(), 1u);
  EXPECT_EQ(by_label["Sp"], (std::vector<double>{0.95, 0.9}));

  // A label is shared per source: the rule set's Sp is a pair of its own, after the hierarchy's.
  ah::Extraction rules;
  rules.labels = {"Ln", "Sp"};
  rules.poses.resize(2);
  for (int i = 0; i < 3; ++i) add(rules, 1, 0.99);
  const ah::SourceExtraction from_rules{Constants::SOURCE_RULE_SET, &rules, &ids};
  EXPECT_EQ(ah::to_msg({from_hierarchy, from_rules}, "armar3", 6, array), 11u);
  std::map<std::pair<int, std::string>, int> count;
  for (const auto& x : a) ++count[{x.source(), x.label()}];
  EXPECT_EQ(count[std::make_pair(int(Constants::SOURCE_HIERARCHY), std::string("G-Pl"))], 2);
  EXPECT_EQ(count[std::make_pair(int(Constants::SOURCE_HIERARCHY), std::string("Sp"))], 2);
  EXPECT_EQ(count[std::make_pair(int(Constants::SOURCE_HIERARCHY), std::string("Bi-Tn"))], 1);
  EXPECT_EQ(count[std::make_pair(int(Constants::SOURCE_RULE_SET), std::string("Sp"))], 1);
  EXPECT_EQ(a.back().source(), Constants::SOURCE_RULE_SET);  // the kept ones stay in their order
}

// With an action radius the node samples only around the base: from its base_pose parameter at
// first, then from /afford/robot/base_pose when the robot moves.
TEST(HierarchyNode, AnActionRadiusFollowsTheBase) {
  constexpr int kDomain = 224;
  ah::HierarchyNodeParams params;
  params.labels = {"Sp"};
  params.extraction.action_radius = 1.0;
  params.base_pose = {0, 0, 0, 0, 0, 0, 1};
  params.tf.use_tf = false;
  afford::dds::NodeOptions options;
  options.participant = afford::test::loopback_participant(kDomain);
  ah::HierarchyNode node(params, options);
  std::thread worker([&] { node.run(); });
  Peer peer(kDomain);
  afford::dds::Writer<geometry_msgs::msg::PoseStampedPubSubType> base(peer.participant,
                                                                      "/afford/robot/base_pose", "state");
  ASSERT_TRUE(eventually([&] { return peer.matched() && base.matched_readers() > 0; }))
      << "waited for the node's readers and writer";
  afford_msgs::msg::PrimitiveArray floor;
  floor.header().frame_id("world");
  auto p = afford::test::rectangle(6.0, 6.0);
  p.id = 3;
  p.up = Vector3d::UnitZ();
  floor.primitives().emplace_back();
  afford::dds::to_msg(p, floor.primitives().back());
  // The newest affordances' largest distance from (x, 0), once a message with stamp `sec` came.
  const auto farthest_from = [&](double x, std::int32_t sec) {
    double farthest = -1.0;
    const bool got = eventually(
        [&] {
          floor.header().stamp().sec(sec);
          peer.primitives.write(floor);
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          std::lock_guard<std::mutex> lock(peer.got.mutex);
          if (!peer.got.message || peer.got.message->header().stamp().sec() != sec) return false;
          farthest = 0.0;
          for (const auto& a : peer.got.message->affordances()) {
            const auto& t = peer.got.message->poses().at(a.pose_indices().at(0)).position();
            farthest = std::max(farthest, std::hypot(t.x() - x, t.y()));
          }
          return !peer.got.message->affordances().empty();
        },
        std::chrono::seconds(60));
    EXPECT_TRUE(got) << "waited for affordances of the frame stamped " << sec;
    return farthest;
  };
  EXPECT_LE(farthest_from(0.0, 1), 1.0 + 1e-6)
      << "sampled beyond the action radius around the base_pose parameter";
  geometry_msgs::msg::PoseStamped moved;
  moved.header().frame_id("world");
  moved.pose().position().x(2.0);
  moved.pose().orientation().w(1.0);
  base.write(moved);
  // The pose and the frames arrive on different topics: a frame may still be taken before it.
  bool followed = false;
  for (std::int32_t sec = 2; sec < 40 && !followed; ++sec) {
    const double far = farthest_from(2.0, sec);
    followed = far >= 0.0 && far <= 1.0 + 1e-6;
  }
  EXPECT_TRUE(followed) << "the affordances did not follow the base to (2, 0) within 38 frames";
  EXPECT_GT(node.node().counter("samples_evaluated"), 0u);
  node.stop();
  worker.join();
}

// A pending task: its label is extracted though `labels` leaves it out, its region at full
// resolution beyond the action radius, and its affordances are published before the others
// whatever max_published; a request it cannot use changes nothing.
TEST(HierarchyNode, APendingTaskIsExtractedFirstWhereverItsRegionLies) {
  constexpr int kDomain = 119;
  ah::HierarchyNodeParams params;
  params.labels = {"Sp"};
  params.extraction.action_radius = 1.0;
  params.max_published = 600;
  params.tf.use_tf = false;
  afford::dds::NodeOptions options;
  options.participant = afford::test::loopback_participant(kDomain);
  ah::HierarchyNode node(params, options);
  std::thread worker([&] { node.run(); });
  Peer peer(kDomain);
  afford::dds::Writer<afford_msgs::msg::TaskRequestPubSubType> tasks(peer.participant, "/afford/task",
                                                                     "command");
  ASSERT_TRUE(eventually([&] { return peer.matched() && tasks.matched_readers() > 0; }))
      << "waited for the node's readers and writer";
  // A 6 m floor around the base at the origin, and a 0.5 m box top at (4, 0, 0.4): the box is
  // beyond the 1 m action radius.
  afford_msgs::msg::PrimitiveArray frame;
  frame.header().frame_id("world");
  auto add = [&](afford::domain::Primitive p, std::uint32_t id) {
    p.id = id;
    p.up = Vector3d::UnitZ();
    frame.primitives().emplace_back();
    afford::dds::to_msg(p, frame.primitives().back());
  };
  add(afford::test::rectangle(6.0, 6.0), 3);
  add(afford::test::rectangle(0.5, 0.5, Vector3d::UnitZ(), Vector3d::UnitX(), {4.0, 0.0, 0.4}), 5);
  // The newest message once one stamped `sec` came (after `before` task requests were counted).
  const auto frame_at = [&](std::int32_t sec) {
    std::optional<afford_msgs::msg::AffordanceArray> got;
    EXPECT_TRUE(eventually(
        [&] {
          frame.header().stamp().sec(sec);
          peer.primitives.write(frame);
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          std::lock_guard<std::mutex> lock(peer.got.mutex);
          if (peer.got.message && peer.got.message->header().stamp().sec() == sec) got = peer.got.message;
          return got.has_value();
        },
        std::chrono::seconds(60)))
        << "waited for the affordances of the frame stamped " << sec;
    return got.value_or(afford_msgs::msg::AffordanceArray{});
  };
  const auto count = [](const afford_msgs::msg::AffordanceArray& m, const std::string& label, bool on_box) {
    return std::count_if(m.affordances().begin(), m.affordances().end(), [&](const auto& a) {
      return a.label() == label && (m.poses().at(a.pose_indices().at(0)).position().x() > 3.5) == on_box;
    });
  };
  // No task: Sp only, nothing on the box.
  const auto before = frame_at(1);
  EXPECT_GT(before.affordances().size(), 0u);
  EXPECT_LE(before.affordances().size(), 600u);
  EXPECT_EQ(count(before, "Sp", true), 0);
  EXPECT_EQ(count(before, "G-Pr", false) + count(before, "G-Pr", true), 0);
  // A task G-Pr on the box: the box's edges are sampled at full resolution and its G-Pr come
  // first. The task and the frames come on different topics, so later frames are tried until one
  // was extracted with the task.
  afford_msgs::msg::TaskRequest task;
  task.header().frame_id("world");
  task.request_id("box");
  task.affordance_label("G-Pr");
  task.use_region(true);
  task.region_min().x(3.6), task.region_min().y(-0.4), task.region_min().z(0.2);
  task.region_max().x(4.4), task.region_max().y(0.4), task.region_max().z(0.6);
  tasks.write(task);
  ASSERT_TRUE(
      eventually([&] { return node.node().counter("tasks_received") == 1; }, std::chrono::seconds(60)))
      << "waited for the node to take the task";
  afford_msgs::msg::AffordanceArray focused;
  for (std::int32_t sec = 2; sec < 40 && count(focused, "G-Pr", true) == 0; ++sec) focused = frame_at(sec);
  const auto on_box = count(focused, "G-Pr", true);
  ASSERT_GT(on_box, 0) << "no G-Pr on the box within 38 frames of the task";
  EXPECT_EQ(count(focused, "G-Pr", false), 0) << "G-Pr outside the task's region";
  EXPECT_LE(focused.affordances().size(), 600u);
  EXPECT_GT(count(focused, "Sp", false), 0) << "the other labels share what the task's affordances leave";
  EXPECT_EQ(std::uint64_t(on_box), node.node().counter("task_affordances"));
  // Its box's G-Pr are sampled at full resolution (at far_step, 0, there would be none) and
  // kept spread over the box top's edges: each of its four edges has a kept sample within 4 cm.
  for (const auto& edge : std::vector<std::pair<int, double>>{{0, 3.75}, {0, 4.25}, {1, -0.25}, {1, 0.25}}) {
    const int axis = edge.first;  // named copies: a lambda cannot capture structured bindings in C++17
    const double at = edge.second;
    const bool near_edge =
        std::any_of(focused.affordances().begin(), focused.affordances().end(), [&](const auto& a) {
          if (a.label() != "G-Pr") return false;
          const auto& p = focused.poses().at(a.pose_indices().at(0)).position();
          return std::abs((axis == 0 ? p.x() : p.y()) - at) < 0.04;
        });
    EXPECT_TRUE(near_edge) << "no kept G-Pr sample by the box's edge at " << (axis == 0 ? "x" : "y") << " = "
                           << at;
  }
  EXPECT_GT(node.node().counter("task_frames"), 0u);
  // A request in another frame is refused and counted; the pending task stays.
  const auto bad = node.node().counter("bad_inputs");
  task.header().frame_id("camera_optical");
  task.request_id("elsewhere");
  tasks.write(task);
  EXPECT_TRUE(eventually([&] { return node.node().counter("bad_inputs") > bad; }, std::chrono::seconds(60)))
      << "waited for the request in the camera frame to be refused";
  EXPECT_EQ(node.node().counter("tasks_received"), 1u);
  EXPECT_GT(count(frame_at(50), "G-Pr", true), 0);
  node.stop();
  worker.join();
}
