// Perception's occupancy map as a ROS 2-shaped message (octomap_msgs/Octomap); primitives and
// surface patches go through afford/dds/domain_messages.hpp. Tested in
// tests/unit/perception/test_perception_node.cpp.
#pragma once

#include "afford/perception/occupancy.hpp"
#include "octomap_msgs/msg/Octomap.h"

namespace afford::perception {

// header is left to the caller.
void to_msg(const OccupancyMap& in, octomap_msgs::msg::Octomap& out);

}  // namespace afford::perception
