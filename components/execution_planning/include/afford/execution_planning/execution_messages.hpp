// Execution planning <-> ROS 2-shaped messages. Tested in tests/unit/execution_planning.
#pragma once

#include "afford/execution_planning/selection.hpp"
#include "afford_msgs/msg/ReachRequest.h"
#include "afford_msgs/msg/TaskRequest.h"

namespace afford::execution_planning {

// The hypotheses of /afford/reachable are decoded by dds::from_msg (afford/dds/domain_messages.hpp).
// A TaskRequest as it came (the tracker judges it).
Task from_msg(const afford_msgs::msg::TaskRequest& in);
// The ReachRequest of a selection (targets, contact primitives, hypothesis and label).
void to_msg(const Selection& selection, const Task& task, const std::string& request_id,
            afford_msgs::msg::ReachRequest& out);

}  // namespace afford::execution_planning
