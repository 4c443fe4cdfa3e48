// A fused action hypothesis as the stages after fusion read it (afford_msgs/Hypothesis on
// /afford/hypotheses and, with its stabilities, /afford/reachable): its end-effector poses, the
// primitives it is on, its affordance beliefs, the stability per end effector that reachability
// gave it, and the samples of its region, each a place to take the action.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"

namespace afford::domain {

struct Belief {
  std::string label;
  double certainty = 0.0;
  double existence = 0.0;  // fusion's HMM p_E
};

struct EndEffectorReach {
  std::string end_effector;
  double stability = 0.0;  // eq. 12
  bool reachable = false;  // stability > sigma (eq. 13)
};

// One place where a hypothesis's action can be taken: a sample of its region.
struct Place {
  std::vector<geometry::Pose3> end_effector_poses;  // world frame, as many as the hypothesis has
  double certainty = 0.0;
  std::vector<EndEffectorReach> stability;
};

// An action, to be taken at one of its samples (or at end_effector_poses with `stability` when it
// has none).
struct HypothesisView {
  std::uint64_t id = 0;
  std::vector<geometry::Pose3> end_effector_poses;  // world frame, one or two
  std::vector<std::uint32_t> primitive_ids;
  std::vector<Belief> beliefs;
  std::vector<EndEffectorReach> stability;
  bool hotspot = false;
  std::vector<Place> samples;
};

}  // namespace afford::domain
