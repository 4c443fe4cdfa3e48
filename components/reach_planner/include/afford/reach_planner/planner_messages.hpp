// Reach planner <-> ROS 2-shaped messages. Tested in tests/unit/reach_planner/test_reach_planner_node.cpp.
#pragma once

#include "afford/reach_planner/reach_planner.hpp"
#include "afford_msgs/msg/ReachPlan.h"
#include "afford_msgs/msg/ReachRequest.h"

namespace afford::reach_planner {

// A request as the planner sees it. Throws InvalidInput naming the field at fault (a non-finite
// pose or a quaternion far from unit).
ReachProblem from_msg(const afford_msgs::msg::ReachRequest& in);

// The plan: status, reason, planner, planning time and the JointTrajectory (positions,
// velocities, time_from_start per waypoint) in `frame_id`.
void to_msg(const ReachResult& in, const std::string& request_id, afford_msgs::msg::ReachPlan& out);

}  // namespace afford::reach_planner
