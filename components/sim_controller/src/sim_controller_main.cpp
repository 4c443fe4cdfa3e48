// afford_sim_controller: a simulated joint_trajectory_controller.
#include "afford/dds/cli.hpp"
#include "afford/sim_controller/sim_controller_node.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_sim_controller: a FollowJointTrajectory action server as ros2_control's "
      "joint_trajectory_controller "
      "serves it, over a perfect simulated robot: it follows each accepted trajectory in time, publishes "
      "/joint_states, honours cancel requests and a newer goal (which preempts), and rejects goals for "
      "joints it does "
      "not own or whose first point is far from where the robot stands. With the reach planner's "
      "controller_action "
      "set to its action, plans are executed and the next plan starts where the last one ended.\n"
      "Examples:\n"
      "  afford_sim_controller\n"
      "  afford_sim_controller --action /arm_controller/follow_joint_trajectory --rate 250\n"
      "  afford_sim_controller -c sim_controller.yaml --print-config"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::sim_controller::SimControllerParams params;
  std::string config_file;
  std::uint64_t goals = 0;
  bool print_config = false;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--robot", params.robot, "robot URDF (default: robots/afford_humanoid.urdf)");
  app.add_option(
      "--action", params.action,
      "FollowJointTrajectory action served (default /joint_trajectory_controller/follow_joint_trajectory)");
  app.add_option("--joint-states", params.joint_states_topic,
                 "sensor_msgs/JointState topic (default /joint_states)");
  app.add_option("--rate", params.rate, "joint state rate [Hz] (100)");
  app.add_option("--start-tolerance", params.start_tolerance,
                 "reject goals whose first point is farther than this from the state [rad or m] (0.05)");
  app.add_option("--goals", goals, "exit after this many goals ended (0: no limit)");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");
  return afford::dds::run_node<afford::sim_controller::SimControllerNode>(app, common, "sim_controller", argc,
                                                                          argv, params, print_config, goals);
}
