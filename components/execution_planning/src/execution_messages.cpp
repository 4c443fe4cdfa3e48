#include "afford/execution_planning/execution_messages.hpp"

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::execution_planning {

ReachableHypothesis from_msg(const afford_msgs::msg::Hypothesis& in) {
  ReachableHypothesis out;
  out.id = in.id();
  const std::string name = "hypothesis " + std::to_string(in.id());
  require_input(!in.end_effector_poses().empty(), name + ": no end_effector_poses");
  for (std::size_t k = 0; k < in.end_effector_poses().size(); ++k) {
    const auto& p = in.end_effector_poses()[k];
    const auto& q = p.orientation();
    const double norm = std::sqrt(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w());
    require_input(std::isfinite(p.position().x()) && std::isfinite(p.position().y()) && std::isfinite(p.position().z()) &&
                      std::abs(norm - 1.0) < 1e-3,
                  name + ": end_effector_poses[" + std::to_string(k) + "] is not a finite pose with a unit quaternion");
    out.end_effector_poses.push_back(dds::from_msg(p));
  }
  out.primitive_ids = in.primitive_ids();
  for (const auto& b : in.affordances()) out.beliefs.push_back({b.label(), b.certainty(), b.existence()});
  for (const auto& s : in.stability()) out.stability.push_back({s.end_effector(), s.stability(), s.reachable()});
  out.hotspot = in.hotspot();
  return out;
}

Task from_msg(const afford_msgs::msg::TaskRequest& in) {
  Task out;
  out.request_id = in.request_id();
  out.label = in.affordance_label();
  out.end_effectors = in.end_effectors();
  out.use_region = in.use_region();
  out.region_min = Eigen::Vector3d(in.region_min().x(), in.region_min().y(), in.region_min().z());
  out.region_max = Eigen::Vector3d(in.region_max().x(), in.region_max().y(), in.region_max().z());
  return out;
}

void to_msg(const Selection& selection, const Task& task, const std::string& request_id,
            afford_msgs::msg::ReachRequest& out) {
  out.request_id(request_id);
  out.hypothesis_id(selection.hypothesis_id);
  out.affordance_label(task.label);
  out.targets().clear();
  for (const auto& t : selection.targets) {
    afford_msgs::msg::EndEffectorTarget target;
    target.end_effector(t.end_effector);
    dds::to_msg(t.pre_grasp, target.pre_grasp());
    dds::to_msg(t.grasp, target.grasp());
    out.targets().push_back(std::move(target));
  }
  out.contact_primitive_ids(selection.contact_primitive_ids);
}

}  // namespace afford::execution_planning
