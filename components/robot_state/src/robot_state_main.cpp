// afford_robot_state: /tf and /tf_static of the robot from /joint_states and its URDF.
#include "afford/dds/cli.hpp"
#include "afford/robot_state/robot_state_node.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_robot_state: publishes the robot's link transforms as robot_state_publisher does, so that the "
      "system runs without ROS 2: /tf_static once with every fixed joint of the URDF, and /tf with every "
      "moving "
      "joint for each sensor_msgs/JointState on /joint_states (parent link -> child link, at the joint "
      "state's "
      "stamp).\n"
      "Examples:\n"
      "  afford_robot_state\n"
      "  afford_robot_state --robot my_robot.urdf --joint-states /my_robot/joint_states\n"
      "  afford_robot_state -c robot_state.yaml --print-config"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::robot_state::RobotStateParams params;
  std::string config_file;
  std::uint64_t count = 0;
  bool print_config = false;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--robot", params.robot, "robot URDF (default: robots/afford_humanoid.urdf)");
  app.add_option("--joint-states", params.joint_states_topic,
                 "sensor_msgs/JointState topic (default /joint_states)");
  app.add_option("--frame-prefix", params.frame_prefix, "prefix of every frame name (default none)");
  app.add_option("--count", count, "stop after publishing this many joint states (0: no limit)");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");
  return afford::dds::run_node<afford::robot_state::RobotStateNode>(app, common, "robot_state", argc, argv,
                                                                    params, print_config, count);
}
