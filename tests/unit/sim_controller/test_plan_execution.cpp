// Plans executed through a robot's FollowJointTrajectory controller (here the simulated one, and
// a plain Fast DDS one that never ends a goal): the plan comes again with its execution's outcome,
// the next plan starts where the last one left the robot, and rejections, a missing controller and
// a stuck one are reported on the plan with their reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

#include "afford/dds/conversions.hpp"
#include "afford/reach_planner/reach_planner_node.hpp"
#include "afford/sim_controller/sim_controller_node.hpp"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/ReachRequestPubSubTypes.h"
#include "dds_test_support.hpp"
#include "humanoid.hpp"
#include "raw_action.hpp"
#include "reach_requests.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"

namespace rp = afford::reach_planner;
namespace C = afford_msgs::msg::ReachPlan_Constants;
using afford::geometry::Pose3;

// The loop closed through the robot's controller: a successful plan goes to the controller's
// FollowJointTrajectory action (here the simulated one), the plan comes again with its
// execution's outcome, the robot's joint state is then the trajectory's last point, and the next
// plan starts from there. A controller that rejects the goal, and one that is not there, are
// reported on the plan with their reason.
TEST(PlanExecution, PlansAreExecutedAndTheNextStartsWhereTheLastEnded) {
  constexpr int kLoopDomain = 221;
  const auto model = afford::test::humanoid();
  afford::sim_controller::SimControllerParams sim_params;
  sim_params.action = "/arm_controller/follow_joint_trajectory";
  afford::sim_controller::SimControllerNode sim(sim_params, afford::test::loopback_node(kLoopDomain));
  rp::ReachPlannerNodeParams params;
  params.controller_action = sim_params.action;
  rp::ReachPlannerNode planner(params, afford::test::loopback_node(kLoopDomain));
  std::thread threads[] = {std::thread([&] { sim.run(); }), std::thread([&] { planner.run(); })};

  afford::dds::Participant participant(afford::test::loopback_participant(kLoopDomain));
  afford::test::Inbox<afford_msgs::msg::ReachPlan> plans;
  afford::test::Inbox<sensor_msgs::msg::JointState> states;
  afford::dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(participant,
                                                                             "/afford/primitives", "state");
  afford::dds::Writer<afford_msgs::msg::ReachRequestPubSubType> requests(participant, "/afford/reach_request",
                                                                         "command");
  afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType> plan_reader(participant, "/afford/reach_plan",
                                                                         "command", plans.callback());
  afford::dds::Reader<sensor_msgs::msg::JointStatePubSubType> state_reader(
      participant, "/joint_states", "sensor_stream", states.callback());
  ASSERT_TRUE(afford::test::eventually([&] {
    return primitives.matched_readers() >= 1 && requests.matched_readers() >= 1 &&
           plan_reader.matched_writers() >= 1 && states.at_least(1);
  })) << "the planner and the controller did not match the test's endpoints";
  auto scene = afford::test::floor_only();
  primitives.write(scene);

  rp::ReachPlanner reference(model, {});
  const auto target = [&](double shoulder_pitch, double elbow) {
    Eigen::VectorXd q = reference.current_configuration();
    q(model->joint_index("l_shoulder_pitch")) = shoulder_pitch;
    q(model->joint_index("l_shoulder_roll")) = 0.4;
    q(model->joint_index("l_elbow")) = elbow;
    return reference.tool_pose("left_hand", q, Eigen::Isometry3d::Identity());
  };
  const auto request = afford::test::grasp_request;
  // The plan of request `id` once its execution has ended (any EXECUTION_* but SENT). Planning
  // and execution take seconds; the wait is for the event, with a deadline far beyond it.
  const auto executed = [&](const std::string& id) {
    afford_msgs::msg::ReachPlan out;
    const bool got = afford::test::eventually(
        [&] {
          for (const auto& p : plans.all())
            if (p.request_id() == id && (p.status() != C::SUCCESS || p.execution() != C::EXECUTION_SENT)) {
              out = p;
              return true;
            }
          return false;
        },
        std::chrono::seconds(120));
    EXPECT_TRUE(got) << "no executed plan for request '" << id << "'";
    return out;
  };
  const auto position = [&](const std::string& joint) {
    const auto m = states.last();
    for (std::size_t k = 0; k < m.name().size(); ++k)
      if (m.name()[k] == joint) return m.position()[k];
    ADD_FAILURE() << "no position of " << joint;
    return 0.0;
  };

  auto first = request("loop-1", target(-0.9, -0.9));
  requests.write(first);
  const auto a = executed("loop-1");
  ASSERT_EQ(a.status(), C::SUCCESS) << a.reason();
  ASSERT_EQ(a.execution(), C::EXECUTION_SUCCEEDED) << a.execution_reason();
  EXPECT_GT(a.execution_time(), 0.0);
  // The plan went out first with execution SENT.
  const auto all = plans.all();
  EXPECT_TRUE(std::any_of(all.begin(), all.end(), [](const auto& p) {
    return p.request_id() == "loop-1" && p.execution() == C::EXECUTION_SENT;
  }));
  // The robot is where the trajectory ended, exactly (a perfect plant).
  ASSERT_FALSE(a.trajectory().points().empty());
  const auto& end = a.trajectory().points().back().positions();
  const auto& names = a.trajectory().joint_names();
  ASSERT_TRUE(afford::test::eventually([&] {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (std::abs(position(names[k]) - end[k]) > 1e-9) return false;
    return true;
  })) << "the joint state is not the trajectory's last point";

  // The next plan starts from there (its first point is the joint state the planner read).
  auto second = request("loop-2", target(-0.5, -1.2));
  requests.write(second);
  const auto b = executed("loop-2");
  ASSERT_EQ(b.status(), C::SUCCESS) << b.reason();
  EXPECT_EQ(b.execution(), C::EXECUTION_SUCCEEDED) << b.execution_reason();
  ASSERT_FALSE(b.trajectory().points().empty());
  for (std::size_t k = 0; k < b.trajectory().joint_names().size(); ++k) {
    const auto& joint = b.trajectory().joint_names()[k];
    const auto it = std::find(names.begin(), names.end(), joint);
    const double expected = it != names.end() ? end[static_cast<std::size_t>(it - names.begin())]
                                              : reference.current_configuration()(model->joint_index(joint));
    EXPECT_NEAR(b.trajectory().points()[0].positions()[k], expected, 1e-9) << joint;
  }

  sim.stop();
  planner.stop();
  for (auto& t : threads) t.join();
}

// A controller that rejects the goal (it owns the right arm only), one that is not there, and one
// that never ends the goal: each plan says so, with the reason, and the planner goes on serving.
TEST(PlanExecution, RejectedUnservedOrStuckExecutionsAreReportedOnThePlan) {
  constexpr int kRejectDomain = 222;
  const auto model = afford::test::humanoid();
  // The whole robot's state, from a controller nobody sends goals to.
  afford::sim_controller::SimControllerParams state_params;
  state_params.action = "/state_only/follow_joint_trajectory";
  afford::sim_controller::SimControllerNode state(state_params, afford::test::loopback_node(kRejectDomain));
  afford::sim_controller::SimControllerParams right_params;
  right_params.action = "/right_arm_controller/follow_joint_trajectory";
  right_params.joint_states_topic = "/right_arm/joint_states";
  for (const auto& j : model->joints())
    if (j.name.rfind("r_", 0) == 0) right_params.joints.push_back(j.name);
  afford::sim_controller::SimControllerNode right_arm(right_params,
                                                      afford::test::loopback_node(kRejectDomain));
  std::thread state_thread([&] { state.run(); }), right_thread([&] { right_arm.run(); });

  afford::dds::Participant participant(afford::test::loopback_participant(kRejectDomain));
  afford::test::Inbox<afford_msgs::msg::ReachPlan> plans;
  afford::dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(participant,
                                                                             "/afford/primitives", "state");
  afford::dds::Writer<afford_msgs::msg::ReachRequestPubSubType> requests(participant, "/afford/reach_request",
                                                                         "command");
  afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType> plan_reader(participant, "/afford/reach_plan",
                                                                         "command", plans.callback());
  rp::ReachPlanner reference(model, {});
  Eigen::VectorXd q = reference.current_configuration();
  q(model->joint_index("l_shoulder_pitch")) = -0.9;
  q(model->joint_index("l_shoulder_roll")) = 0.4;
  q(model->joint_index("l_elbow")) = -0.9;
  const Eigen::Isometry3d X_WG = reference.tool_pose("left_hand", q, Eigen::Isometry3d::Identity());
  afford_msgs::msg::ReachRequest r = afford::test::grasp_request("", X_WG);

  // One planner at a time (each answers every request), sent to `action`. It waits up to `wait`
  // for the controller's server, returning as soon as it is matched: a generous 60 s where there
  // is one (discovery on a loaded machine), 2 s where there is none (nothing can come).
  const auto executed_on = [&](const std::string& action, const std::string& id, double margin = 5.0,
                               double wait = 60.0) {
    rp::ReachPlannerNodeParams params;
    params.controller_action = action;
    params.controller_wait = wait;
    params.execution_margin = margin;
    rp::ReachPlannerNode planner(params, afford::test::loopback_node(kRejectDomain));
    std::thread t([&] { planner.run(); });
    EXPECT_TRUE(afford::test::eventually([&] {
      return primitives.matched_readers() >= 1 && requests.matched_readers() >= 1 &&
             plan_reader.matched_writers() >= 1;
    })) << "the planner did not match the test's endpoints";
    auto scene = afford::test::floor_only();
    primitives.write(scene);
    r.request_id(id);
    requests.write(r);
    afford_msgs::msg::ReachPlan out;
    EXPECT_TRUE(afford::test::eventually(
        [&] {
          for (const auto& p : plans.all())
            if (p.request_id() == id && p.status() == C::SUCCESS && p.execution() != C::EXECUTION_SENT) {
              out = p;
              return true;
            }
          return false;
        },
        std::chrono::seconds(120)))
        << "no executed plan for request '" << id << "'";
    EXPECT_GE(planner.node().counter("executions_failed"), 1u);
    planner.stop();
    t.join();
    return out;
  };
  const auto rejected = executed_on(right_params.action, "to-the-right-arm");
  EXPECT_EQ(rejected.execution(), C::EXECUTION_REJECTED) << rejected.execution_reason();
  EXPECT_NE(rejected.execution_reason().find("rejected"), std::string::npos) << rejected.execution_reason();
  EXPECT_GE(right_arm.node().counter("goals_rejected"), 1u);
  const auto unserved = executed_on("/nobody/follow_joint_trajectory", "to-nobody", 5.0, 2.0);
  EXPECT_EQ(unserved.execution(), C::EXECUTION_NO_CONTROLLER) << unserved.execution_reason();
  EXPECT_NE(unserved.execution_reason().find("/nobody/follow_joint_trajectory"), std::string::npos);
  // A controller (plain Fast DDS) that accepts the goal and never ends it: after the trajectory's
  // duration and the margin the planner cancels it and says so.
  afford::test::raw::Peer peer(AFFORD_SOURCE_DIR "/qos/afford_qos.xml", "loopback", kRejectDomain);
  afford::test::raw::Server stuck(
      peer, "/stuck_controller/follow_joint_trajectory", [](const auto&) { return true; },
      /*end_goals=*/false);
  const auto timed_out =
      executed_on("/stuck_controller/follow_joint_trajectory", "to-a-stuck-controller", 0.5);
  EXPECT_EQ(timed_out.execution(), C::EXECUTION_TIMED_OUT) << timed_out.execution_reason();
  EXPECT_NE(timed_out.execution_reason().find("goal canceled"), std::string::npos)
      << timed_out.execution_reason();
  EXPECT_EQ(stuck.cancels(), 1);
  state.stop();
  right_arm.stop();
  state_thread.join();
  right_thread.join();
}
