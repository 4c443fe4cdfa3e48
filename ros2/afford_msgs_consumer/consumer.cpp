// Uses afford_msgs as a ROS 2 C++ node would (rosidl_generator_cpp's types), and prints one
// ReachPlan's fields; tests/interop/rosidl_packages.sh checks the output.
#include <afford_msgs/msg/component_status.hpp>
#include <afford_msgs/msg/hypothesis_array.hpp>
#include <afford_msgs/msg/reach_plan.hpp>
#include <afford_msgs/msg/task_request.hpp>
#include <cstdio>

int main() {
  afford_msgs::msg::TaskRequest task;
  task.request_id = "ros2-node";
  task.affordance_label = "Bi-Tn";
  task.end_effectors = {"left_hand", "right_hand"};
  afford_msgs::msg::ReachPlan plan;
  plan.request_id = task.request_id + "#1";
  plan.status = afford_msgs::msg::ReachPlan::SUCCESS;
  plan.trajectory.joint_names = {"torso_yaw"};
  plan.trajectory.points.resize(2);
  plan.trajectory.points[1].time_from_start.sec = 1;
  afford_msgs::msg::HypothesisArray hypotheses;
  hypotheses.hypotheses.resize(1);
  hypotheses.hypotheses[0].end_effector_poses.resize(2);  // sequence<Pose, 2>: a bounded vector
  afford_msgs::msg::ComponentStatus status;
  status.state = afford_msgs::msg::ComponentStatus::RUNNING;
  std::printf("plan %s status %u points %zu bounded %zu state %u\n", plan.request_id.c_str(), plan.status,
              plan.trajectory.points.size(), hypotheses.hypotheses[0].end_effector_poses.size(),
              status.state);
  return 0;
}
