// afford_eval planning --scenarios: the built-in planning scenarios x frames
// (noise seeds, which are also the IK seeds) x start configurations, through perception, the
// hierarchy, reachability, selection and the reach planner; every plan re-checked densely.
#pragma once

#include <string>
#include <vector>

namespace afford::eval {

struct PlanningEvalOptions {
  std::string maps_dir;  // left_hand.map and right_hand.map; empty: build/maps of the source tree
  int seeds = 3;
  int starts = 3;  // start configurations: the ready one and perturbations of it
  std::string planner = "RRTConnect";
  double planning_time = 1.0;
  std::string only;               // one scenario by name (empty: all)
  std::vector<double> base_pose;  // X_WB for the scenarios run (empty: each scenario's own)
  int frames = 5;                 // frames pooled per run
};

// Prints one line per run and, last, one JSON object: success_rate, collision_free_rate,
// plan_ms_median, plan_ms_p95, single_arm_plan_ms_median, bimanual_plan_ms_median, runs and the
// success rate per scenario.
int evaluate_planning_scenarios(const PlanningEvalOptions& options);

}  // namespace afford::eval
