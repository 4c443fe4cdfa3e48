// Hypothesis fusion <-> ROS 2-shaped messages: affordances in, hypotheses out. Tested in
// tests/unit/hypothesis_fusion/test_fusion_node.cpp.
#pragma once

#include <string>
#include <vector>

#include "afford/dds/affordance_array.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"
#include "afford_msgs/msg/Affordance.h"
#include "afford_msgs/msg/Hypothesis.h"
#include "builtin_interfaces/msg/Time.h"

namespace afford::hypothesis_fusion {

// Seconds since the epoch of a stamp, and back.
double to_seconds(const builtin_interfaces::msg::Time& stamp);
void set_seconds(builtin_interfaces::msg::Time& stamp, double seconds);

// An affordance of an AffordanceArray whose pose table is `poses`. Throws InvalidInput naming the
// field at fault: an empty label, a certainty outside [0, 1], not one or two pose indices, an
// index past the table, a pose that is not finite or whose quaternion is far from unit.
AffordanceSample from_msg(const afford_msgs::msg::Affordance& in, const dds::AffordancePoses& poses);

// The hypothesis with its mean pose X_WA, covariance (ROS order x y z rx ry rz), end-effector
// poses X_WA * X_AE and one AffordanceBelief per affordance. Stability and hotspot stay empty
// (reachability fills them).
void to_msg(const Hypothesis& in, afford_msgs::msg::Hypothesis& out);

}  // namespace afford::hypothesis_fusion
