// afford_reach_planner: plans collision-free reaches to end-effector targets with OMPL.
#include "afford/dds/cli.hpp"
#include "afford/reach_planner/reach_planner_node.hpp"

namespace rp = afford::reach_planner;

int main(int argc, char** argv) {
  std::string planners;
  for (const auto& name : rp::ReachPlanner::planner_names())
    planners += (planners.empty() ? "" : ", ") + name;
  afford::cli::App app{
      "afford_reach_planner: answers every ReachRequest on /afford/reach_request with a ReachPlan on "
      "/afford/reach_plan: a collision-free joint trajectory (OMPL in joint space; goals by KDL inverse "
      "kinematics; "
      "FCL against /afford/primitives, /afford/occupancy and the robot itself) or the reason there is none.\n"
      "Planners: " +
      planners +
      ".\n"
      "Examples:\n"
      "  afford_reach_planner --base-pose 0.45 0 0 0 0 0 1\n"
      "  afford_reach_planner --planner PRM --planning-time 2\n"
      "  afford_reach_planner --planner RRTConnect --planner-parameter range=0.4\n"
      "  afford_reach_planner --joint-states /my_robot/joint_states --joint-state-max-age 0.5\n"
      "  afford_reach_planner --controller-action /joint_trajectory_controller/follow_joint_trajectory   "
      "(execute plans)"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  std::string config_file;
  afford::dds::add_config_option(app, config_file);
  rp::ReachPlannerNodeParams params;
  std::vector<double> base_pose;
  std::uint64_t count = 0;
  bool print_config = false, no_occupancy = false;
  app.add_option("--robot", params.robot, "robot URDF (default: robots/afford_humanoid.urdf)");
  app.add_option("--base-pose", base_pose,
                 "X_WB x y z qx qy qz qw until /afford/robot/base_pose is published")
      ->expected(7);
  app.add_option("--planner", params.planner.planner, "OMPL geometric planner (default RRTConnect)");
  app.add_option("--planner-parameter", params.planner.planner_parameters,
                 "name=value for the planner (repeatable)");
  app.add_option("--planning-time", params.planner.planning_time, "time budget per request [s] (default 1)");
  app.add_flag("--no-occupancy", no_occupancy, "ignore /afford/occupancy");
  app.add_option(
      "--joint-states", params.joint_states_topic,
      "sensor_msgs/JointState topic plans start from once it speaks (default /joint_states; \"\": none)");
  app.add_option("--joint-state-max-age", params.joint_state_max_age,
                 "refuse requests while a joint's latest position is older than this [s] (default 1)");
  app.add_option("--controller-action", params.controller_action,
                 "send each successful plan to this FollowJointTrajectory action (default none: plans are "
                 "not executed)");
  app.add_option("--execution-margin", params.execution_margin,
                 "cancel an execution not ended this long after the trajectory's duration [s] (default 5)");
  app.add_option("--count", count, "stop after answering this many requests (0: no limit)");
  app.add_flag("--print-config", print_config, "print the node's effective parameters as YAML and exit");
  return afford::dds::run_node<rp::ReachPlannerNode>(app, common, "reach_planner", argc, argv, params,
                                                     print_config, count, [&]() -> std::optional<int> {
                                                       if (!base_pose.empty()) params.base_pose = base_pose;
                                                       if (no_occupancy) params.use_occupancy = false;
                                                       return std::nullopt;
                                                     });
}
