// Reachability <-> ROS 2-shaped messages. Tested in tests/unit/reachability/test_reachability_node.cpp.
#pragma once

#include "afford/reachability/reachable.hpp"
#include "afford_msgs/msg/Hypothesis.h"

namespace afford::reachability {

// The candidate of a hypothesis: its end-effector poses, first primitive and most existent
// affordance (existence x certainty; ties by order). Throws InvalidInput naming the field at
// fault: no end-effector pose, a non-finite pose or a quaternion far from unit, no affordance.
Candidate from_msg(const afford_msgs::msg::Hypothesis& in);

// Writes the stability per end effector, hotspot and hotspot_score into `out` (a copy of the
// input hypothesis).
void annotate(const ScoredCandidate& scored, afford_msgs::msg::Hypothesis& out);

}  // namespace afford::reachability
