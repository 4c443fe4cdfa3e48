// afford_execution_planning: from a task to a reach request, and the task's outcome.
#include "afford/dds/cli.hpp"
#include "afford/execution_planning/execution_planning_node.hpp"

namespace ep = afford::execution_planning;

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_execution_planning: for each TaskRequest on /afford/task (an affordance label of Table II, "
      "optional "
      "end effectors and region) selects the best reachable hypothesis of /afford/reachable (certainty x "
      "existence x "
      "stability; ties: hotspot, nearest the base, smallest id), derives pre-grasp and grasp poses and sends "
      "a "
      "ReachRequest to the reach planner; when nothing fits it says why on /afford/reach_plan.\n"
      "Examples:\n"
      "  afford_execution_planning --base-pose 0.45 0 0 0 0 0 1\n"
      "  afford_execution_planning --task-timeout 20 --max-attempts 5"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  std::string config_file;
  afford::dds::add_config_option(app, config_file);
  ep::ExecutionPlanningNodeParams params;
  std::vector<double> base_pose;
  std::uint64_t count = 0;
  bool print_config = false;
  app.add_option("--base-pose", base_pose,
                 "X_WB x y z qx qy qz qw until /afford/robot/base_pose is published")
      ->expected(7);
  app.add_option("--task-timeout", params.task_timeout,
                 "a task waits this long for a fitting hypothesis [s] (10)");
  app.add_option("--max-attempts", params.max_attempts, "hypotheses tried per task when plans fail (5)");
  app.add_option("--pre-grasp-distance", params.selection.pre_grasp_distance, "pre-grasp offset [m] (0.10)");
  app.add_option("--planner", params.planner, "OMPL planner to ask for (default: the reach planner's)");
  app.add_option("--planning-time", params.planning_time,
                 "planning budget to ask for [s] (default: the planner's)");
  app.add_option("--count", count, "stop after settling this many tasks (0: no limit)");
  app.add_flag("--print-config", print_config, "print the node's effective parameters as YAML and exit");
  return afford::dds::run_node<ep::ExecutionPlanningNode>(app, common, "execution_planning", argc, argv,
                                                          params, print_config, count,
                                                          [&]() -> std::optional<int> {
                                                            if (!base_pose.empty())
                                                              params.base_pose = base_pose;
                                                            return std::nullopt;
                                                          });
}
