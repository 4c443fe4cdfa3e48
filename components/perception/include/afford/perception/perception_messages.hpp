// Perception's results as ROS 2-shaped messages (afford_msgs Primitive / SurfacePatch,
// octomap_msgs Octomap). Round trips are tested in tests/unit/perception/test_perception_node.cpp.
#pragma once

#include <string>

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
// Throws InvalidInput naming the field at fault (type, parameter count, pose, boundary, extents,
// scores, up, area: see primitive_fault).
Primitive from_msg(const afford_msgs::msg::Primitive& in);

// Why `p` is not a primitive any stage can use (empty when it is): a parameter, pose, extent,
// boundary point, up-vector or area that is not finite; coordinates or extents beyond 10 km (no
// sensor sees that far: the mark of overflowed input such as 3e38 coordinates); negative extents
// or area; shape scores outside [0, 1]. from_msg refuses such a primitive, and perception drops
// one before publishing, so it never publishes what it would itself refuse.
std::string primitive_fault(const Primitive& p);
// A plane without a boundary or with no extent in its plane: perception's own output never has
// one (it is what extreme input such as rows of +-Inf leaves), and it is dropped before publishing.
bool degenerate_plane(const Primitive& p);

}  // namespace afford::perception
