// Perception's results as ROS 2-shaped messages (afford_msgs Primitive / SurfacePatch,
// octomap_msgs Octomap). Round trips are tested in tests/unit/perception/test_perception_node.cpp.
#pragma once

#include "afford/perception/occupancy.hpp"
#include "afford/perception/primitives.hpp"
#include "afford/perception/surface_patches.hpp"
#include "afford_msgs/msg/Primitive.h"
#include "afford_msgs/msg/SurfacePatch.h"
#include "octomap_msgs/msg/Octomap.h"

namespace afford::perception {

void to_msg(const Primitive& in, afford_msgs::msg::Primitive& out);
void to_msg(const SurfacePatchResult& in, afford_msgs::msg::SurfacePatch& out);
// header is left to the caller.
void to_msg(const OccupancyMap& in, octomap_msgs::msg::Octomap& out);
// Throws InvalidInput naming the field at fault (type, parameter count, pose, boundary).
Primitive from_msg(const afford_msgs::msg::Primitive& in);

}  // namespace afford::perception
