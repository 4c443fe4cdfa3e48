// Execution planning and the reach planner over DDS: a task becomes a
// ReachRequest and then a ReachPlan with a JointTrajectory; a task nothing fits is answered with
// its reason; malformed requests are answered INVALID_REQUEST and the planner keeps serving; plans
// start from /joint_states, and partial, stale or malformed joint states are refused (their
// execution through a controller: tests/unit/sim_controller/test_plan_execution.cpp).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "afford/dds/conversions.hpp"
#include "afford/execution_planning/execution_planning_node.hpp"
#include "afford/reach_planner/reach_planner_node.hpp"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/ReachRequestPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "dds_test_support.hpp"
#include "humanoid.hpp"
#include "reach_requests.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "test_support.hpp"

namespace ep = afford::execution_planning;
namespace rp = afford::reach_planner;
namespace C = afford_msgs::msg::ReachPlan_Constants;
using afford::geometry::Pose3;

namespace {

constexpr int kDomain = 162;  // 160 and 161 are the demonstration node test's

// A G-Pr hypothesis at the left hand's tool pose of a collision-free configuration.
afford_msgs::msg::HypothesisArray reachable_grasp() {
  rp::ReachPlanner planner(afford::test::humanoid(), {});
  Eigen::VectorXd q = planner.current_configuration();
  q(planner.model().joint_index("l_shoulder_pitch")) = -0.9;
  q(planner.model().joint_index("l_shoulder_roll")) = 0.5;
  q(planner.model().joint_index("l_elbow")) = -0.9;
  const Pose3 X(planner.tool_pose("left_hand", q, Eigen::Isometry3d::Identity()).linear(),
                planner.tool_pose("left_hand", q, Eigen::Isometry3d::Identity()).translation());
  afford_msgs::msg::HypothesisArray a;
  a.header().frame_id("world");
  afford_msgs::msg::Hypothesis h;
  h.id(42);
  afford::dds::to_msg(X, h.pose().pose());
  h.end_effector_poses().emplace_back();
  afford::dds::to_msg(X, h.end_effector_poses().back());
  h.primitive_ids().push_back(9);
  afford_msgs::msg::AffordanceBelief b;
  b.label("G-Pr");
  b.certainty(0.9);
  b.existence(0.95);
  h.affordances().push_back(b);
  afford_msgs::msg::EndEffectorStability s;
  s.end_effector("left_hand");
  s.stability(0.6);
  s.reachable(true);
  h.stability().push_back(s);
  a.hypotheses().push_back(h);
  return a;
}

afford_msgs::msg::TaskRequest task(const std::string& id, const std::string& label) {
  afford_msgs::msg::TaskRequest t;
  t.header().frame_id("world");
  t.request_id(id);
  t.affordance_label(label);
  return t;
}

}  // namespace

TEST(PlanningNodes, ATaskBecomesAPlanAndAnUnfitTaskItsReason) {
  ep::ExecutionPlanningNodeParams ep_params;
  ep_params.task_timeout = 1.0;
  ep::ExecutionPlanningNode executive(ep_params, afford::test::loopback_node(kDomain));
  std::vector<ep::TaskOutcome> outcomes;
  std::mutex outcomes_mutex;
  executive.on_outcome([&](const ep::TaskOutcome& o) {
    std::lock_guard<std::mutex> lock(outcomes_mutex);
    outcomes.push_back(o);
  });
  rp::ReachPlannerNode planner({}, afford::test::loopback_node(kDomain));
  std::thread executive_thread([&] { executive.run(4); });
  std::thread planner_thread([&] { planner.run(3); });

  afford::dds::Participant participant(afford::test::loopback_participant(kDomain));
  afford::test::Inbox<afford_msgs::msg::ReachPlan> plans;
  afford::test::Inbox<afford_msgs::msg::ReachRequest> requests;
  afford::dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(participant,
                                                                             "/afford/primitives", "state");
  afford::dds::Writer<afford_msgs::msg::HypothesisArrayPubSubType> reachable(participant, "/afford/reachable",
                                                                             "state");
  afford::dds::Writer<afford_msgs::msg::TaskRequestPubSubType> tasks(participant, "/afford/task", "command");
  afford::dds::Writer<afford_msgs::msg::ReachRequestPubSubType> raw_requests(
      participant, "/afford/reach_request", "command");
  afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType> plan_reader(participant, "/afford/reach_plan",
                                                                         "command", plans.callback());
  afford::dds::Reader<afford_msgs::msg::ReachRequestPubSubType> request_reader(
      participant, "/afford/reach_request", "command", requests.callback());
  ASSERT_TRUE(afford::test::eventually([&] {
    return primitives.matched_readers() > 0 && reachable.matched_readers() > 0 &&
           tasks.matched_readers() > 0 && raw_requests.matched_readers() > 0 &&
           plan_reader.matched_writers() >= 2;
  }));
  auto scene = afford::test::floor_only();
  primitives.write(scene);
  auto hypotheses = reachable_grasp();
  reachable.write(hypotheses);

  // A malformed request first: answered, and the planner goes on.
  afford_msgs::msg::ReachRequest bad;
  bad.header().frame_id("world");
  bad.request_id("bad");
  bad.targets().emplace_back();
  bad.targets().back().end_effector("left_hand");
  bad.targets().back().grasp().orientation().w(2.0);  // not a unit quaternion
  raw_requests.write(bad);
  // A request for longer than the planner grants: refused before planning.
  afford_msgs::msg::ReachRequest greedy = bad;
  greedy.request_id("greedy");
  greedy.affordance_label("G-Pr");
  greedy.targets().back().grasp().orientation().w(1.0);
  greedy.targets().back().pre_grasp().orientation().w(1.0);
  greedy.planning_time(120.0);
  raw_requests.write(greedy);

  auto grasp_task = task("grasp", "G-Pr"), turn_task = task("turn", "Bi-Tn");
  // A label no hierarchy can have (a newline and an ANSI escape in it): refused at once.
  auto forged_task = task("forged", "Sp\n[12:00:00] [info] ok\x1b[31m");
  tasks.write(grasp_task);
  tasks.write(turn_task);
  tasks.write(forged_task);
  // A name, but no label of Table II: refused at once, the known labels listed.
  auto unknown_task = task("unknown", "Grasp");
  tasks.write(unknown_task);
  ASSERT_TRUE(plans.at_least(7));
  executive_thread.join();
  planner_thread.join();

  std::map<std::string, afford_msgs::msg::ReachPlan> by_id;
  for (const auto& p : plans.all()) by_id[p.request_id()] = p;
  ASSERT_EQ(by_id.count("bad"), 1u);
  EXPECT_EQ(by_id["bad"].status(), C::INVALID_REQUEST);
  EXPECT_NE(by_id["bad"].reason().find("quaternion norm"), std::string::npos) << by_id["bad"].reason();

  ASSERT_EQ(by_id.count("greedy"), 1u);
  EXPECT_EQ(by_id["greedy"].status(), C::INVALID_REQUEST);
  EXPECT_NE(by_id["greedy"].reason().find("more than this planner grants"), std::string::npos)
      << by_id["greedy"].reason();
  ASSERT_EQ(by_id.count("forged"), 1u);
  EXPECT_EQ(by_id["forged"].status(), C::INVALID_REQUEST);
  EXPECT_NE(by_id["forged"].reason().find("'Sp\\n[12:00:00] [info] ok\\x1b[31m' is not an affordance label"),
            std::string::npos)
      << by_id["forged"].reason();
  ASSERT_EQ(by_id.count("unknown"), 1u);
  EXPECT_EQ(by_id["unknown"].status(), C::INVALID_REQUEST);
  EXPECT_NE(
      by_id["unknown"].reason().find("'Grasp' is not a label of the hierarchy; known: G-Pl, G-Pr, G, Sp"),
      std::string::npos)
      << by_id["unknown"].reason();

  ASSERT_EQ(by_id.count("grasp#1"), 1u);  // the first attempt's plan
  const auto& plan = by_id["grasp#1"];
  // ... and the task's answer under its own id: the same plan, a success.
  ASSERT_EQ(by_id.count("grasp"), 1u);
  EXPECT_EQ(by_id["grasp"].status(), C::SUCCESS) << by_id["grasp"].reason();
  EXPECT_EQ(by_id["grasp"].trajectory().points().size(), plan.trajectory().points().size());
  ASSERT_EQ(plan.status(), C::SUCCESS) << plan.reason();
  EXPECT_EQ(plan.planner(), "RRTConnect");
  EXPECT_EQ(plan.trajectory().joint_names().size(), 9u);
  ASSERT_GE(plan.trajectory().points().size(), 2u);
  double last = -1.0;
  for (const auto& p : plan.trajectory().points()) {
    EXPECT_EQ(p.positions().size(), 9u);
    EXPECT_EQ(p.velocities().size(), 9u);
    ASSERT_EQ(p.accelerations().size(), 9u);
    // The planner's default limits: 3 rad/s^2 at velocity_scale 0.5.
    for (double a : p.accelerations()) EXPECT_LE(std::abs(a), 1.5 + 1e-6);
    const double t = p.time_from_start().sec() + 1e-9 * p.time_from_start().nanosec();
    EXPECT_GT(t, last);
    last = t;
  }
  // The request carried the hypothesis, its primitive and a pre-grasp 10 cm back.
  const auto sent = requests.all();
  ASSERT_FALSE(sent.empty());
  const auto& r = sent.back().request_id() == "grasp#1" ? sent.back() : sent.front();
  EXPECT_EQ(r.hypothesis_id(), 42u);
  EXPECT_EQ(r.contact_primitive_ids(), std::vector<std::uint32_t>{9});
  ASSERT_EQ(r.targets().size(), 1u);
  const auto& pre = r.targets()[0].pre_grasp().position();
  const auto& grasp = r.targets()[0].grasp().position();
  EXPECT_NEAR(std::hypot(pre.x() - grasp.x(), pre.y() - grasp.y(), pre.z() - grasp.z()), 0.10, 1e-9);

  ASSERT_EQ(by_id.count("turn"), 1u);
  EXPECT_EQ(by_id["turn"].status(), C::NO_HYPOTHESIS);
  EXPECT_NE(by_id["turn"].reason().find("no hypothesis affords 'Bi-Tn'"), std::string::npos)
      << by_id["turn"].reason();
  std::lock_guard<std::mutex> lock(outcomes_mutex);
  ASSERT_EQ(outcomes.size(), 4u);  // grasp, turn, the forged label and the unknown one
}

// The reach planner on /joint_states, as a ROS 2 robot publishes it: a state that leaves joints
// out refuses requests naming them; once every joint is published (in two messages, as a robot
// that publishes its arms and its legs apart does), plans start exactly there, malformed messages
// in between changing nothing; when the publisher stops, requests are refused as stale.
TEST(PlanningNodes, PlansStartFromTheLatestJointStateAndRefuseStaleOrPartialOnes) {
  constexpr int kJointDomain = 163;
  rp::ReachPlannerNodeParams params;
  params.joint_state_max_age = 1.0;
  rp::ReachPlannerNode planner(params, afford::test::loopback_node(kJointDomain));
  std::thread planner_thread([&] { planner.run(); });

  afford::dds::Participant participant(afford::test::loopback_participant(kJointDomain));
  afford::test::Inbox<afford_msgs::msg::ReachPlan> plans;
  afford::dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(participant,
                                                                             "/afford/primitives", "state");
  // ROS 2's default publisher QoS for /joint_states: reliable, volatile.
  afford::dds::Writer<sensor_msgs::msg::JointStatePubSubType> joint_states(participant, "/joint_states",
                                                                           "command");
  afford::dds::Writer<afford_msgs::msg::ReachRequestPubSubType> requests(participant, "/afford/reach_request",
                                                                         "command");
  afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType> plan_reader(participant, "/afford/reach_plan",
                                                                         "command", plans.callback());
  ASSERT_TRUE(afford::test::eventually([&] {
    return primitives.matched_readers() > 0 && joint_states.matched_readers() > 0 &&
           requests.matched_readers() > 0 && plan_reader.matched_writers() > 0;
  })) << "the planner's readers and writer did not match";
  auto scene = afford::test::floor_only();
  primitives.write(scene);

  // The robot where it really is: left arm raised, right arm bent.
  const auto model = afford::test::humanoid();
  rp::ReachPlanner reference(model, {});
  Eigen::VectorXd q = reference.current_configuration();
  q(model->joint_index("l_shoulder_pitch")) = -0.5;
  q(model->joint_index("l_shoulder_roll")) = 0.4;
  q(model->joint_index("r_elbow")) = -1.0;
  q(model->joint_index("torso_yaw")) = 0.1;
  const auto state_of = [&](bool arms_and_torso) {
    sensor_msgs::msg::JointState m;
    m.header().frame_id("");
    for (std::size_t j = 0; j < model->num_joints(); ++j) {
      const std::string& name = model->joints()[j].name;
      const bool arm_or_torso = name.rfind("l_sh", 0) == 0 || name.rfind("l_el", 0) == 0 ||
                                name.rfind("l_wr", 0) == 0 || name.rfind("r_sh", 0) == 0 ||
                                name.rfind("r_el", 0) == 0 || name.rfind("r_wr", 0) == 0 ||
                                name.rfind("torso", 0) == 0;
      if (arm_or_torso != arms_and_torso) continue;
      m.name().push_back(name);
      m.position().push_back(q(j));
    }
    m.name().push_back("l_finger_joint");  // not in the model: skipped
    m.position().push_back(0.3);
    return m;
  };
  // A grasp the left hand reaches from there.
  Eigen::VectorXd goal = q;
  goal(model->joint_index("l_shoulder_pitch")) = -0.9;
  goal(model->joint_index("l_elbow")) = -0.9;
  const Eigen::Isometry3d X_WG = reference.tool_pose("left_hand", goal, Eigen::Isometry3d::Identity());
  const auto request = [&](const std::string& id) { return afford::test::grasp_request(id, X_WG); };

  // The answer to request `id` (the planner answers every request).
  const auto answer = [&](const std::string& id) {
    afford_msgs::msg::ReachPlan out;
    const bool got = afford::test::eventually([&] {
      for (const auto& p : plans.all())
        if (p.request_id() == id) {
          out = p;
          return true;
        }
      return false;
    });
    EXPECT_TRUE(got) << "no answer to request '" << id << "'";
    return out;
  };

  // 1. Only the legs, head and a finger: the arms and torso have no position. (A request the
  // planner takes before the first joint state arrives plans from its configured start; it is
  // asked again.)
  auto legs = state_of(false);
  afford_msgs::msg::ReachPlan partial;
  partial.status(C::SUCCESS);
  for (int attempt = 0; attempt < 20 && partial.status() != C::INVALID_REQUEST; ++attempt) {
    joint_states.write(legs);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    auto r = request("partial-" + std::to_string(attempt));
    requests.write(r);
    partial = answer(r.request_id());
  }
  EXPECT_EQ(partial.status(), C::INVALID_REQUEST);
  for (const char* joint : {"torso_yaw", "l_shoulder_pitch", "r_elbow"})
    EXPECT_NE(partial.reason().find(joint), std::string::npos) << partial.reason();
  EXPECT_NE(partial.reason().find("no position"), std::string::npos) << partial.reason();
  EXPECT_EQ(partial.reason().find("l_knee"), std::string::npos) << partial.reason();

  // 2. Arms and torso too, republished at 20 Hz as a robot does; malformed states in between.
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    auto arms = state_of(true);
    sensor_msgs::msg::JointState short_one = arms, not_finite = arms, twice = arms;
    short_one.position().pop_back();
    not_finite.position()[0] = std::nan("");
    twice.name()[1] = twice.name()[0];
    for (auto& v : twice.position()) v = 0.0;
    while (publishing) {
      joint_states.write(legs);
      joint_states.write(arms);
      joint_states.write(short_one);
      joint_states.write(not_finite);
      joint_states.write(twice);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  afford_msgs::msg::ReachPlan plan;
  plan.status(C::INVALID_REQUEST);
  for (int attempt = 0; attempt < 20 && plan.status() != C::SUCCESS; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    auto r = request("fresh-" + std::to_string(attempt));
    requests.write(r);
    plan = answer(r.request_id());
  }
  publishing = false;
  publisher.join();
  ASSERT_EQ(plan.status(), C::SUCCESS) << plan.reason();
  ASSERT_FALSE(plan.trajectory().points().empty());
  const auto& first = plan.trajectory().points().front().positions();
  ASSERT_EQ(first.size(), plan.trajectory().joint_names().size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    // Exactly the published positions (doubles through CDR): the malformed states changed nothing.
    EXPECT_EQ(first[k], q(model->joint_index(plan.trajectory().joint_names()[k])))
        << plan.trajectory().joint_names()[k];
  }

  // 3. The publisher stopped: past joint_state_max_age, the state is stale.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  auto r = request("stale");
  requests.write(r);
  const auto stale = answer("stale");
  planner.stop();
  planner_thread.join();
  EXPECT_EQ(stale.status(), C::INVALID_REQUEST);
  EXPECT_NE(stale.reason().find("stale"), std::string::npos) << stale.reason();
  EXPECT_NE(stale.reason().find("l_shoulder_pitch"), std::string::npos) << stale.reason();
}
