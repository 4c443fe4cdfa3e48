#include "afford/affordance_hierarchy/hierarchy.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "afford/affordance_hierarchy/decision.hpp"
#include "afford/affordance_hierarchy/properties.hpp"
#include "afford/common/error.hpp"

namespace afford::affordance_hierarchy {
namespace {

using Function = Term::Function;

const std::map<std::string, Function> kFunctions = {
    {"gamma_t", Function::GammaT}, {"not_gamma_t", Function::NotGammaT}, {"delta_t", Function::DeltaT},
    {"gamma_r", Function::GammaR}, {"not_gamma_r", Function::NotGammaR}, {"delta_r", Function::DeltaR}};
const std::set<std::string> kUnimanualProperties = {"dx", "dy", "dz"};
const std::set<std::string> kPairProperties = {"pair_distance", "pair_angle", "pair_up"};
const std::set<std::string> kScores = {"planar", "circular", "spherical", "cylindrical"};

const char* function_name(Function f) {
  for (const auto& [name, fn] : kFunctions) {
    if (fn == f) return name.c_str();
  }
  return "?";
}

// A threshold: a number, or a named embodiment parameter or constant.
double threshold(const std::string& name, const Embodiment& e) {
  if (name == "hand_length") return e.hand_length;
  if (name == "hand_breadth") return e.hand_breadth;
  if (name == "hand_span") return e.hand_span;
  if (name == "shoulder") return e.shoulder();
  if (name == "lambda1") return e.lambda1;
  if (name == "lambda2") return e.lambda2;
  if (name == "lambda3") return e.lambda3;
  if (name == "lambda4") return e.lambda4;
  if (name == "lambda5") return e.lambda5;
  if (name == "epsilon") return kEpsilon;
  if (name == "pi") return M_PI;
  if (name == "half_pi") return M_PI / 2.0;
  std::size_t used = 0;
  const double v = std::stod(name, &used);
  if (used != name.size()) throw std::invalid_argument(name);
  return v;
}

bool is_threshold(const std::string& name) {
  try {
    threshold(name, Embodiment{});
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::string where(const std::string& origin, const YAML::Node& node) {
  return origin + ":" + std::to_string(node.Mark().line + 1);
}

}  // namespace

std::string hierarchy_file() { return AFFORD_HIERARCHY_FILE; }

Hierarchy Hierarchy::paper() {
  Hierarchy h;
  h.add_file(hierarchy_file());
  return h;
}

void Hierarchy::add_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path + ": cannot open the hierarchy file");
  std::stringstream text;
  text << in.rdbuf();
  add_yaml(text.str(), path);
}

void Hierarchy::add_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(origin + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  const YAML::Node list = root.IsMap() ? root["affordances"] : root;
  if (!list || !list.IsSequence()) throw InvalidInput(origin + ": expected a list of affordances (or a map with 'affordances')");
  std::vector<Definition> added;
  for (const auto& node : list) {
    const std::string at = where(origin, node);
    if (!node.IsMap() || !node["label"]) throw InvalidInput(at + ": an affordance needs a 'label'");
    Definition d;
    d.origin = at;
    d.label = node["label"].as<std::string>();
    for (const auto& key : node) {
      const std::string k = key.first.as<std::string>();
      if (k != "label" && k != "layer" && k != "hands" && k != "description" && k != "product" && k != "max") {
        throw InvalidInput(at + ": affordance '" + d.label + "': unknown key '" + k + "'");
      }
    }
    if (index_.count(d.label)) throw InvalidInput(at + ": affordance '" + d.label + "' is already defined");
    d.layer = node["layer"] ? node["layer"].as<std::string>() : "";
    d.description = node["description"] ? node["description"].as<std::string>() : "";
    try {
      d.hands = node["hands"] ? node["hands"].as<int>() : 1;
    } catch (const YAML::Exception&) {
      throw InvalidInput(at + ": affordance '" + d.label + "': hands must be 1 or 2");
    }
    if (d.hands != 1 && d.hands != 2) throw InvalidInput(at + ": affordance '" + d.label + "': hands must be 1 or 2");
    if (node["max"] && node["product"]) throw InvalidInput(at + ": affordance '" + d.label + "': give product or max, not both");
    if (node["max"]) {
      d.is_max = true;
      for (const auto& m : node["max"]) d.max_of.push_back(m.as<std::string>());
      if (d.max_of.empty()) throw InvalidInput(at + ": affordance '" + d.label + "': max of nothing");
    } else if (node["product"] && node["product"].IsSequence()) {
      for (const auto& t : node["product"]) {
        const std::string tat = where(origin, t);
        Term term;
        if (t["affordance"]) {
          term.kind = Term::Kind::Affordance, term.name = t["affordance"].as<std::string>();
        } else if (t["each"]) {
          term.kind = Term::Kind::Each, term.name = t["each"].as<std::string>();
        } else if (t["score"]) {
          term.kind = Term::Kind::Score, term.name = t["score"].as<std::string>();
          if (!kScores.count(term.name)) throw InvalidInput(tat + ": affordance '" + d.label + "': unknown score '" + term.name + "'");
        } else {
          bool found = false;
          for (const auto& [name, fn] : kFunctions) {
            if (!t[name]) continue;
            term.function = fn, term.name = t[name].as<std::string>(), found = true;
          }
          if (!found) throw InvalidInput(tat + ": affordance '" + d.label + "': a term is affordance, each, score or one of gamma_t, not_gamma_t, delta_t, gamma_r, not_gamma_r, delta_r");
          if (t["beta"]) term.beta = t["beta"].as<std::string>();
          if (t["epsilon"]) term.epsilon = t["epsilon"].as<std::string>();
          for (const std::string& value : {term.beta, term.epsilon}) {
            if (!is_threshold(value)) throw InvalidInput(tat + ": affordance '" + d.label + "': unknown threshold '" + value + "'");
          }
          const bool pair = kPairProperties.count(term.name) > 0;
          if (!pair && !kUnimanualProperties.count(term.name) && term.name != "up") {
            throw InvalidInput(tat + ": affordance '" + d.label + "': unknown property '" + term.name + "'");
          }
          if (pair && d.hands == 1) throw InvalidInput(tat + ": affordance '" + d.label + "': " + term.name + " needs hands: 2");
          if (!pair && term.name != "up" && d.hands == 2) {
            throw InvalidInput(tat + ": affordance '" + d.label + "': " + term.name + " is a one-hand property; wrap it in a unimanual affordance and use 'each'");
          }
        }
        d.product.push_back(term);
      }
      if (d.product.empty()) throw InvalidInput(at + ": affordance '" + d.label + "': empty product");
    } else {
      throw InvalidInput(at + ": affordance '" + d.label + "': needs a product (a list of terms) or a max");
    }
    index_[d.label] = definitions_.size();
    definitions_.push_back(d);
    added.push_back(d);
  }
  try {
    for (const auto& d : added) check(d);
  } catch (...) {
    for (const auto& d : added) index_.erase(d.label);
    definitions_.resize(definitions_.size() - added.size());
    throw;
  }
}

void Hierarchy::check(const Definition& d) const {
  auto require = [&](const std::string& label, int hands) {
    auto it = index_.find(label);
    if (it == index_.end()) throw InvalidInput(d.origin + ": affordance '" + d.label + "': unknown affordance '" + label + "'");
    if (definitions_[it->second].hands != hands) {
      throw InvalidInput(d.origin + ": affordance '" + d.label + "': '" + label + "' has " +
                         std::to_string(definitions_[it->second].hands) + " hand(s), " + std::to_string(hands) +
                         " needed here" + (hands == 2 ? " (use 'each' for a unimanual one in a bimanual product)" : ""));
    }
  };
  for (const auto& m : d.max_of) require(m, d.hands);
  for (const auto& t : d.product) {
    if (t.kind == Term::Kind::Affordance) require(t.name, d.hands);
    if (t.kind == Term::Kind::Each) {
      if (d.hands != 2) throw InvalidInput(d.origin + ": affordance '" + d.label + "': 'each' needs hands: 2");
      require(t.name, 1);
    }
  }
  // No cycles: depth-first from d.
  std::set<std::string> path;
  std::function<void(const std::string&)> visit = [&](const std::string& label) {
    if (!path.insert(label).second) throw InvalidInput(d.origin + ": affordance '" + d.label + "': its definition is cyclic through '" + label + "'");
    const Definition& x = definitions_[index_.at(label)];
    for (const auto& m : x.max_of) visit(m);
    for (const auto& t : x.product) {
      if (t.kind == Term::Kind::Affordance || t.kind == Term::Kind::Each) visit(t.name);
    }
    path.erase(label);
  };
  visit(d.label);
}

const Definition& Hierarchy::definition(const std::string& label) const {
  auto it = index_.find(label);
  if (it == index_.end()) throw InvalidInput("unknown affordance '" + label + "'");
  return definitions_[it->second];
}

std::vector<std::string> Hierarchy::labels() const {
  std::vector<std::string> out;
  for (const auto& d : definitions_) out.push_back(d.label);
  return out;
}

double Hierarchy::certainty(const std::string& label, const perception::Primitive& p, const geometry::Pose3& e,
                            const Embodiment& embodiment) const {
  const Definition& d = definition(label);
  if (d.hands != 1) throw InvalidInput("affordance '" + label + "' is bimanual: give two poses");
  return evaluate(index_.at(label), p, &e, nullptr, embodiment, nullptr, nullptr);
}

double Hierarchy::certainty(const std::string& label, const perception::Primitive& p, const geometry::Pose3& e1,
                            const geometry::Pose3& e2, const Embodiment& embodiment) const {
  const Definition& d = definition(label);
  if (d.hands != 2) throw InvalidInput("affordance '" + label + "' is unimanual: give one pose");
  return evaluate(index_.at(label), p, &e1, &e2, embodiment, nullptr, nullptr);
}

void Hierarchy::Memo::reset(std::size_t size) {
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  first.assign(size, unknown);
  second.assign(size, unknown);
  pair.assign(size, unknown);
}

std::size_t Hierarchy::index_of(const std::string& label) const {
  auto it = index_.find(label);
  if (it == index_.end()) throw InvalidInput("unknown affordance '" + label + "'");
  return it->second;
}

double Hierarchy::certainty(std::size_t index, const perception::Primitive& p, const geometry::Pose3& e1,
                            const geometry::Pose3* e2, const Embodiment& embodiment, Memo& memo) const {
  AFFORD_DEMAND(index < definitions_.size() && (definitions_[index].hands == 2) == (e2 != nullptr));
  if (memo.first.size() != definitions_.size()) memo.reset(definitions_.size());
  return evaluate(index, p, &e1, e2, embodiment, &memo, e2 == nullptr ? &memo.first : &memo.pair);
}

double Hierarchy::evaluate(std::size_t index, const perception::Primitive& p, const geometry::Pose3* e1,
                           const geometry::Pose3* e2, const Embodiment& emb, Memo* memo,
                           std::vector<double>* own) const {
  if (own != nullptr && !std::isnan((*own)[index])) return (*own)[index];
  const Definition& d = definitions_[index];
  auto remember = [&](double value) {
    if (own != nullptr) (*own)[index] = value;
    return value;
  };
  if (d.is_max) {
    double best = 0.0;
    for (const auto& m : d.max_of) best = std::max(best, evaluate(index_.at(m), p, e1, e2, emb, memo, own));
    return remember(best);
  }
  double value = 1.0;
  EndEffectorExtents extents;
  bool have_extents = false;
  for (const auto& t : d.product) {
    double factor = 1.0;
    switch (t.kind) {
      case Term::Kind::Affordance:
        factor = evaluate(index_.at(t.name), p, e1, e2, emb, memo, own);
        break;
      case Term::Kind::Each: {
        const std::size_t u = index_.at(t.name);
        factor = evaluate(u, p, e1, nullptr, emb, memo, memo != nullptr ? &memo->first : nullptr);
        if (factor > 0.0) factor *= evaluate(u, p, e2, nullptr, emb, memo, memo != nullptr ? &memo->second : nullptr);
        break;
      }
      case Term::Kind::Score:
        factor = t.name == "planar" ? p.planar : t.name == "circular" ? p.circular
                 : t.name == "spherical" ? p.spherical : p.cylindrical;
        break;
      case Term::Kind::Decision: {
        double x = 0.0;
        if (t.name == "up") {
          x = perception::up_angle(p);
        } else if (t.name == "pair_distance") {
          x = pair_distance(*e1, *e2);
        } else if (t.name == "pair_angle") {
          x = pair_angle(*e1, *e2);
        } else if (t.name == "pair_up") {
          x = pair_up(*e1, *e2, p.up);
        } else {
          if (!have_extents) extents = extents_at(p, *e1), have_extents = true;
          x = t.name == "dx" ? extents.dx : t.name == "dy" ? extents.dy : extents.dz;
        }
        const double beta = threshold(t.beta, emb), epsilon = threshold(t.epsilon, emb);
        switch (t.function) {
          case Function::GammaT: factor = gamma_t(beta, x); break;
          case Function::NotGammaT: factor = not_gamma_t(beta, x); break;
          case Function::DeltaT: factor = delta_t(beta, epsilon, x); break;
          case Function::GammaR: factor = gamma_r(beta, x); break;
          case Function::NotGammaR: factor = not_gamma_r(beta, x); break;
          case Function::DeltaR: factor = delta_r(beta, epsilon, x); break;
        }
        break;
      }
    }
    value *= factor;
    if (value == 0.0) break;
  }
  return remember(value);
}

std::string Hierarchy::print() const {
  std::map<std::string, std::vector<const Definition*>> layers;
  for (const auto& d : definitions_) layers[d.layer.empty() ? "(user)" : d.layer].push_back(&d);
  std::ostringstream out;
  for (const auto& [layer, defs] : layers) {
    out << layer << "\n";
    for (const Definition* d : defs) {
      out << "  " << d->label << (d->hands == 2 ? "(p, e1, e2)" : "(p, e)") << " = ";
      if (d->is_max) {
        out << "max{";
        for (std::size_t i = 0; i < d->max_of.size(); ++i) out << (i ? ", " : "") << d->max_of[i];
        out << "}";
      } else {
        for (std::size_t i = 0; i < d->product.size(); ++i) {
          const Term& t = d->product[i];
          out << (i ? " * " : "");
          switch (t.kind) {
            case Term::Kind::Affordance: out << t.name; break;
            case Term::Kind::Each: out << t.name << "(e1) * " << t.name << "(e2)"; break;
            case Term::Kind::Score: out << t.name << "(p)"; break;
            case Term::Kind::Decision: {
              out << function_name(t.function) << "[" << t.beta;
              if (t.function == Function::DeltaT || t.function == Function::DeltaR) out << " +- " << t.epsilon;
              out << "](" << t.name << ")";
              break;
            }
          }
        }
      }
      if (!d->description.empty()) out << "    # " << d->description;
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace afford::affordance_hierarchy
