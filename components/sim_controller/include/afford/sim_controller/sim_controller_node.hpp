// The simulated controller DDS node: a robot's joint_trajectory_controller without the robot.
// Ports:
//   in  <action>  control_msgs/action/FollowJointTrajectory, on the wire of rmw_fastrtps_cpp
//       (dds/action.hpp): a goal is rejected when it names a joint the controller does not own,
//       is malformed, or starts farther than start_tolerance from the current state; an
//       accepted goal preempts the one executing (which ends CANCELED) and is followed in time
//       (cubic between points with velocities, else linear) until its last point (SUCCEEDED,
//       error_code SUCCESSFUL) or a cancel request (CANCELED where it stands); feedback at
//       feedback_rate
//   out /joint_states  sensor_msgs/msg/JointState  sensor_stream, at `rate`: every owned joint
//   out /afford/status afford_msgs/msg/ComponentStatus  status: counters goals_accepted,
//       goals_rejected, goals_succeeded, goals_canceled, joint_states_published
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/robot/joint_state.hpp"

namespace afford::sim_controller {

struct SimControllerParams {
  std::string robot;  // URDF; empty: the humanoid shipped in robots/
  std::string action = "/joint_trajectory_controller/follow_joint_trajectory";
  std::vector<std::string> joints;  // owned joints; empty: every movable joint of the robot
  // Where the robot stands at start: these joints at these values over the neutral configuration.
  std::vector<std::string> initial_joints = robot::ready_positions().joints;
  std::vector<double> initial_positions = robot::ready_positions().positions;
  std::string joint_states_topic = "/joint_states";
  double rate = 100.0;            // /joint_states and the trajectory's sampling [Hz]
  double feedback_rate = 20.0;    // feedback of the executing goal [Hz]
  double start_tolerance = 0.05;  // rad or m between the first point and the state

  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot URDF; empty: robots/afford_humanoid.urdf");
    v("action", action, "FollowJointTrajectory action name served");
    v("joints", joints, "joints the controller owns; empty: every movable joint");
    v("initial_joints", initial_joints, "joints of the start configuration (others neutral)");
    v("initial_positions", initial_positions, "... and their values [rad or m]");
    v("joint_states_topic", joint_states_topic, "sensor_msgs/JointState topic published");
    v("rate", rate, "joint state rate and trajectory sampling [Hz]");
    v("feedback_rate", feedback_rate, "action feedback rate while a goal executes [Hz]");
    v("start_tolerance", start_tolerance,
      "a goal whose first point is farther from the state is rejected [rad or m]");
  }
};

struct SimControllerNodeState;

class SimControllerNode : public dds::Component<SimControllerNodeState> {
 public:
  // Throws InvalidInput for bad parameters or a URDF that does not load.
  SimControllerNode(const SimControllerParams& params, const dds::NodeOptions& options);
  ~SimControllerNode();
  // Publishes joint states and follows goals until shutdown or stop(), or until `max_goals`
  // goals ended (0: no limit). Returns the goals that ended.
  std::uint64_t run(std::uint64_t max_goals = 0);
};

}  // namespace afford::sim_controller
