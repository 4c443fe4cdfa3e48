#include "afford/tools/extraction_samples.hpp"

namespace afford::tools {

void samples_from_extraction(const affordance_hierarchy::Extraction& extraction,
                             const std::vector<std::uint32_t>& primitive_ids, std::uint8_t source,
                             std::vector<hypothesis_fusion::AffordanceSample>& out,
                             const std::vector<affordance_hierarchy::Action>* actions) {
  const auto add = [&](const affordance_hierarchy::Extraction::Affordance& a, std::uint32_t action) {
    hypothesis_fusion::AffordanceSample s;
    s.label = extraction.label(a);
    s.source = source;
    s.certainty = a.certainty;
    const std::uint32_t id = a.primitive < primitive_ids.size() ? primitive_ids[a.primitive] : a.primitive;
    s.primitive_ids.push_back(id);
    s.X_FE.push_back(extraction.e1(a));
    if (a.bimanual()) {
      s.primitive_ids.push_back(id);
      s.X_FE.push_back(extraction.e2(a));
    }
    s.action = action;
    out.push_back(std::move(s));
  };
  if (actions == nullptr) {
    out.reserve(out.size() + extraction.affordances.size());
    for (const auto& a : extraction.affordances) add(a, 0);
    return;
  }
  std::uint32_t number = 0;
  for (const auto& action : *actions) {
    ++number;
    for (std::uint32_t i : action.samples) add(extraction.affordances[i], number);
  }
}

}  // namespace afford::tools
