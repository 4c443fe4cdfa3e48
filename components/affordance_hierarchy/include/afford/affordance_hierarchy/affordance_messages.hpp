// Affordances as ROS 2-shaped messages (afford_msgs/Affordance). Round trips are tested in
// tests/unit/affordance_hierarchy.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/affordance_hierarchy/rules.hpp"
#include "afford_msgs/msg/AffordanceArray.h"

namespace afford::affordance_hierarchy {

// One extractor's output, with `ids[i]` the id of the i-th primitive (or patch) it saw, and its
// afford_msgs::msg::Affordance_Constants::SOURCE_*. With `actions` (group_actions of the
// extraction), only the actions' kept samples are published, each with its action's number.
struct SourceExtraction {
  std::uint8_t source = 0;
  const Extraction* extraction = nullptr;
  const std::vector<std::uint32_t>* ids = nullptr;
  const std::vector<Action>* actions = nullptr;
};

// Fills `array` (its embodiment, pose table and affordances; the header is the caller's) with at
// most `max` of the affordances of `sources` (all when max == 0 or there are fewer), in their
// order (a source's actions' samples action by action), and returns how many it left out. Each end-effector
// pose goes into the table once, however many labels it carries. The maximum is shared fairly among the
// (source, label) pairs: each keeps its most certain, round robin in order of first appearance, and a pair
// with fewer than its share leaves the rest to the others. By certainty alone a table's platform grasps and
// their pairs, which saturate at exactly 1, would crowd out every label with an orientation term
// (Delta^r peaks at 0.9992). Only the kept ones become messages: a table-top frame has 10^5-10^6
// candidates, and materializing them all first made the node's memory and time follow the scene
// instead of `max`. With `first`, the affordances it picks (a pending task's label in its region)
// are kept before any other, the most certain of them when they alone exceed `max`; the rest
// share what is left.
using AffordanceFilter = std::function<bool(const Extraction&, const Extraction::Affordance&)>;
std::size_t to_msg(const std::vector<SourceExtraction>& sources, const std::string& embodiment,
                   std::size_t max, afford_msgs::msg::AffordanceArray& array,
                   const AffordanceFilter& first = {});

}  // namespace afford::affordance_hierarchy
