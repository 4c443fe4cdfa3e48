// The planning scenarios: a built-in scene, its natural task and where the
// robot stands. A scenario runs the pipeline's algorithms in-process on one rendered frame —
// perception, the affordance hierarchy, reachability (eqs. 12-14), execution planning's
// selection and the reach planner with the first frame's primitives and occupancy map — the path
// the nodes take over DDS, minus fusion: the affordances of `frames` consecutive frames are
// pooled, as fusion gathers them over time, each standing for a hypothesis with existence 1.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/execution_planning/selection.hpp"
#include "afford/reach_planner/reach_planner.hpp"
#include "afford/reachability/reachable.hpp"

namespace afford::pipeline {

struct Scenario {
  std::string name;   // e.g. valve_turn
  std::string scene;  // a built-in synthetic scene
  execution_planning::Task task;
  geometry::Pose3 X_WB;  // where the robot stands
};

// The stability maps of both hands in `directory` (left_hand.map, right_hand.map), checked against
// the robot. A missing one is built as run.sh builds it (1 M samples, default seed and cells, about
// 10 s) and saved there when `build_missing`; else InvalidInput names the file and how to build it.
std::vector<reachability::EndEffectorMap> hand_maps(const std::string& directory,
                                                    const std::shared_ptr<const robot::RobotModel>& model,
                                                    bool build_missing);

// valve_turn (Bi-Tn), ladder_rung (G-Pr on the rungs), box_lift (Lf from the table), wall_lean
// (Ln), handrail (G-Pr on the staircase's rail).
std::vector<Scenario> builtin_scenarios();
// Throws InvalidInput for an unknown name, listing the known ones.
Scenario builtin_scenario(const std::string& name);

// One frame of a scenario, perceived and scored.
struct PreparedScenario {
  Scenario scenario;
  std::vector<reach_planner::ObstaclePrimitive> obstacles;
  std::string occupancy_id;  // the first frame's occupancy map, octomap binary data
  double occupancy_resolution = 0.0;
  std::vector<std::int8_t> occupancy;
  std::vector<execution_planning::ReachableHypothesis> hypotheses;  // H_R of the task's label
  std::size_t primitives = 0, affordances = 0;
  double perceive_ms = 0.0;
};

// Renders frames first .. first + frames - 1 of the scenario's scene (noise seed 1 + first),
// perceives them, pools the task label's affordances and scores them with `maps` (left_hand,
// right_hand). Obstacles are the first frame's primitives.
PreparedScenario prepare(const Scenario& scenario, const std::vector<reachability::EndEffectorMap>& maps,
                         std::uint64_t first = 0, int frames = 5);

// The obstacles of a prepared scenario: its primitives and occupancy map.
reach_planner::ObstacleScene obstacle_scene(const PreparedScenario& prepared,
                                            const reach_planner::EnvironmentParams& params = {});

// One task settled as execution planning settles it: the best hypothesis, then the next when a
// plan fails, up to `max_attempts`.
struct Outcome {
  execution_planning::Selection selection;
  reach_planner::ReachProblem problem;
  reach_planner::ReachResult result;
  int attempts = 0;
  double plan_ms = 0.0;                      // the planning time of all attempts
  std::vector<std::string> failed_attempts;  // "STATUS: reason (N ms)" of each attempt before the last
};
Outcome run(const PreparedScenario& prepared, const reach_planner::ReachPlanner& planner,
            const reach_planner::ObstacleScene& scene, const std::string& request_id, int max_attempts = 5,
            const execution_planning::SelectionParams& selection = {});

}  // namespace afford::pipeline
