// An extraction of the affordance hierarchy as the samples hypothesis fusion reads, without the
// wire in between: what the evaluation and the benchmarks feed fusion with offline.
#pragma once

#include <cstdint>
#include <vector>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"

namespace afford::tools {

// The affordances of an extraction as samples, as the hierarchy node publishes them (to_msg):
// `primitive_ids[i]` is the id of the i-th primitive the extraction saw. With `actions`
// (affordance_hierarchy::group_actions), the actions' kept samples numbered by action, else every
// affordance. Appends to `out`.
void samples_from_extraction(const affordance_hierarchy::Extraction& extraction,
                             const std::vector<std::uint32_t>& primitive_ids, std::uint8_t source,
                             std::vector<hypothesis_fusion::AffordanceSample>& out,
                             const std::vector<affordance_hierarchy::Action>* actions = nullptr);

}  // namespace afford::tools
