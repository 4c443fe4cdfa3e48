#include "afford/affordance_hierarchy/compiled.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <tuple>

#include "afford/common/decision.hpp"
#include "afford/common/error.hpp"

namespace afford::affordance_hierarchy {

using namespace decision;

namespace {

// Distinct decision terms one evaluation caches on the stack; far more than Table II's 20.
constexpr std::size_t kMaxTerms = 256;
constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

}  // namespace

CompiledHierarchy::CompiledHierarchy(const Hierarchy& hierarchy, const Embodiment& embodiment) {
  validate(embodiment);
  const auto& definitions = hierarchy.definitions();
  for (const auto& d : definitions) hands_.push_back(d.hands);
  const std::map<std::string, Property> properties = {{"dx", Property::Dx},
                                                      {"dy", Property::Dy},
                                                      {"dz", Property::Dz},
                                                      {"up", Property::Up},
                                                      {"size_x", Property::SizeX},
                                                      {"size_z", Property::SizeZ},
                                                      {"planar", Property::Planar},
                                                      {"circular", Property::Circular},
                                                      {"spherical", Property::Spherical},
                                                      {"cylindrical", Property::Cylindrical},
                                                      {"pair_distance", Property::PairDistance},
                                                      {"pair_angle", Property::PairAngle},
                                                      {"pair_up", Property::PairUp}};
  // Equal terms share one slot.
  std::map<std::tuple<int, bool, int, double, double>, std::uint32_t> slots;
  auto slot = [&](const DecisionTerm& t) {
    const auto key = std::make_tuple(int(t.property), t.identity, int(t.function), t.beta, t.epsilon);
    auto it = slots.find(key);
    if (it != slots.end()) return it->second;
    require_input(terms_.size() < kMaxTerms, "affordance hierarchy: more than 256 distinct decision terms");
    terms_.push_back(t);
    return slots[key] = std::uint32_t(terms_.size() - 1);
  };
  // Dependency order: depth first, lower definitions before the ones built on them (the
  // hierarchy has no cycles; add_yaml checks).
  std::vector<char> done(definitions.size(), 0);
  std::function<void(std::size_t)> visit = [&](std::size_t i) {
    if (done[i]) return;
    done[i] = 1;
    const Definition& d = definitions[i];
    Node node;
    node.index = std::uint32_t(i);
    node.is_max = d.is_max;
    for (const auto& m : d.max_of) {
      const std::size_t j = hierarchy.index_of(m);
      visit(j);
      node.max_of.push_back(std::uint32_t(j));
    }
    for (const auto& t : d.product) {
      Factor f;
      if (t.kind == Term::Kind::Affordance || t.kind == Term::Kind::Each) {
        const std::size_t j = hierarchy.index_of(t.name);
        visit(j);
        f.kind = t.kind == Term::Kind::Affordance ? Factor::Kind::Lower : Factor::Kind::Each;
        f.index = std::uint32_t(j);
      } else {
        DecisionTerm term;
        term.property = properties.at(t.name);
        term.identity = t.kind == Term::Kind::Score;
        if (!term.identity) {
          term.function = t.function;
          term.beta = threshold_value(t.beta, embodiment);
          term.epsilon = threshold_value(t.epsilon, embodiment);
        }
        f.kind = Factor::Kind::Term;
        f.index = slot(term);
      }
      node.factors.push_back(f);
    }
    (d.hands == 1 ? unimanual_ : bimanual_).push_back(std::move(node));
  };
  for (std::size_t i = 0; i < definitions.size(); ++i) visit(i);
}

double CompiledHierarchy::apply(const DecisionTerm& t, double x) {
  if (t.identity) return x;
  using Function = Term::Function;
  switch (t.function) {
    case Function::GammaT:
      return gamma_t(t.beta, x);
    case Function::NotGammaT:
      return not_gamma_t(t.beta, x);
    case Function::DeltaT:
      return delta_t(t.beta, t.epsilon, x);
    case Function::GammaR:
      return gamma_r(t.beta, x);
    case Function::NotGammaR:
      return not_gamma_r(t.beta, x);
    case Function::DeltaR:
      return delta_r(t.beta, t.epsilon, x);
  }
  return 0.0;
}

CompiledHierarchy::Bound CompiledHierarchy::bind(const domain::Primitive& p) const {
  Bound b;
  b.primitive = &p;
  b.up = p.up;
  b.constant.assign(terms_.size(), kUnknown);
  for (std::size_t k = 0; k < terms_.size(); ++k) {
    const DecisionTerm& t = terms_[k];
    double x = 0.0;
    switch (t.property) {
      case Property::Up:
        x = domain::up_angle(p);
        break;
      case Property::Planar:
        x = p.planar;
        break;
      case Property::Circular:
        x = p.circular;
        break;
      case Property::Spherical:
        x = p.spherical;
        break;
      case Property::Cylindrical:
        x = p.cylindrical;
        break;
      default:
        continue;  // depends on the poses
    }
    b.constant[k] = apply(t, x);
  }
  return b;
}

template <class TermValue>
void CompiledHierarchy::run(const std::vector<Node>& nodes, const double* u1, const double* u2, double floor,
                            double* values, TermValue&& term_value) const {
  for (const Node& node : nodes) {
    double value = 0.0;
    if (node.is_max) {
      for (const std::uint32_t m : node.max_of) value = std::max(value, values[m]);
    } else {
      value = 1.0;
      for (const Factor& f : node.factors) {
        switch (f.kind) {
          case Factor::Kind::Lower:
            value *= values[f.index];
            break;
          case Factor::Kind::Each:
            value *= u1[f.index] * u2[f.index];
            break;
          case Factor::Kind::Term:
            value *= term_value(f.index);
            break;
        }
        if (!(value >= floor) || value == 0.0) break;  // below the floor for good (NaN too)
      }
    }
    values[node.index] = value >= floor ? value : 0.0;
  }
}

void CompiledHierarchy::unimanual(const Bound& b, const EndEffectorExtents& x, double floor,
                                  double* values) const {
  double cache[kMaxTerms];
  std::fill(cache, cache + terms_.size(), kUnknown);
  run(unimanual_, nullptr, nullptr, floor, values, [&](std::uint32_t k) {
    if (!std::isnan(b.constant[k])) return b.constant[k];
    if (std::isnan(cache[k])) {
      const DecisionTerm& t = terms_[k];
      double input = x.dz;
      switch (t.property) {
        case Property::Dx:
          input = x.dx;
          break;
        case Property::Dy:
          input = x.dy;
          break;
        case Property::SizeX:
          input = x.size_x();
          break;
        case Property::SizeZ:
          input = x.size_z();
          break;
        default:
          break;
      }
      cache[k] = apply(t, input);
    }
    return cache[k];
  });
}

void CompiledHierarchy::bimanual(const Bound& b, const double* u1, const double* u2, const Hand& h1,
                                 const Hand& h2, double floor, double* values, TermMemo* memo) const {
  double cache[kMaxTerms];
  std::fill(cache, cache + terms_.size(), kUnknown);
  if (memo != nullptr && memo->input.size() != terms_.size()) {
    memo->input.assign(terms_.size(), kUnknown);
    memo->value.assign(terms_.size(), kUnknown);
  }
  const Eigen::Vector3d d = h1.t - h2.t;
  const double distance = d.norm();
  run(bimanual_, u1, u2, floor, values, [&](std::uint32_t k) {
    if (!std::isnan(b.constant[k])) return b.constant[k];
    if (std::isnan(cache[k])) {
      const DecisionTerm& t = terms_[k];
      // The term's raw input: the distance (eq. 13) or the cosine of an angle (eqs. 14, 15).
      double raw = distance;
      bool angle = false;
      if (t.property == Property::PairAngle) {
        raw = std::clamp(h1.x.dot(h2.x) / (h1.x.norm() * h2.x.norm()), -1.0, 1.0), angle = true;  // eq. 14
      } else if (t.property == Property::PairUp) {
        const double scale = distance * b.up.norm();
        raw = scale < 1e-12 ? 0.0 : std::clamp(d.dot(b.up) / scale, -1.0, 1.0), angle = true;  // eq. 15
      }
      if (memo != nullptr && memo->input[k] == raw) {
        cache[k] = memo->value[k];
      } else {
        cache[k] = apply(t, angle ? std::acos(raw) : raw);
        if (memo != nullptr) memo->input[k] = raw, memo->value[k] = cache[k];
      }
    }
    return cache[k];
  });
}

}  // namespace afford::affordance_hierarchy
