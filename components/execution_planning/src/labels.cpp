#include "afford/execution_planning/labels.hpp"

#include <yaml-cpp/yaml.h>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"

namespace afford::execution_planning {

std::string default_hierarchy_file() { return AFFORD_HIERARCHY_FILE; }

std::vector<std::string> hierarchy_labels(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(config::read_text_file(path));
  } catch (const YAML::Exception& e) {
    throw InvalidInput(path + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  // A list of rules, or a map with the list under `affordances` (as the hierarchy reads them).
  const YAML::Node list = root.IsSequence() ? root : (root.IsMap() ? root["affordances"] : YAML::Node());
  require_input(list && list.IsSequence(),
                path + ": neither a list of affordance rules nor an 'affordances' list");
  std::vector<std::string> labels;
  for (const auto& rule : list) {
    const YAML::Node label = rule["label"];
    require_input(label && label.IsScalar() && !label.Scalar().empty(),
                  path + ":" + std::to_string(rule.Mark().line + 1) + ": an affordance rule without a label");
    labels.push_back(label.Scalar());
  }
  require_input(!labels.empty(), path + ": the 'affordances' list is empty");
  return labels;
}

std::string join_labels(const std::vector<std::string>& labels) {
  std::string s;
  for (const auto& l : labels) s += (s.empty() ? "" : ", ") + l;
  return s;
}

}  // namespace afford::execution_planning
