// The affordance hierarchy as a declarative graph (hierarchy paper III, Table II, Fig. 9): each
// affordance is the product of lower affordances and decision terms on properties, or the max of
// lower affordances. The paper's whole Table II ships as hierarchy.yaml; a user adds affordances
// in a YAML file of the same form, composing existing ones and terms, without recompiling.
//
//   - label: Sp                      # unique
//     layer: L1                      # for printing (Fig. 9); default: one above its inputs
//     hands: 1                       # 1: Theta(p, e); 2: Theta(p, e1, e2); default 1
//     description: Support
//     product:                       # or  max: [G-Pl, G-Pr]
//       - affordance: G-Pl           # a lower affordance with as many hands
//       - each: G-Pl                 # (hands: 2) a unimanual one at e1 times at e2
//       - delta_r: up                # a decision function of a property ...
//         beta: 0                    # ... at a threshold: a number [m or rad] or a name
//         epsilon: epsilon           # (delta_* only)
//       - score: circular            # a shape score of p (eq. 1)
//
// Decision functions (eqs. 5-8): gamma_t, not_gamma_t, delta_t (lengths), gamma_r, not_gamma_r,
// delta_r (angles). Properties: dx, dy, dz (d(p, t(e), R(e) 1_*), unimanual), size_x, size_z
// (the width of p's projection onto R(e) 1_*, unimanual; properties.hpp), up (up(p), eq. 3),
// pair_distance, pair_angle, pair_up (eqs. 13-15, bimanual). Named thresholds: hand_length,
// hand_breadth, hand_span, shoulder (Table I), lambda1..lambda5, epsilon (pi/8), pi, half_pi.
// Scores: planar, circular, spherical, cylindrical.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "afford/affordance_hierarchy/embodiment.hpp"
#include "afford/common/geometry.hpp"
#include "afford/domain/primitive.hpp"

namespace afford::affordance_hierarchy {

struct Term {
  enum class Kind { Affordance, Each, Decision, Score } kind = Kind::Decision;
  enum class Function { GammaT, NotGammaT, DeltaT, GammaR, NotGammaR, DeltaR } function = Function::GammaT;
  std::string name;  // affordance label, property or score
  std::string beta = "0", epsilon = "epsilon";
};

struct Definition {
  std::string label, layer, description;
  int hands = 1;
  bool is_max = false;
  std::vector<Term> product;
  std::vector<std::string> max_of;
  std::string origin;  // file:line it was defined at, for errors
};

class Hierarchy {
 public:
  // The paper's Table II (hierarchy.yaml of this component).
  static Hierarchy paper();
  // Adds the affordances of a YAML file (a list as above, or a map with key `affordances`).
  // Throws InvalidInput naming the file, line and affordance: duplicate or unknown labels,
  // unknown properties, functions or thresholds, a cycle, a unimanual term in a bimanual
  // affordance (use `each`) or a pair property in a unimanual one.
  void add_file(const std::string& path);
  void add_yaml(const std::string& text, const std::string& origin);

  bool contains(const std::string& label) const { return index_.count(label) > 0; }
  const Definition& definition(const std::string& label) const;
  // Labels in definition order.
  std::vector<std::string> labels() const;

  // Theta_label(p, e) for a unimanual affordance; Theta_label(p, e1, e2) for a bimanual one.
  // Throws InvalidInput for an unknown label or the wrong number of poses. One evaluation at a
  // time; for many, compile the hierarchy once (compiled.hpp) as extraction does.
  double certainty(const std::string& label, const domain::Primitive& p, const geometry::Pose3& e,
                   const Embodiment& embodiment) const;
  double certainty(const std::string& label, const domain::Primitive& p, const geometry::Pose3& e1,
                   const geometry::Pose3& e2, const Embodiment& embodiment) const;

  // The graph by layer, each affordance with its expression (Fig. 9 / Table II as text).
  std::string print() const;

  std::size_t size() const { return definitions_.size(); }
  std::size_t index_of(const std::string& label) const;
  const std::vector<Definition>& definitions() const { return definitions_; }

 private:
  void check(const Definition& d) const;
  std::vector<Definition> definitions_;
  std::map<std::string, std::size_t> index_;
};

// A threshold of a term: a number, or a named embodiment parameter or constant (see above).
// Throws InvalidInput for anything else.
double threshold_value(const std::string& name, const Embodiment& embodiment);

// The folder of the shipped hierarchy.yaml.
std::string hierarchy_file();

}  // namespace afford::affordance_hierarchy
