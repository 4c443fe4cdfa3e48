// The simulated controller: goals checked as a joint_trajectory_controller checks them, the
// trajectory sampled in time (cubic Hermite through positions and velocities, linear without),
// and over DDS: goals followed to their end, rejected, canceled midway and preempted, with the
// joint state on /joint_states and the results of control_msgs.
#include <gtest/gtest.h>

#include <thread>

#include "afford/dds/action.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"
#include "afford/sim_controller/sim_controller_node.hpp"
#include "afford/sim_controller/trajectory_follower.hpp"
#include "dds_test_support.hpp"
#include "humanoid.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"

namespace sc = afford::sim_controller;
using afford::dds::GoalStatus;
using Action = afford::dds::FollowJointTrajectoryAction;
using Clock = std::chrono::steady_clock;

namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index k = 0;
  for (double x : v) out(k++) = x;
  return out;
}

sc::ControllerState two_joints() {
  sc::ControllerState s;
  s.joints = {"a", "b"};
  s.positions = vec({0.0, 1.0});
  s.lower = vec({-2.0, -2.0});
  s.upper = vec({2.0, 2.0});
  return s;
}

sc::JointTrajectoryGoal ramp() {
  sc::JointTrajectoryGoal g;
  g.joints = {"a", "b"};
  g.times = {0.0, 1.0, 2.0};
  g.positions = {vec({0.0, 1.0}), vec({0.5, 0.5}), vec({1.0, 0.0})};
  return g;
}

}  // namespace

TEST(TrajectoryFollower, GoalsAreCheckedAsAControllerChecksThem) {
  const auto s = two_joints();
  EXPECT_EQ(sc::check_goal(ramp(), s, 0.05), "");
  auto g = ramp();
  g.joints = {"a", "c"};
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("does not own: c"), std::string::npos)
      << sc::check_goal(g, s, 0.05);
  g = ramp();
  g.positions[0] = vec({0.2, 1.0});  // 0.2 from where joint a stands
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("joint 'a'"), std::string::npos) << sc::check_goal(g, s, 0.05);
  EXPECT_EQ(sc::check_goal(g, s, 0.25), "");
  g = ramp();
  g.times[2] = 1.0;
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("point 2"), std::string::npos);
  g = ramp();
  g.positions[1] = vec({3.0, 0.5});
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("outside its limits"), std::string::npos);
  g = ramp();
  g.positions[1] = vec({0.5});
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("1 positions for 2 joints"), std::string::npos);
  g = ramp();
  g.positions[2](1) = std::nan("");
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("not finite"), std::string::npos);
  g = ramp();
  g.joints = {"a", "a"};
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("named twice"), std::string::npos);
  g = ramp();
  g.velocities = {vec({0, 0})};
  EXPECT_NE(sc::check_goal(g, s, 0.05).find("velocities"), std::string::npos);
}

TEST(TrajectoryFollower, SamplesInterpolateThePointsAndHoldTheLast) {
  Eigen::VectorXd q, qd;
  auto g = ramp();
  const Eigen::VectorXd start = vec({0.0, 1.0});
  sc::sample(g, start, 0.5, q, qd);
  EXPECT_NEAR(q(0), 0.25, 1e-12);
  EXPECT_NEAR(q(1), 0.75, 1e-12);
  EXPECT_NEAR(qd(0), 0.5, 1e-12);
  sc::sample(g, start, 5.0, q, qd);
  EXPECT_NEAR(q(0), 1.0, 1e-12);
  EXPECT_NEAR(qd(0), 0.0, 1e-12);
  // With velocities: a cubic that meets every point with its velocity.
  g.velocities = {vec({0.0, 0.0}), vec({0.8, -0.8}), vec({0.0, 0.0})};
  for (std::size_t p = 0; p < g.times.size(); ++p) {
    sc::sample(g, start, g.times[p], q, qd);
    EXPECT_NEAR((q - g.positions[p]).norm(), 0.0, 1e-12) << "point " << p;
    EXPECT_NEAR((qd - g.velocities[p]).norm(), 0.0, 1e-12) << "point " << p;
  }
  // The cubic's velocity is its position's derivative (central difference, O(h^2)).
  Eigen::VectorXd a, b, unused;
  sc::sample(g, start, 0.7 - 1e-5, a, unused);
  sc::sample(g, start, 0.7 + 1e-5, b, unused);
  sc::sample(g, start, 0.7, q, qd);
  EXPECT_NEAR(((b - a) / 2e-5 - qd).norm(), 0.0, 1e-6);
  // A first point later than 0: reached from the start state.
  auto late = ramp();
  for (auto& t : late.times) t += 1.0;
  late.positions[0] = vec({0.02, 1.0});
  sc::sample(late, start, 0.5, q, qd);
  EXPECT_NEAR(q(0), 0.01, 1e-12);
}

namespace {

struct SimFixture : ::testing::Test {
  const int domain =
      afford::test::domain_of_this_test({{"StartsAtTheReadyConfigurationAndFollowsAGoalToItsEnd", 220},
                                         {"RejectsGoalsForOtherJointsOrFromElsewhere", 227},
                                         {"ACancelStopsTheArmWhereItIsAndANewerGoalPreempts", 228}});
  sc::SimControllerParams params = [] {
    sc::SimControllerParams p;
    p.action = "/arm_controller/follow_joint_trajectory";
    return p;
  }();
  sc::SimControllerNode sim{params, afford::test::loopback_node(domain)};
  std::thread runner{[this] { sim.run(); }};
  afford::dds::Participant participant{afford::test::loopback_participant(domain)};
  afford::test::Inbox<sensor_msgs::msg::JointState> states;
  afford::dds::Reader<sensor_msgs::msg::JointStatePubSubType> state_reader{
      participant, "/joint_states", "sensor_stream", states.callback()};
  afford::dds::ActionClient<Action> client{participant, "/arm_controller/follow_joint_trajectory"};
  std::shared_ptr<const afford::robot::RobotModel> model = afford::test::humanoid();

  void SetUp() override {
    ASSERT_TRUE(afford::test::eventually([&] { return client.server_ready(); }))
        << "the controller's action never matched";
    ASSERT_TRUE(states.at_least(1)) << "no joint state from the controller";
  }
  void TearDown() override {
    sim.stop();
    runner.join();
  }
  // The latest position of `joint`.
  double position(const std::string& joint) {
    const auto m = states.last();
    for (std::size_t k = 0; k < m.name().size(); ++k)
      if (m.name()[k] == joint) return m.position()[k];
    ADD_FAILURE() << "no position of " << joint;
    return 0.0;
  }
  // A goal moving the left elbow from where it stands to `to` in `seconds`.
  Action::Goal elbow_to(double to, double seconds, double from_offset = 0.0) {
    Action::Goal g;
    g.trajectory().joint_names({"l_elbow"});
    g.trajectory().points().resize(2);
    g.trajectory().points()[0].positions({position("l_elbow") + from_offset});
    g.trajectory().points()[1].positions({to});
    g.trajectory().points()[1].time_from_start().sec(static_cast<std::int32_t>(seconds));
    g.trajectory().points()[1].time_from_start().nanosec(
        static_cast<std::uint32_t>((seconds - std::floor(seconds)) * 1e9));
    return g;
  }
  Clock::time_point deadline() { return Clock::now() + std::chrono::seconds(60); }
};

}  // namespace

TEST_F(SimFixture, StartsAtTheReadyConfigurationAndFollowsAGoalToItsEnd) {
  // Every movable joint of the URDF, at the ready configuration.
  EXPECT_EQ(states.last().name().size(), model->num_joints());
  const auto ready = afford::robot::ready_positions();
  for (std::size_t k = 0; k < ready.joints.size(); ++k)
    EXPECT_NEAR(position(ready.joints[k]), ready.positions[k], 1e-12);
  std::atomic<int> feedback{0};
  const auto id = afford::dds::random_goal_id();
  client.on_feedback([&](const afford::dds::GoalId& from, const Action::Feedback& f) {
    if (from == id && f.joint_names().size() == 1) ++feedback;
  });
  const auto answer = client.send_goal(id, elbow_to(-1.0, 0.4), deadline());
  ASSERT_TRUE(answer && answer->accepted) << "the goal was not accepted";
  const auto outcome = client.get_result(id, deadline());
  ASSERT_TRUE(outcome) << "no result";
  EXPECT_EQ(outcome->status, GoalStatus::Succeeded);
  EXPECT_EQ(outcome->result.error_code(), 0);
  // A perfect plant: at the end the state is the last point exactly.
  ASSERT_TRUE(afford::test::eventually([&] { return std::abs(position("l_elbow") + 1.0) < 1e-12; }))
      << "the elbow ended at " << position("l_elbow");
  EXPECT_GT(feedback, 0);
  EXPECT_NEAR(position("r_elbow"), -0.3, 1e-12);  // joints the goal does not name stay
}

TEST_F(SimFixture, RejectsGoalsForOtherJointsOrFromElsewhere) {
  Action::Goal foreign = elbow_to(-1.0, 0.4);
  foreign.trajectory().joint_names({"gripper_finger"});
  auto answer = client.send_goal(afford::dds::random_goal_id(), foreign, deadline());
  ASSERT_TRUE(answer);
  EXPECT_FALSE(answer->accepted);
  answer = client.send_goal(afford::dds::random_goal_id(), elbow_to(-1.0, 0.4, 0.3), deadline());
  ASSERT_TRUE(answer);
  EXPECT_FALSE(answer->accepted) << "a first point 0.3 rad from the state was accepted";
  EXPECT_GE(sim.node().counter("goals_rejected"), 2u);
}

TEST_F(SimFixture, ACancelStopsTheArmWhereItIsAndANewerGoalPreempts) {
  const double from = position("l_elbow");
  const auto id = afford::dds::random_goal_id();
  ASSERT_TRUE(
      client.send_goal(id, elbow_to(-1.3, 4.0), deadline()).value_or(decltype(client)::Answer{}).accepted);
  ASSERT_TRUE(afford::test::eventually([&] { return position("l_elbow") < from - 0.02; }))
      << "the elbow did not move";
  const auto cancel = client.cancel_goal(id, deadline());
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->return_code(), action_msgs::srv::CancelGoal_Response_Constants::ERROR_NONE);
  const auto outcome = client.get_result(id, deadline());
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->status, GoalStatus::Canceled);
  // Stopped part way: the state holds still between the start and the goal.
  const double stopped = position("l_elbow");
  EXPECT_LT(stopped, from - 0.02);
  EXPECT_GT(stopped, -1.3 + 0.02);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_DOUBLE_EQ(position("l_elbow"), stopped);

  const auto first = afford::dds::random_goal_id(), second = afford::dds::random_goal_id();
  ASSERT_TRUE(
      client.send_goal(first, elbow_to(-1.3, 4.0), deadline()).value_or(decltype(client)::Answer{}).accepted);
  ASSERT_TRUE(afford::test::eventually([&] { return client.status(first) == GoalStatus::Executing; }));
  ASSERT_TRUE(client.send_goal(second, elbow_to(-0.5, 0.3), deadline())
                  .value_or(decltype(client)::Answer{})
                  .accepted);
  const auto preempted = client.get_result(first, deadline());
  ASSERT_TRUE(preempted);
  EXPECT_EQ(preempted->status, GoalStatus::Canceled);
  EXPECT_NE(preempted->result.error_string().find("preempted"), std::string::npos)
      << preempted->result.error_string();
  const auto done = client.get_result(second, deadline());
  ASSERT_TRUE(done);
  EXPECT_EQ(done->status, GoalStatus::Succeeded);
}
