// Perception's own results as ROS 2-shaped messages (afford_msgs SurfacePatch, octomap_msgs
// Octomap); primitives go through afford/dds/primitive_messages.hpp. Round trips are tested in
// tests/unit/perception/test_perception_node.cpp.
#pragma once

#include "afford/perception/occupancy.hpp"
#include "afford/perception/surface_patches.hpp"
#include "afford_msgs/msg/SurfacePatch.h"
#include "octomap_msgs/msg/Octomap.h"

namespace afford::perception {

void to_msg(const SurfacePatchResult& in, afford_msgs::msg::SurfacePatch& out);
// header is left to the caller.
void to_msg(const OccupancyMap& in, octomap_msgs::msg::Octomap& out);

}  // namespace afford::perception
