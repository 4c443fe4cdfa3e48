// Reachability <-> ROS 2-shaped messages. Tested in tests/unit/reachability/test_reachability_node.cpp.
#pragma once

#include "afford/reachability/map_render.hpp"
#include "afford/reachability/reachable.hpp"
#include "afford_msgs/msg/Hypothesis.h"
#include "visualization_msgs/msg/Marker.h"

namespace afford::reachability {

// Hypotheses are decoded by dds::from_msg (afford/dds/domain_messages.hpp), then candidate_of.

// Writes the stability per end effector, hotspot and hotspot_score into `out` (a copy of the
// input hypothesis).
void annotate(const ScoredCandidate& scored, afford_msgs::msg::Hypothesis& out);

// Eq. 11's voxels of one map as a CUBE_LIST (namespace "stability/<end effector>", colour blue
// -> red over [0, the largest value]), placed at X_WB in `frame_id`.
void to_marker(const std::vector<ProjectedVoxel>& voxels, double voxel_size, const std::string& end_effector,
               int id, const geometry::Pose3& X_WB, const std::string& frame_id,
               visualization_msgs::msg::Marker& out);

}  // namespace afford::reachability
