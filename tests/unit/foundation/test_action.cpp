// ROS 2 services and actions over DDS (service.hpp, action.hpp): names and types on the wire,
// request-reply correlation between several clients, and an action's goal, result, feedback,
// status and cancellation between our client and our server. An independent implementation on
// plain Fast DDS checks the same wire from outside (tests/interop/raw_action_peer.cpp).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "afford/dds/action.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"
#include "dds_test_support.hpp"

namespace {

using afford::dds::ActionClient;
using afford::dds::ActionServer;
using afford::dds::FollowJointTrajectoryAction;
using afford::dds::GoalId;
using afford::dds::GoalStatus;
using afford::dds::Participant;
using afford::test::eventually;
using afford::test::loopback_participant;
using Clock = std::chrono::steady_clock;
using Goal = FollowJointTrajectoryAction::Goal;
using Result = FollowJointTrajectoryAction::Result;

// Discovery on a loaded machine can take seconds: every wait is for an event, with a deadline
// far beyond it.
Clock::time_point deadline() { return Clock::now() + std::chrono::seconds(30); }

Goal goal_of(const std::vector<std::string>& joints) {
  Goal g;
  g.trajectory().joint_names(joints);
  g.trajectory().points().resize(1);
  g.trajectory().points()[0].positions(std::vector<double>(joints.size(), 0.5));
  return g;
}

TEST(Service, TopicNamesAreRmwFastrtpss) {
  EXPECT_EQ(afford::dds::service_request_topic("/ctrl/follow_joint_trajectory/_action/send_goal"),
            "rq/ctrl/follow_joint_trajectory/_action/send_goalRequest");
  EXPECT_EQ(afford::dds::service_reply_topic("/ctrl/follow_joint_trajectory/_action/send_goal"),
            "rr/ctrl/follow_joint_trajectory/_action/send_goalReply");
  EXPECT_EQ(afford::dds::action_part("/ctrl/follow_joint_trajectory", "status"),
            "/ctrl/follow_joint_trajectory/_action/status");
  EXPECT_THROW(afford::dds::service_request_topic("ctrl/x"), afford::InvalidInput);
  EXPECT_THROW(afford::dds::action_part("/ctrl/x y", "status"), afford::InvalidInput);
}

TEST(Action, GoalIdsAreVersion4Uuids) {
  const GoalId a = afford::dds::random_goal_id(), b = afford::dds::random_goal_id();
  EXPECT_NE(a, b);
  EXPECT_EQ(a[6] >> 4, 4);
  EXPECT_EQ(a[8] >> 6, 2);
  const std::string s = afford::dds::to_string(a);
  ASSERT_EQ(s.size(), 36u);
  EXPECT_EQ(s[8], '-');
  EXPECT_EQ(s[14], '4');
}

// Two clients of one service: each gets the replies to its own requests only, paired by
// sequence number, even when the server answers them out of order.
TEST(Service, RepliesReachTheClientThatAskedInTheOrderGiven) {
  using Req = action_msgs::srv::CancelGoal_RequestPubSubType;
  using Rep = action_msgs::srv::CancelGoal_ResponsePubSubType;
  Participant server_side(loopback_participant(218)), client_side(loopback_participant(218));
  std::mutex mutex;
  std::vector<std::pair<afford::dds::RequestId, std::int8_t>> held;
  afford::dds::ServiceServer<Req, Rep> server(
      server_side, "/svc", [&](const afford::dds::RequestId& id, auto& r) {
        std::lock_guard<std::mutex> lock(mutex);
        held.emplace_back(id,
                          static_cast<std::int8_t>(r.goal_info().stamp().sec()));  // echoed as return_code
      });
  afford::dds::ServiceClient<Req, Rep> a(client_side, "/svc"), b(client_side, "/svc");
  ASSERT_TRUE(eventually([&] { return a.server_ready() && b.server_ready(); }))
      << "the clients never matched the server";
  action_msgs::srv::CancelGoal_Request r;
  r.goal_info().stamp().sec(1);
  const auto a1 = a.send(r);
  r.goal_info().stamp().sec(2);
  const auto b1 = b.send(r);
  r.goal_info().stamp().sec(3);
  const auto a2 = a.send(r);
  ASSERT_TRUE(a1 && b1 && a2);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return held.size() == 3;
  })) << "the server did not receive the three requests";
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = held.rbegin(); it != held.rend(); ++it) {  // answered last first
      action_msgs::srv::CancelGoal_Response response;
      response.return_code(it->second);
      EXPECT_TRUE(server.reply(it->first, response));
    }
  }
  const auto ra2 = a.wait(*a2, deadline());
  const auto ra1 = a.wait(*a1, deadline());
  const auto rb1 = b.wait(*b1, deadline());
  ASSERT_TRUE(ra1 && ra2 && rb1) << "a reply did not come";
  EXPECT_EQ(ra1->return_code(), 1);
  EXPECT_EQ(rb1->return_code(), 2);
  EXPECT_EQ(ra2->return_code(), 3);
  // b's reply did not go to a as well: a waits for it in vain.
  EXPECT_FALSE(a.wait(*b1, Clock::now() + std::chrono::milliseconds(300)));
}

struct ActionFixture : ::testing::Test {
  const int domain =
      afford::test::domain_of_this_test({{"AGoalIsAcceptedExecutedAndItsResultAndFeedbackCome", 219},
                                         {"RejectedGoalsAndUnknownIdsAreAnsweredAsRclActionDoes", 225},
                                         {"CancelMarksTheGoalCancelingAndTheServerEndsIt", 226}});
  Participant server_side{loopback_participant(domain)}, client_side{loopback_participant(domain)};
  std::atomic<int> accepted{0};
  std::mutex mutex;
  std::vector<GoalId> cancel_requests;
  ActionServer<FollowJointTrajectoryAction> server{server_side,
                                                   "/arm_controller/follow_joint_trajectory",
                                                   {[this](const GoalId&, const Goal& g) {
                                                      ++accepted;
                                                      return !g.trajectory().joint_names().empty() &&
                                                             g.trajectory().joint_names()[0] != "not_mine";
                                                    },
                                                    [this](const GoalId& id) {
                                                      std::lock_guard<std::mutex> lock(mutex);
                                                      cancel_requests.push_back(id);
                                                    }}};
  ActionClient<FollowJointTrajectoryAction> client{client_side, "/arm_controller/follow_joint_trajectory"};
  void SetUp() override {
    ASSERT_TRUE(eventually([&] { return client.server_ready(); }))
        << "the action client never matched the server's services";
  }
};

TEST_F(ActionFixture, AGoalIsAcceptedExecutedAndItsResultAndFeedbackCome) {
  std::atomic<int> feedback{0};
  const GoalId id = afford::dds::random_goal_id();
  client.on_feedback([&](const GoalId& from, const auto& f) {
    if (from == id && f.joint_names().size() == 2) ++feedback;
  });
  const auto answer = client.send_goal(id, goal_of({"elbow", "wrist"}), deadline());
  ASSERT_TRUE(answer) << "no answer to send_goal";
  EXPECT_TRUE(answer->accepted);
  EXPECT_GT(answer->stamp.sec(), 0);
  EXPECT_EQ(server.status(id), GoalStatus::Accepted);
  // The result is asked for before the goal ends, as rclcpp's clients do: it comes at the end.
  std::optional<ActionClient<FollowJointTrajectoryAction>::Outcome> outcome;
  std::thread waiter([&] { outcome = client.get_result(id, deadline()); });
  server.executing(id);
  ASSERT_TRUE(eventually([&] { return client.status(id) == GoalStatus::Executing; }))
      << "status EXECUTING never came";
  FollowJointTrajectoryAction::Feedback f;
  f.joint_names({"elbow", "wrist"});
  // Feedback is volatile: written until one arrives (the reader matched in SetUp's wait, so the
  // first normally does).
  ASSERT_TRUE(eventually([&] {
    server.feedback(id, f);
    return feedback > 0;
  })) << "no feedback arrived";
  Result r;
  r.error_code(control_msgs::action::FollowJointTrajectory_Result_Constants::SUCCESSFUL);
  r.error_string("done");
  server.succeed(id, r);
  waiter.join();
  ASSERT_TRUE(outcome) << "no result came";
  EXPECT_EQ(outcome->status, GoalStatus::Succeeded);
  EXPECT_EQ(outcome->result.error_string(), "done");
  EXPECT_TRUE(eventually([&] { return client.status(id) == GoalStatus::Succeeded; }));
  // Asked again after the end, the kept result answers at once.
  const auto again = client.get_result(id, deadline());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, GoalStatus::Succeeded);
  // A second goal with the same id is refused without asking the server's accept handler.
  const int asked = accepted;
  const auto duplicate = client.send_goal(id, goal_of({"elbow"}), deadline());
  ASSERT_TRUE(duplicate);
  EXPECT_FALSE(duplicate->accepted);
  EXPECT_EQ(accepted, asked);
}

TEST_F(ActionFixture, RejectedGoalsAndUnknownIdsAreAnsweredAsRclActionDoes) {
  const GoalId id = afford::dds::random_goal_id();
  const auto answer = client.send_goal(id, goal_of({"not_mine"}), deadline());
  ASSERT_TRUE(answer);
  EXPECT_FALSE(answer->accepted);
  const auto outcome = client.get_result(id, deadline());
  ASSERT_TRUE(outcome) << "get_result of a rejected goal was not answered";
  EXPECT_EQ(outcome->status, GoalStatus::Unknown);
  const auto cancel = client.cancel_goal(id, deadline());
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->return_code(), action_msgs::srv::CancelGoal_Response_Constants::ERROR_UNKNOWN_GOAL_ID);
}

TEST_F(ActionFixture, CancelMarksTheGoalCancelingAndTheServerEndsIt) {
  const GoalId id = afford::dds::random_goal_id();
  ASSERT_TRUE(
      client.send_goal(id, goal_of({"elbow"}), deadline()).value_or(decltype(client)::Answer{}).accepted);
  server.executing(id);
  const auto cancel = client.cancel_goal(id, deadline());
  ASSERT_TRUE(cancel) << "no answer to cancel_goal";
  EXPECT_EQ(cancel->return_code(), action_msgs::srv::CancelGoal_Response_Constants::ERROR_NONE);
  ASSERT_EQ(cancel->goals_canceling().size(), 1u);
  EXPECT_EQ(cancel->goals_canceling()[0].goal_id().uuid(), id);
  EXPECT_EQ(server.status(id), GoalStatus::Canceling);
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_EQ(cancel_requests.size(), 1u);
    EXPECT_EQ(cancel_requests[0], id);
  }
  server.executing(id);  // a late executing() does not undo the cancel
  EXPECT_EQ(server.status(id), GoalStatus::Canceling);
  Result r;
  r.error_string("canceled");
  server.canceled(id, r);
  const auto outcome = client.get_result(id, deadline());
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->status, GoalStatus::Canceled);
  // Canceling an ended goal is refused as terminated.
  const auto late = client.cancel_goal(id, deadline());
  ASSERT_TRUE(late);
  EXPECT_EQ(late->return_code(), action_msgs::srv::CancelGoal_Response_Constants::ERROR_GOAL_TERMINATED);
}

}  // namespace
