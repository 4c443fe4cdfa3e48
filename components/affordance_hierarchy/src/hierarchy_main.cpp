// afford_affordance_hierarchy: the certainty functions of the affordance hierarchy (Table II) on
// the primitives perception finds.
#include <iostream>

#include "afford/affordance_hierarchy/hierarchy_node.hpp"
#include "afford/dds/cli.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_affordance_hierarchy: evaluates the affordance hierarchy of the hierarchy paper (Table II: "
      "grasps, "
      "support, lean, hold, lift, push, turn and their bimanual variants), scaled to an embodiment, on "
      "end-effector "
      "poses sampled on the primitives of /afford/primitives, and publishes every certainty above the "
      "threshold on "
      "/afford/affordances. Optionally also the whole-body paper's rule set.\n"
      "Examples:\n"
      "  afford_affordance_hierarchy --print-hierarchy\n"
      "  afford_affordance_hierarchy --embodiment human --threshold 0.7\n"
      "  afford_affordance_hierarchy --extractors hierarchy whole_body_rules\n"
      "  afford_affordance_hierarchy -c hierarchy.yaml --print-config"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::affordance_hierarchy::HierarchyNodeParams params;
  std::string config_file, embodiment;
  bool print_config = false, print_hierarchy = false;
  std::uint64_t count = 0;
  double threshold = -1.0;
  std::vector<std::string> extractors, files;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--embodiment", embodiment, "human, armar3, armar4 or a YAML file (default armar3)");
  app.add_option("--hierarchy-file", files, "a YAML file of user affordances added to Table II (repeatable)");
  app.add_option("--extractors", extractors, "hierarchy, whole_body_rules (default hierarchy)");
  app.add_option("--threshold", threshold, "publish certainties at or above this (default 0.5)");
  app.add_option("--action-radius", params.extraction.action_radius,
                 "full-resolution sampling only this far from the base [m] (0, default: everywhere)");
  app.add_option("--base-pose", params.base_pose,
                 "X_WB x y z qx qy qz qw, the base until /tf or /afford/robot/base_pose gives it (with "
                 "--action-radius)")
      ->expected(7);
  app.add_option("--count", count, "stop after this many frames (0: no limit)");
  app.add_flag("--print-hierarchy", print_hierarchy, "print the hierarchy by layer (Fig. 9) and exit");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");

  return afford::dds::run_node<afford::affordance_hierarchy::HierarchyNode>(
      app, common, "affordance_hierarchy", argc, argv, params, print_config, count,
      [&]() -> std::optional<int> {
        if (!embodiment.empty()) params.embodiment = embodiment;
        if (!extractors.empty()) params.extractors = extractors;
        params.hierarchy_files.insert(params.hierarchy_files.end(), files.begin(), files.end());
        if (threshold >= 0.0) params.extraction.threshold = threshold;
        if (print_hierarchy) {
          std::cout << afford::affordance_hierarchy::load_hierarchy(params).print();
          return 0;
        }
        return std::nullopt;
      });
}
