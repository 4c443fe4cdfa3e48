// FollowJointTrajectory between afford and an independent implementation of ROS 2's action wire
// on plain Fast DDS (support/raw_action.hpp, written from rmw_fastrtps_cpp's mapping): the raw
// client drives afford's simulated controller, and afford's action client (the one the reach
// planner executes plans with) drives the raw server. Either side answering the other proves the
// topic names, type names, QoS and request-reply correlation are the wire's, not a private
// agreement.
#include <gtest/gtest.h>

#include <thread>

#include "afford/dds/action.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"
#include "afford/sim_controller/sim_controller_node.hpp"
#include "dds_test_support.hpp"
#include "raw_action.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"

namespace {

constexpr int kDomain = 223;
using Action = afford::dds::FollowJointTrajectoryAction;
using Clock = std::chrono::steady_clock;
const std::string kAction = "/arm_controller/follow_joint_trajectory";

Clock::time_point deadline() { return Clock::now() + std::chrono::seconds(60); }

Action::Goal elbow_goal(double from, double to) {
  Action::Goal g;
  g.trajectory().joint_names({"l_elbow"});
  g.trajectory().points().resize(2);
  g.trajectory().points()[0].positions({from});
  g.trajectory().points()[1].positions({to});
  g.trajectory().points()[1].time_from_start().nanosec(300000000);
  return g;
}

}  // namespace

TEST(ActionInterop, ARawFastDdsClientDrivesTheSimulatedController) {
  afford::sim_controller::SimControllerParams params;
  params.action = kAction;
  afford::sim_controller::SimControllerNode sim(params, afford::test::loopback_node(kDomain));
  std::thread runner([&] { sim.run(); });
  afford::test::raw::Peer peer(AFFORD_SOURCE_DIR "/qos/afford_qos.xml", "loopback", kDomain);
  afford::test::raw::Client client(peer, "/arm_controller/follow_joint_trajectory");
  ASSERT_TRUE(afford::test::eventually([&] { return client.ready(); }))
      << "the raw client never matched the controller";

  const auto ready = afford::robot::ready_positions();
  const double elbow = ready.positions[2];  // l_elbow in the ready configuration
  ASSERT_EQ(ready.joints[2], "l_elbow");
  afford::test::raw::Uuid id{};
  id[0] = 7;
  const auto answer = client.send_goal(id, elbow_goal(elbow, -1.0), deadline());
  ASSERT_TRUE(answer) << "no reply to the raw send_goal";
  EXPECT_TRUE(answer->accepted());
  const auto result = client.get_result(id, deadline());
  ASSERT_TRUE(result) << "no reply to the raw get_result";
  EXPECT_EQ(result->status(), 4);  // STATUS_SUCCEEDED
  EXPECT_EQ(result->result().error_code(), 0);
  const auto status = client.status(deadline());
  ASSERT_TRUE(status) << "nothing on the status topic";
  const auto& list = status->status_list();
  EXPECT_TRUE(std::any_of(list.begin(), list.end(), [&](const auto& s) {
    return s.goal_info().goal_id().uuid() == id && s.status() == 4;
  }));
  // A goal for a joint the controller does not own is rejected.
  afford::test::raw::Uuid other{};
  other[0] = 8;
  auto foreign = elbow_goal(elbow, -1.0);
  foreign.trajectory().joint_names({"not_a_joint"});
  const auto refused = client.send_goal(other, foreign, deadline());
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->accepted());
  sim.stop();
  runner.join();
}

TEST(ActionInterop, AffordsActionClientDrivesARawFastDdsServer) {
  afford::test::raw::Peer peer(AFFORD_SOURCE_DIR "/qos/afford_qos.xml", "loopback", kDomain + 1);
  afford::test::raw::Server server(peer, kAction, [](const Action::Goal& g) {
    return g.trajectory().joint_names().size() == 1 && g.trajectory().joint_names()[0] == "l_elbow";
  });
  afford::dds::Participant participant(afford::test::loopback_participant(kDomain + 1));
  afford::dds::ActionClient<Action> client(participant, kAction);
  ASSERT_TRUE(afford::test::eventually([&] { return client.server_ready(); }))
      << "afford's client never matched the raw server";
  const auto id = afford::dds::random_goal_id();
  const auto answer = client.send_goal(id, elbow_goal(-0.3, -1.0), deadline());
  ASSERT_TRUE(answer) << "no answer from the raw server";
  EXPECT_TRUE(answer->accepted);
  EXPECT_EQ(answer->stamp.sec(), 1);
  const auto outcome = client.get_result(id, deadline());
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->status, afford::dds::GoalStatus::Succeeded);
  EXPECT_EQ(outcome->result.error_string(), "raw");
  EXPECT_TRUE(afford::test::eventually([&] {
    return client.status(id) == afford::dds::GoalStatus::Succeeded;
  })) << "the raw server's status topic did not reach afford's client";
  auto foreign = elbow_goal(-0.3, -1.0);
  foreign.trajectory().joint_names({"r_elbow"});
  const auto refused = client.send_goal(afford::dds::random_goal_id(), foreign, deadline());
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->accepted);
  const auto cancel = client.cancel_goal(id, deadline());
  ASSERT_TRUE(cancel) << "no answer to cancel_goal";
  EXPECT_EQ(cancel->return_code(), action_msgs::srv::CancelGoal_Response_Constants::ERROR_GOAL_TERMINATED);
  EXPECT_EQ(server.goals(), 1);
}
