// The hierarchy compiled for one embodiment: what extraction evaluates for millions of poses and
// pairs. Definitions come in dependency order (lower ones first), thresholds are resolved to
// numbers, decision terms used by several affordances (G-Pl's and G-Pr's Gamma(d_x - beta_B), the
// bimanual distance window, ...) are computed once per pose or pair, and the terms on the
// primitive alone (up(p), shape scores) once per primitive.
//
// Pruning at a floor: with floor > 0 a certainty below it is stored as 0 and a product stops at
// the first factor that takes it below. Every certainty >= floor is still exact: a product never
// exceeds any of its factors (all in [0, 1]), so one >= floor has only factors >= floor, which
// were exact; a max >= floor is its largest input, which was exact. Extraction prunes at its
// reporting threshold; floor = 0 evaluates everything exactly.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "afford/affordance_hierarchy/hierarchy.hpp"
#include "afford/affordance_hierarchy/properties.hpp"

namespace afford::affordance_hierarchy {

class CompiledHierarchy {
 public:
  // Throws InvalidInput if the embodiment is invalid.
  CompiledHierarchy(const Hierarchy& hierarchy, const Embodiment& embodiment);

  // Values are indexed like the hierarchy's definitions (Hierarchy::index_of).
  std::size_t size() const { return hands_.size(); }
  int hands(std::size_t index) const { return hands_[index]; }

  // A primitive's own terms, evaluated once. Holds a pointer: p must outlive it.
  struct Bound {
    const domain::Primitive* primitive = nullptr;
    Eigen::Vector3d up = Eigen::Vector3d::Zero();  // p.up (zero: unknown, up(e1, e2) = pi/2)
    std::vector<double> constant;                  // per term: its value if it depends on p alone
  };
  Bound bind(const domain::Primitive& p) const;

  // Every unimanual certainty at a pose with the extents x (values: size() entries; bimanual
  // entries are left as they are).
  void unimanual(const Bound& b, const EndEffectorExtents& x, double floor, double* values) const;

  // Every bimanual certainty of the pair: u1, u2 the unimanual values at e1 and e2 (from
  // unimanual() with the same floor or a lower one), h1, h2 their positions and x axes.
  struct Hand {
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), x = Eigen::Vector3d::UnitX();
  };
  // `memo` (optional, one per thread): the last input and value of each pair term. Pairs on one
  // primitive repeat the same few angles (S_red's turns, hands at one height), so most terms are
  // not recomputed; the values are the same either way.
  struct TermMemo {
    std::vector<double> input, value;
  };
  void bimanual(const Bound& b, const double* u1, const double* u2, const Hand& h1, const Hand& h2,
                double floor, double* values, TermMemo* memo = nullptr) const;

 private:
  enum class Property : std::uint8_t {
    Dx,
    Dy,
    Dz,
    SizeX,
    SizeZ,
    Up,
    Planar,
    Circular,
    Spherical,
    Cylindrical,
    PairDistance,
    PairAngle,
    PairUp
  };
  struct DecisionTerm {
    Property property = Property::Dx;
    bool identity = false;  // a shape score, taken as it is
    Term::Function function = Term::Function::GammaT;
    double beta = 0.0, epsilon = 0.0;
  };
  struct Factor {
    enum class Kind : std::uint8_t { Lower, Each, Term } kind = Kind::Term;
    std::uint32_t index = 0;  // a definition (Lower, Each) or a term
  };
  struct Node {
    std::uint32_t index = 0;  // the definition
    bool is_max = false;
    std::vector<Factor> factors;  // product
    std::vector<std::uint32_t> max_of;
  };
  template <class TermValue>
  void run(const std::vector<Node>& nodes, const double* u1, const double* u2, double floor, double* values,
           TermValue&& term_value) const;
  static double apply(const DecisionTerm& t, double x);

  std::vector<int> hands_;
  std::vector<DecisionTerm> terms_;
  std::vector<Node> unimanual_, bimanual_;  // in dependency order
};

}  // namespace afford::affordance_hierarchy
