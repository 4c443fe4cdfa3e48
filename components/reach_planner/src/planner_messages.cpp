#include "afford/reach_planner/planner_messages.hpp"

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::reach_planner {

ReachProblem from_msg(const afford_msgs::msg::ReachRequest& in) {
  ReachProblem out;
  out.request_id = in.request_id();
  out.affordance_label = in.affordance_label();
  require_input(out.affordance_label.empty() || is_name(out.affordance_label, 32, "-"),
                "affordance_label '" + printable(out.affordance_label, 40) +
                    "' is not an affordance label (1..32 letters, digits and '-')");
  require_input(in.targets().size() <= 8, std::to_string(in.targets().size()) + " targets; at most 8");
  for (std::size_t k = 0; k < in.targets().size(); ++k) {
    const auto& t = in.targets()[k];
    require_input(is_name(t.end_effector(), 64, "_"), "targets[" + std::to_string(k) + "]: end effector '" +
                                                          printable(t.end_effector(), 40) +
                                                          "' is not a name (1..64 letters, digits and '_')");
    const std::string field = "targets[" + std::to_string(k) + "] (" + t.end_effector() + ")";
    out.targets.push_back({t.end_effector(), dds::from_msg(t.pre_grasp(), field + ".pre_grasp").isometry(),
                           dds::from_msg(t.grasp(), field + ".grasp").isometry()});
  }
  out.start_joint_names = in.joint_names();
  out.start_positions = in.start_positions();
  out.contact_primitive_ids = in.contact_primitive_ids();
  out.planner = in.planner();
  require_input(out.planner.empty() || is_name(out.planner, 32, ""),
                "planner '" + printable(out.planner, 40) + "' is not an OMPL planner name");
  out.planning_time = in.planning_time();
  require_input(std::isfinite(out.planning_time) && out.planning_time >= 0.0,
                "planning_time " + std::to_string(out.planning_time) + " is not a non-negative number");
  return out;
}

void to_msg(const ReachResult& in, const std::string& request_id, afford_msgs::msg::ReachPlan& out) {
  out.request_id(request_id);
  out.status(static_cast<std::uint8_t>(in.status));
  out.reason(in.reason);
  out.planner(in.planner);
  out.planning_time(in.planning_time);
  auto& trajectory = out.trajectory();
  trajectory.header(out.header());
  trajectory.joint_names(in.status == PlanStatus::Success ? in.joint_names : std::vector<std::string>{});
  trajectory.points().clear();
  if (in.status != PlanStatus::Success) return;
  const auto& t = in.trajectory;
  const std::vector<Eigen::VectorXd> accelerations = waypoint_accelerations(t);
  for (std::size_t k = 0; k < t.positions.size(); ++k) {
    trajectory_msgs::msg::JointTrajectoryPoint p;
    p.positions(std::vector<double>(t.positions[k].data(), t.positions[k].data() + t.positions[k].size()));
    p.velocities(
        std::vector<double>(t.velocities[k].data(), t.velocities[k].data() + t.velocities[k].size()));
    p.accelerations(
        std::vector<double>(accelerations[k].data(), accelerations[k].data() + accelerations[k].size()));
    const long long ns = std::llround(t.times[k] * 1e9);
    p.time_from_start().sec(static_cast<std::int32_t>(ns / 1000000000));
    p.time_from_start().nanosec(static_cast<std::uint32_t>(ns % 1000000000));
    trajectory.points().push_back(std::move(p));
  }
}

}  // namespace afford::reach_planner
