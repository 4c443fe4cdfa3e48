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

// Keeps the `max` most certain (all when max == 0 or fewer); stable, so equal certainties keep
// their order. Returns how many were dropped.
std::size_t keep_most_certain(std::vector<afford_msgs::msg::Affordance>& affordances, std::size_t max);

// Throws InvalidInput naming the patch and the field at fault.
PatchObservation from_msg(const afford_msgs::msg::SurfacePatch& in);

}  // namespace afford::affordance_hierarchy
