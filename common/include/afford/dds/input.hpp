// Decoding inputs in node callbacks the same way everywhere (DESIGN.md style rule 4): a bad
// sample is counted as `bad_inputs`, named in ComponentStatus' last_error with what the node does
// instead, and the node keeps running.
#pragma once

#include <optional>
#include <string>

#include "afford/common/geometry.hpp"
#include "afford/dds/node.hpp"
#include "geometry_msgs/msg/Pose.h"

namespace afford::dds {

// The pose, or nullopt after counting and reporting "<topic>: <why>; <instead>".
std::optional<geometry::Pose3> decode_pose(Node& node, const geometry_msgs::msg::Pose& pose, const std::string& topic,
                                           const std::string& instead);

}  // namespace afford::dds
