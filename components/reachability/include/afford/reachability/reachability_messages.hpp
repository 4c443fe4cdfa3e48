// Reachability <-> ROS 2-shaped messages. Tested in tests/unit/reachability/test_reachability_node.cpp.
#pragma once

#include "afford/reachability/map_render.hpp"
#include "afford/reachability/reachable.hpp"
#include "afford_msgs/msg/Hypothesis.h"
#include "visualization_msgs/msg/Marker.h"

namespace afford::reachability {

// The candidate of a hypothesis: its end-effector poses, first primitive and most existent
// affordance (existence x certainty; ties by order). Throws InvalidInput naming the field at
// fault: no end-effector pose, a non-finite pose or a quaternion far from unit, no affordance.
Candidate from_msg(const afford_msgs::msg::Hypothesis& in);

// Writes the stability per end effector, hotspot and hotspot_score into `out` (a copy of the
// input hypothesis).
void annotate(const ScoredCandidate& scored, afford_msgs::msg::Hypothesis& out);

// Eq. 11's voxels of one map as a CUBE_LIST (namespace "stability/<end effector>", colour blue
// -> red over [0, the largest value]), placed at X_WB in `frame_id`.
void to_marker(const std::vector<ProjectedVoxel>& voxels, double voxel_size, const std::string& end_effector,
               int id, const geometry::Pose3& X_WB, const std::string& frame_id,
               visualization_msgs::msg::Marker& out);

}  // namespace afford::reachability
