#include "afford/affordance_hierarchy/hierarchy.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "afford/affordance_hierarchy/compiled.hpp"
#include "afford/common/decision.hpp"
#include "afford/common/error.hpp"

namespace afford::affordance_hierarchy {

using namespace decision;

namespace {

using Function = Term::Function;

const std::map<std::string, Function> kFunctions = {
    {"gamma_t", Function::GammaT}, {"not_gamma_t", Function::NotGammaT}, {"delta_t", Function::DeltaT},
    {"gamma_r", Function::GammaR}, {"not_gamma_r", Function::NotGammaR}, {"delta_r", Function::DeltaR}};
const std::set<std::string> kUnimanualProperties = {"dx", "dy", "dz", "size_x", "size_z"};
const std::set<std::string> kPairProperties = {"pair_distance", "pair_angle", "pair_up"};
const std::set<std::string> kScores = {"planar", "circular", "spherical", "cylindrical"};

const char* function_name(Function f) {
  for (const auto& [name, fn] : kFunctions) {
    if (fn == f) return name.c_str();
  }
  return "?";
}

}  // namespace

double threshold_value(const std::string& name, const Embodiment& e) {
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
  double v = 0.0;
  try {
    v = std::stod(name, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != name.size()) throw InvalidInput("unknown threshold '" + name + "'");
  return v;
}

namespace {

bool is_threshold(const std::string& name) {
  try {
    threshold_value(name, Embodiment{});
    return true;
  } catch (const InvalidInput&) {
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

namespace {

// One term of a product: another affordance, each hand's affordance, a score, or a certainty
// function of a property with its thresholds. Throws InvalidInput naming the line.
Term parse_term(const YAML::Node& t, const std::string& origin, const Definition& d) {
  const std::string tat = where(origin, t);
  const std::string of = tat + ": affordance '" + d.label + "': ";
  Term term;
  if (t["affordance"]) {
    term.kind = Term::Kind::Affordance, term.name = t["affordance"].as<std::string>();
    return term;
  }
  if (t["each"]) {
    term.kind = Term::Kind::Each, term.name = t["each"].as<std::string>();
    return term;
  }
  if (t["score"]) {
    term.kind = Term::Kind::Score, term.name = t["score"].as<std::string>();
    if (!kScores.count(term.name)) throw InvalidInput(of + "unknown score '" + term.name + "'");
    return term;
  }
  bool found = false;
  for (const auto& [name, fn] : kFunctions) {
    if (!t[name]) continue;
    term.function = fn, term.name = t[name].as<std::string>(), found = true;
  }
  if (!found) {
    throw InvalidInput(of +
                       "a term is affordance, each, score or one of gamma_t, not_gamma_t, delta_t, gamma_r, "
                       "not_gamma_r, delta_r");
  }
  if (t["beta"]) term.beta = t["beta"].as<std::string>();
  if (t["epsilon"]) term.epsilon = t["epsilon"].as<std::string>();
  for (const std::string& value : {term.beta, term.epsilon}) {
    if (!is_threshold(value)) throw InvalidInput(of + "unknown threshold '" + value + "'");
  }
  const bool pair = kPairProperties.count(term.name) > 0;
  if (!pair && !kUnimanualProperties.count(term.name) && term.name != "up") {
    throw InvalidInput(of + "unknown property '" + term.name + "'");
  }
  if (pair && d.hands == 1) throw InvalidInput(of + term.name + " needs hands: 2");
  if (!pair && term.name != "up" && d.hands == 2) {
    throw InvalidInput(of + term.name +
                       " is a one-hand property; wrap it in a unimanual affordance and use 'each'");
  }
  return term;
}

// One affordance of the list: label, layer, hands, description, and a product of terms or a max
// of affordances. Throws InvalidInput naming the line and the key or value at fault.
Definition parse_definition(const YAML::Node& node, const std::string& origin) {
  const std::string at = where(origin, node);
  if (!node.IsMap() || !node["label"]) throw InvalidInput(at + ": an affordance needs a 'label'");
  Definition d;
  d.origin = at;
  d.label = node["label"].as<std::string>();
  const std::string of = at + ": affordance '" + d.label + "': ";
  for (const auto& key : node) {
    const std::string k = key.first.as<std::string>();
    if (k != "label" && k != "layer" && k != "hands" && k != "description" && k != "product" && k != "max") {
      throw InvalidInput(of + "unknown key '" + k + "'");
    }
  }
  d.layer = node["layer"] ? node["layer"].as<std::string>() : "";
  d.description = node["description"] ? node["description"].as<std::string>() : "";
  try {
    d.hands = node["hands"] ? node["hands"].as<int>() : 1;
  } catch (const YAML::Exception&) {
    throw InvalidInput(of + "hands must be 1 or 2");
  }
  if (d.hands != 1 && d.hands != 2) throw InvalidInput(of + "hands must be 1 or 2");
  if (node["max"] && node["product"]) throw InvalidInput(of + "give product or max, not both");
  if (node["max"]) {
    d.is_max = true;
    for (const auto& m : node["max"]) d.max_of.push_back(m.as<std::string>());
    if (d.max_of.empty()) throw InvalidInput(of + "max of nothing");
  } else if (node["product"] && node["product"].IsSequence()) {
    for (const auto& t : node["product"]) d.product.push_back(parse_term(t, origin, d));
    if (d.product.empty()) throw InvalidInput(of + "empty product");
  } else {
    throw InvalidInput(of + "needs a product (a list of terms) or a max");
  }
  return d;
}

}  // namespace

// All or nothing: a file with one bad affordance adds none of its affordances.
void Hierarchy::add_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(origin + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  const YAML::Node list = root.IsMap() ? root["affordances"] : root;
  if (!list || !list.IsSequence())
    throw InvalidInput(origin + ": expected a list of affordances (or a map with 'affordances')");
  std::vector<Definition> added;
  for (const auto& node : list) {
    Definition d = parse_definition(node, origin);
    const bool defined =
        index_.count(d.label) > 0 ||
        std::any_of(added.begin(), added.end(), [&](const Definition& a) { return a.label == d.label; });
    if (defined) throw InvalidInput(d.origin + ": affordance '" + d.label + "' is already defined");
    added.push_back(std::move(d));
  }
  for (const auto& d : added) {
    index_[d.label] = definitions_.size();
    definitions_.push_back(d);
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
    if (it == index_.end())
      throw InvalidInput(d.origin + ": affordance '" + d.label + "': unknown affordance '" + label + "'");
    if (definitions_[it->second].hands != hands) {
      throw InvalidInput(d.origin + ": affordance '" + d.label + "': '" + label + "' has " +
                         std::to_string(definitions_[it->second].hands) + " hand(s), " +
                         std::to_string(hands) + " needed here" +
                         (hands == 2 ? " (use 'each' for a unimanual one in a bimanual product)" : ""));
    }
  };
  for (const auto& m : d.max_of) require(m, d.hands);
  for (const auto& t : d.product) {
    if (t.kind == Term::Kind::Affordance) require(t.name, d.hands);
    if (t.kind == Term::Kind::Each) {
      if (d.hands != 2)
        throw InvalidInput(d.origin + ": affordance '" + d.label + "': 'each' needs hands: 2");
      require(t.name, 1);
    }
  }
  // No cycles: depth-first from d.
  std::set<std::string> path;
  std::function<void(const std::string&)> visit = [&](const std::string& label) {
    if (!path.insert(label).second)
      throw InvalidInput(d.origin + ": affordance '" + d.label + "': its definition is cyclic through '" +
                         label + "'");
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

double Hierarchy::certainty(const std::string& label, const domain::Primitive& p, const geometry::Pose3& e,
                            const Embodiment& embodiment) const {
  const Definition& d = definition(label);
  if (d.hands != 1) throw InvalidInput("affordance '" + label + "' is bimanual: give two poses");
  const CompiledHierarchy compiled(*this, embodiment);
  std::vector<double> values(size(), 0.0);
  compiled.unimanual(compiled.bind(p), extents_at(p, e), 0.0, values.data());
  return values[index_of(label)];
}

double Hierarchy::certainty(const std::string& label, const domain::Primitive& p, const geometry::Pose3& e1,
                            const geometry::Pose3& e2, const Embodiment& embodiment) const {
  const Definition& d = definition(label);
  if (d.hands != 2) throw InvalidInput("affordance '" + label + "' is unimanual: give one pose");
  const CompiledHierarchy compiled(*this, embodiment);
  const auto bound = compiled.bind(p);
  std::vector<double> u1(size(), 0.0), u2(size(), 0.0), pair(size(), 0.0);
  compiled.unimanual(bound, extents_at(p, e1), 0.0, u1.data());
  compiled.unimanual(bound, extents_at(p, e2), 0.0, u2.data());
  compiled.bimanual(bound, u1.data(), u2.data(), {e1.translation(), e1.rotation_matrix().col(0)},
                    {e2.translation(), e2.rotation_matrix().col(0)}, 0.0, pair.data());
  return pair[index_of(label)];
}

std::size_t Hierarchy::index_of(const std::string& label) const {
  auto it = index_.find(label);
  if (it == index_.end()) throw InvalidInput("unknown affordance '" + label + "'");
  return it->second;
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
            case Term::Kind::Affordance:
              out << t.name;
              break;
            case Term::Kind::Each:
              out << t.name << "(e1) * " << t.name << "(e2)";
              break;
            case Term::Kind::Score:
              out << t.name << "(p)";
              break;
            case Term::Kind::Decision: {
              out << function_name(t.function) << "[" << t.beta;
              if (t.function == Function::DeltaT || t.function == Function::DeltaR)
                out << " +- " << t.epsilon;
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
