// The reach planner DDS node. Ports:
//   in  /afford/reach_request    afford_msgs/msg/ReachRequest      command: every request is
//       planned, in arrival order
//   in  /afford/primitives       afford_msgs/msg/PrimitiveArray    state: obstacles (world frame)
//   in  /afford/occupancy        octomap_msgs/msg/Octomap          state: occupied voxels
//   in  /tf, /tf_static          tf2_msgs/msg/TFMessage            tf, tf_static: X_WB = world_frame
//       <- base_frame, the newest, for each request
//   in  /afford/robot/base_pose  geometry_msgs/msg/PoseStamped     state: X_WB when /tf gives none
//       (else base_pose)
//   in  /joint_states            sensor_msgs/msg/JointState        sensor_stream (matches ROS 2's
//       reliable and best-effort publishers): the robot's joint positions, merged by name as
//       robot_state_publisher does; once any arrived, every plan starts from them, and a request
//       is refused (INVALID_REQUEST) while a joint of the robot has no position or one older
//       than joint_state_max_age
//   out /afford/reach_plan       afford_msgs/msg/ReachPlan         command: one per request, with
//       the JointTrajectory, or the failure's status and reason; with a controller_action, a
//       successful plan goes out with execution SENT and again, same request_id, once the
//       controller has executed it (SUCCEEDED) or not (REJECTED, ABORTED, CANCELED, TIMED_OUT,
//       NO_CONTROLLER, with execution_reason)
//   client <controller_action>   control_msgs/action/FollowJointTrajectory (dds/action.hpp, the
//       wire of rmw_fastrtps_cpp): each successful plan's trajectory, one goal at a time; a plan
//       that arrives while one executes waits, and only the newest waits
//   out /afford/status           afford_msgs/msg/ComponentStatus   status: counters requests,
//       plans_succeeded, plans_failed, bad_inputs, scenes, occupancy_updates, joint_states,
//       plan_ms (last), executions_succeeded, executions_failed
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/tf_buffer.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/reach_planner/reach_planner.hpp"

namespace afford::reach_planner {

struct ReachPlannerNodeParams {
  std::string robot;  // URDF; empty: the humanoid shipped in robots/
  std::string world_frame = "world";
  std::string base_frame = "base_footprint";  // B in /tf (the stability maps' base frame)
  tf::TfParams tf;
  std::vector<double> base_pose{0, 0, 0, 0, 0, 0, 1};
  // The current joint state until one is known: these joints at these values over the neutral
  // configuration.
  std::vector<std::string> joint_names;
  std::vector<double> joint_positions;
  // The robot's joint states (empty: none; plans start from joint_names / joint_positions).
  std::string joint_states_topic = "/joint_states";
  // A joint position older than this (since it arrived) is stale: requests are refused [s].
  double joint_state_max_age = 1.0;
  bool use_occupancy = true;
  double scene_wait = 3.0;  // s a request waits for the first primitives
  // The robot's FollowJointTrajectory action (ros2_control: /<controller>/follow_joint_trajectory);
  // empty: plans are published, not executed.
  std::string controller_action;
  double controller_wait = 5.0;   // s for the controller to be found and to answer a goal
  double execution_margin = 5.0;  // s past the trajectory's duration before the goal is canceled
  ReachPlannerParams planner;

  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot URDF; empty: robots/afford_humanoid.urdf");
    v("world_frame", world_frame, "frame_id of primitives, occupancy and targets");
    v("base_frame", base_frame,
      "the base frame B in /tf: on the floor, z up, between the soles (base_footprint)");
    v("tf", tf, "X_WB from /tf: world_frame <- base_frame, before /afford/robot/base_pose");
    v("base_pose", base_pose, "X_WB x y z qx qy qz qw until /tf or /afford/robot/base_pose says otherwise");
    v("joint_names", joint_names, "current joint state: these joints (others neutral)");
    v("joint_positions", joint_positions, "... at these values [rad]");
    v("joint_states_topic", joint_states_topic,
      "sensor_msgs/JointState topic plans start from once it speaks (empty: none)");
    v("joint_state_max_age", joint_state_max_age,
      "requests are refused while a joint's latest position is older than this [s]");
    v("use_occupancy", use_occupancy, "collide with /afford/occupancy's voxels too");
    v("scene_wait", scene_wait, "a request waits this long for the first primitives [s], then fails");
    v("controller_action", controller_action,
      "FollowJointTrajectory action each successful plan is sent to (empty: plans are not executed)");
    v("controller_wait", controller_wait, "the controller must be found and answer a goal within this [s]");
    v("execution_margin", execution_margin,
      "an execution not ended this long after the trajectory's duration is canceled [s]");
    v("planner", planner, "");
  }
};

struct ReachPlannerNodeState;

class ReachPlannerNode : public dds::Component<ReachPlannerNodeState> {
 public:
  // Throws InvalidInput for bad parameters or a URDF that does not load.
  ReachPlannerNode(const ReachPlannerNodeParams& params, const dds::NodeOptions& options);
  ~ReachPlannerNode();
  // Plans until shutdown or `max_requests` answered (0: no limit); returns the answers.
  std::uint64_t run(std::uint64_t max_requests = 0);
};

}  // namespace afford::reach_planner
