#include "afford/reachability/reachability_messages.hpp"

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::reachability {

Candidate from_msg(const afford_msgs::msg::Hypothesis& in) {
  Candidate c;
  c.id = in.id();
  const std::string what = "hypothesis " + std::to_string(in.id());
  require_input(!in.end_effector_poses().empty(), what + ": end_effector_poses is empty");
  for (std::size_t i = 0; i < in.end_effector_poses().size(); ++i) {
    try {
      c.end_effector_poses.push_back(dds::from_msg(in.end_effector_poses()[i]));
    } catch (const InvalidInput& e) {
      throw InvalidInput(what + ": end_effector_poses[" + std::to_string(i) + "]: " + e.what());
    }
  }
  c.primitive = in.primitive_ids().empty() ? 0u : in.primitive_ids()[0];
  double best = -1.0;
  for (const auto& belief : in.affordances()) {
    const double score = belief.existence() * belief.certainty();
    require_input(std::isfinite(score), what + ": affordance '" + belief.label() + "' has a non-finite certainty");
    if (score > best) {
      best = score;
      c.label = belief.label();
    }
  }
  require_input(!c.label.empty(), what + ": affordances is empty");
  return c;
}

void annotate(const ScoredCandidate& scored, afford_msgs::msg::Hypothesis& out) {
  out.stability().clear();
  for (const auto& s : scored.scores) {
    afford_msgs::msg::EndEffectorStability m;
    m.end_effector(s.end_effector);
    m.stability(s.stability);
    m.manipulability(s.manipulability);
    m.reachable(s.reachable);
    out.stability().push_back(m);
  }
  out.hotspot(scored.hotspot);
  out.hotspot_score(scored.hotspot_score);
}

}  // namespace afford::reachability
