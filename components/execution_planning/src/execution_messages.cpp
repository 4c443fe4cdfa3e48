#include "afford/execution_planning/execution_messages.hpp"

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::execution_planning {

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
