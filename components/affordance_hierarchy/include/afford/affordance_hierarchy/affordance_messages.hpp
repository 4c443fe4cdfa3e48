// Affordances as ROS 2-shaped messages (afford_msgs/Affordance), and surface patches read back
// for the patch heuristics. Round trips are tested in tests/unit/affordance_hierarchy.
#pragma once

#include <string>
#include <vector>

#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/affordance_hierarchy/rules.hpp"
#include "afford_msgs/msg/Affordance.h"
#include "afford_msgs/msg/SurfacePatch.h"

namespace afford::affordance_hierarchy {

// Appends the affordances of `in` to `out`; `primitive_ids[i]` is the id of the i-th primitive
// (or patch) the extraction saw. `source`: afford_msgs::msg::Affordance_Constants::SOURCE_*.
void append_msgs(const Extraction& in, const std::vector<std::uint32_t>& primitive_ids, std::uint8_t source,
                 const std::string& embodiment, std::vector<afford_msgs::msg::Affordance>& out);

// Keeps at most `max` (all when max == 0 or there are fewer), shared fairly among the labels:
// each (source, label) keeps its most certain ones, and a label with fewer than its share leaves
// the rest to the others. By certainty alone a table's platform grasps and their pairs, which
// saturate at exactly 1, would crowd out every label with an orientation term (Delta^r peaks at
// 0.9992). The kept ones stay in their order. Returns how many were dropped.
std::size_t keep_most_certain_per_label(std::vector<afford_msgs::msg::Affordance>& affordances, std::size_t max);

// Throws InvalidInput naming the patch and the field at fault.
PatchObservation from_msg(const afford_msgs::msg::SurfacePatch& in);

}  // namespace afford::affordance_hierarchy
