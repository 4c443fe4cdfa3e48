#include "afford/execution_planning/execution_messages.hpp"

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::execution_planning {

namespace {

std::vector<EndEffectorReach> to_reach(const std::vector<afford_msgs::msg::EndEffectorStability>& in) {
  std::vector<EndEffectorReach> out;
  for (const auto& s : in) out.push_back({s.end_effector(), s.stability(), s.reachable()});
  return out;
}

}  // namespace

ReachableHypothesis from_msg(const afford_msgs::msg::Hypothesis& in) {
  ReachableHypothesis out;
  out.id = in.id();
  const std::string name = "hypothesis " + std::to_string(in.id());
  require_input(!in.end_effector_poses().empty(), name + ": no end_effector_poses");
  for (std::size_t k = 0; k < in.end_effector_poses().size(); ++k) {
    out.end_effector_poses.push_back(
        dds::from_msg(in.end_effector_poses()[k], name + ": end_effector_poses[" + std::to_string(k) + "]"));
  }
  out.primitive_ids = in.primitive_ids();
  for (const auto& b : in.affordances()) out.beliefs.push_back({b.label(), b.certainty(), b.existence()});
  out.stability = to_reach(in.stability());
  out.hotspot = in.hotspot();
  for (std::size_t k = 0; k < in.samples().size(); ++k) {
    const auto& sample = in.samples()[k];
    Place place;
    for (std::size_t e = 0; e < sample.end_effector_poses().size(); ++e) {
      place.end_effector_poses.push_back(dds::from_msg(
          sample.end_effector_poses()[e],
          name + ": samples[" + std::to_string(k) + "].end_effector_poses[" + std::to_string(e) + "]"));
    }
    require_input(std::isfinite(sample.certainty()),
                  name + ": samples[" + std::to_string(k) + "].certainty is not finite");
    place.certainty = sample.certainty();
    place.stability = to_reach(sample.stability());
    out.samples.push_back(std::move(place));
  }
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
