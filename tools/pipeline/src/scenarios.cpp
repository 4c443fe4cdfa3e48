#include "afford/pipeline/scenarios.hpp"

#include <cstdio>

#include <chrono>
#include <filesystem>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/affordance_hierarchy/hierarchy.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/occupancy.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/reach_planner/planner_messages.hpp"
#include "afford/reachability/map_builder.hpp"
#include "afford/reachability/map_tools.hpp"
#include "afford/reachability/stability_map.hpp"
#include "afford/scene_source/source.hpp"

namespace afford::pipeline {
namespace {

namespace ah = affordance_hierarchy;
using Clock = std::chrono::steady_clock;

Scenario make(const std::string& name, const std::string& scene, const std::string& label,
              const Eigen::Vector3d& base, double yaw = 0.0) {
  Scenario s;
  s.name = name;
  s.scene = scene;
  s.task.request_id = name;
  s.task.label = label;
  s.X_WB = geometry::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), base);
  return s;
}

void region(Scenario& s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  s.task.use_region = true;
  s.task.region_min = lo;
  s.task.region_max = hi;
}

}  // namespace

std::vector<Scenario> builtin_scenarios() {
  std::vector<Scenario> out;
  // The valve wheel (centre (1.05, 0, 1.2), radius 18 cm) 0.4 m in front of the robot.
  out.push_back(make("valve_turn", "valve", "Bi-Tn", {0.62, 0.0, 0.0}));
  // The rungs of the ladder leaning on the wall (rungs at 0.27 m steps of height, x ~ 0.8-1.0).
  out.push_back(make("ladder_rung", "ladder", "G-Pr", {0.42, 0.0, 0.0}));
  region(out.back(), {0.6, -0.25, 0.6}, {1.3, 0.25, 1.5});
  // The boxes on the table, from its side (y = -0.4 edge, 0.3 m away), facing +y.
  out.push_back(make("box_lift", "table", "Lf", {0.1, -0.7, 0.0}, M_PI / 2));
  // The wall 0.55 m in front.
  out.push_back(make("wall_lean", "wall", "Ln", {0.45, 0.0, 0.0}));
  // The handrail of the staircase (y = 0.56, from 0.9 m high at x = 0.9), to the robot's left.
  out.push_back(make("handrail", "staircase", "G-Pr", {0.6, 0.15, 0.0}));
  region(out.back(), {0.6, 0.45, 0.7}, {1.6, 0.7, 1.4});
  return out;
}

std::vector<reachability::EndEffectorMap> hand_maps(const std::string& directory,
                                                    const std::shared_ptr<const robot::RobotModel>& model,
                                                    bool build_missing) {
  std::vector<reachability::EndEffectorMap> out;
  for (const char* hand : {"left_hand", "right_hand"}) {
    const std::string path = directory + "/" + hand + ".map";
    std::shared_ptr<reachability::StabilityMap> map;
    if (std::filesystem::exists(path)) {
      try {
        map = std::make_shared<reachability::StabilityMap>(reachability::StabilityMap::load(path));
        reachability::require_compatible(map->header(), model->description_hash(), model->name(), hand, path);
      } catch (const InvalidInput& e) {
        // A cache of maps (build_missing) rebuilds one it cannot use: of an older format, say.
        if (!build_missing) throw;
        log::get("pipeline")->warn("{}; building it again", e.what());
        map.reset();
      }
    }
    if (!map) {
      require_input(build_missing,
                    path +
                        ": no stability map; build it with `afford_reachability build-map --end-effector " +
                        hand + " --out " + path + "` (or run ./launch_scripts/run.sh once)");
      reachability::MapBuildParams p;
      p.end_effector = hand;
      reachability::apply_end_effector_defaults(p, "", "");
      std::filesystem::create_directories(directory);
      map = std::make_shared<reachability::StabilityMap>(reachability::MapBuilder(model, p).build());
      map->save(path);  // a .partial file renamed: a parallel reader sees all or nothing
    }
    out.push_back({hand, map, {"*"}});
  }
  return out;
}

Scenario builtin_scenario(const std::string& name) {
  std::string known;
  for (const auto& s : builtin_scenarios()) {
    if (s.name == name) return s;
    known += (known.empty() ? "" : ", ") + s.name;
  }
  throw InvalidInput("unknown scenario '" + name + "' (known: " + known + ")");
}

namespace {

// One candidate per action, its samples' poses and certainties; primitive ids are per frame, so
// only the first frame's (`primitives`, else none) are the obstacles' ids.
void add_candidates(const ah::Extraction& extraction, const std::vector<ah::Action>& actions,
                    const std::vector<domain::Primitive>* primitives,
                    std::vector<reachability::Candidate>& candidates,
                    std::vector<std::vector<double>>& certainties) {
  for (const auto& action : actions) {
    reachability::Candidate c;
    c.id = candidates.size() + 1;
    std::vector<double> certainty;
    for (const std::uint32_t i : action.samples) {
      const auto& a = extraction.affordances[i];
      c.samples.push_back({extraction.e1(a)});
      if (a.bimanual()) c.samples.back().push_back(extraction.e2(a));
      certainty.push_back(a.certainty);
    }
    c.end_effector_poses = c.samples.front();
    c.primitive = primitives ? (*primitives)[action.primitive].id : 0;
    c.label = extraction.labels[action.label];
    candidates.push_back(std::move(c));
    certainties.push_back(std::move(certainty));
  }
}

// The candidates reachability keeps at X_WB, as execution planning reads them off
// /afford/reachable: each at its most stable sample, with every sample's stability.
std::vector<execution_planning::ReachableHypothesis> reachable_hypotheses(
    const std::vector<reachability::EndEffectorMap>& maps,
    const std::vector<reachability::Candidate>& candidates,
    const std::vector<std::vector<double>>& certainties, const geometry::Pose3& X_WB) {
  const reachability::ReachabilityScorer scorer(maps, {});
  const auto scored = scorer.score(candidates, X_WB);
  const auto reach = [](const std::vector<reachability::EndEffectorScore>& scores) {
    std::vector<execution_planning::EndEffectorReach> out;
    for (const auto& s : scores) out.push_back({s.end_effector, s.stability, s.reachable});
    return out;
  };
  std::vector<execution_planning::ReachableHypothesis> out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!scored[i].reachable) continue;
    execution_planning::ReachableHypothesis h;
    h.id = candidates[i].id;
    h.end_effector_poses = candidates[i].samples[scored[i].best_sample];
    if (candidates[i].primitive != 0) h.primitive_ids = {candidates[i].primitive};
    h.beliefs = {{candidates[i].label, certainties[i].front(), 1.0}};
    h.stability = reach(scored[i].scores);
    for (std::size_t k = 0; k < candidates[i].samples.size(); ++k) {
      h.samples.push_back({candidates[i].samples[k], certainties[i][k], reach(scored[i].sample_scores[k])});
    }
    h.hotspot = scored[i].hotspot;
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace

PreparedScenario prepare(const Scenario& scenario, const std::vector<reachability::EndEffectorMap>& maps,
                         std::uint64_t first, int frames) {
  require_input(frames >= 1, "prepare: frames must be at least 1");
  const auto started = Clock::now();
  PreparedScenario out;
  out.scenario = scenario;
  scene_source::SceneSourceParams sp;
  sp.scene = scenario.scene;
  sp.seed = 1 + first;
  scene_source::FrameSource source(sp);
  perception::PerceptionParams pp;
  pp.up = {0, 0, 1};
  perception::PerceptionPipeline perceiver(pp);
  perception::PerceptionFrame perceived;
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  ah::ExtractionParams xp;
  xp.threshold = 0.5;  // the hierarchy node's default publication threshold
  const ah::Extractor extractor(hierarchy, ah::load_embodiment("armar3"), xp);
  ah::Extraction extraction;
  std::vector<ah::Action> actions;
  std::vector<reachability::Candidate> candidates;
  std::vector<std::vector<double>> certainties;  // per candidate, per sample
  for (int f = 0; f < frames; ++f) {
    const cloud::Cloud cloud = cloud::decode(source.frame(first + f).cloud);
    perceiver.process(cloud, std::nullopt, source.X_WC(), perceived);
    require_input(perceived.rejected.empty(),
                  scenario.name + ": perception rejected a frame: " + perceived.rejected);
    if (f == 0) {
      perception::OccupancyMap occupancy;
      occupancy.insert(cloud, source.X_WC());
      out.occupancy_id = perception::OccupancyMap::tree_type();
      out.occupancy_resolution = occupancy.resolution();
      out.occupancy = occupancy.serialize();
      out.primitives = perceived.primitives.size();
      for (const auto& p : perceived.primitives) out.obstacles.push_back(reach_planner::to_obstacle(p));
    }
    extractor.extract(perceived.primitives, extraction, {scenario.task.label});
    out.affordances += extraction.affordances.size();
    // As the hierarchy node publishes them: actions, each with its kept samples.
    ah::group_actions(extraction, ah::ActionParams{}, actions);
    add_candidates(extraction, actions, f == 0 ? &perceived.primitives : nullptr, candidates, certainties);
  }
  out.hypotheses = reachable_hypotheses(maps, candidates, certainties, scenario.X_WB);
  out.perceive_ms = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
  return out;
}

reach_planner::ObstacleScene obstacle_scene(const PreparedScenario& prepared,
                                            const reach_planner::EnvironmentParams& params) {
  reach_planner::ObstacleScene scene(prepared.obstacles, params);
  scene.set_occupancy(prepared.occupancy_id, prepared.occupancy_resolution, prepared.occupancy);
  return scene;
}

Outcome run(const PreparedScenario& prepared, const reach_planner::ReachPlanner& planner,
            const reach_planner::ObstacleScene& scene, const std::string& request_id, int max_attempts,
            const execution_planning::SelectionParams& selection) {
  Outcome out;
  std::vector<execution_planning::Tried> tried;
  execution_planning::Task task = prepared.scenario.task;
  task.request_id = request_id;
  for (int attempt = 1; attempt <= max_attempts; ++attempt) {
    out.selection =
        execution_planning::select(prepared.hypotheses, task, prepared.scenario.X_WB, selection, tried);
    if (out.selection.status != execution_planning::SelectionStatus::Selected) break;
    const auto& h = prepared.hypotheses[out.selection.index];
    tried.push_back(
        {out.selection.hypothesis_id,
         (h.samples.empty() ? h.end_effector_poses : h.samples[out.selection.sample].end_effector_poses)[0]
             .translation()});
    out.attempts = attempt;
    out.problem = reach_planner::ReachProblem{};
    out.problem.request_id = request_id + "#" + std::to_string(attempt);
    out.problem.affordance_label = task.label;
    for (const auto& t : out.selection.targets) {
      out.problem.targets.push_back({t.end_effector, t.pre_grasp.isometry(), t.grasp.isometry()});
    }
    out.problem.contact_primitive_ids = out.selection.contact_primitive_ids;
    out.result = planner.plan(out.problem, scene, prepared.scenario.X_WB.isometry());
    out.plan_ms += out.result.planning_time * 1000.0;
    if (out.result.status == reach_planner::PlanStatus::Success) break;
    char ms[32];
    std::snprintf(ms, sizeof(ms), " (%.0f ms)", out.result.planning_time * 1000.0);
    out.failed_attempts.push_back(std::string(reach_planner::to_string(out.result.status)) + ": " +
                                  out.result.reason + ms);
  }
  if (out.result.status != reach_planner::PlanStatus::Success && !out.failed_attempts.empty())
    out.failed_attempts.pop_back();
  return out;
}

}  // namespace afford::pipeline
