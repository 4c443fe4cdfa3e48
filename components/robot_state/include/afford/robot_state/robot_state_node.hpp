// The robot state DDS node: robot_state_publisher's job without ROS 2. Ports:
//   in  /joint_states   sensor_msgs/msg/JointState  sensor_stream (merged by joint name; a
//       message with a NaN, an out-of-limit position, a name twice or sizes that disagree is
//       refused whole and counted as bad_inputs)
//   out /tf_static      tf2_msgs/msg/TFMessage      tf_static, once: every fixed joint of the URDF
//   out /tf             tf2_msgs/msg/TFMessage      tf: every moving joint with a position, parent
//       link -> child link, at the joint state's stamp (now when it carries none)
//   out /afford/status  afford_msgs/msg/ComponentStatus  status: counters joint_states,
//       bad_inputs, transforms_published
// Frame names are the URDF's link names behind frame_prefix.
#pragma once

#include <memory>
#include <string>

#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"

namespace afford::robot_state {

struct RobotStateParams {
  std::string robot;  // URDF; empty: the humanoid shipped in robots/
  std::string joint_states_topic = "/joint_states";
  std::string frame_prefix;  // put before every link name (robot_state_publisher's frame_prefix)

  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot URDF; empty: robots/afford_humanoid.urdf");
    v("joint_states_topic", joint_states_topic, "sensor_msgs/JointState topic the transforms follow");
    v("frame_prefix", frame_prefix, "prefix of every published frame name (e.g. 'robot1/')");
  }
};

struct RobotStateNodeState;

class RobotStateNode : public dds::Component<RobotStateNodeState> {
 public:
  RobotStateNode(const RobotStateParams& params, const dds::NodeOptions& options);
  ~RobotStateNode();
  // Publishes /tf for every joint state until shutdown, or until `max_states` were published (0:
  // no limit). Returns the joint states published.
  std::uint64_t run(std::uint64_t max_states = 0);
};

}  // namespace afford::robot_state
