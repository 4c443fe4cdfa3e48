// The affordance labels a task may ask for: those of the hierarchy's rule set (its YAML file,
// `affordances: [{label: ...}, ...]`), so that a task for a label nothing will ever afford is
// refused at once, with the known labels listed, instead of waiting out the task timeout.
#pragma once

#include <string>
#include <vector>

namespace afford::execution_planning {

// The shipped rule set (Table II): the affordance hierarchy's hierarchy.yaml.
std::string default_hierarchy_file();

// The labels of the rules in `path` (a list of rules, or a map with the list under `affordances`),
// in its order. Throws InvalidInput naming the file and what is wrong (unreadable, not YAML, no
// list of rules, a rule without a label).
std::vector<std::string> hierarchy_labels(const std::string& path);

// "G-Pl, G-Pr, ..." for messages.
std::string join_labels(const std::vector<std::string>& labels);

}  // namespace afford::execution_planning
