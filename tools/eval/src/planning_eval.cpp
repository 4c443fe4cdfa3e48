#include "planning_eval.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/pipeline/scenarios.hpp"
#include "afford/robot/robot_model.hpp"

namespace afford::eval {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(at);
  return i + 1 < v.size() ? v[i] + (at - i) * (v[i + 1] - v[i]) : v.back();
}

}  // namespace

// Start configurations: the ready one, then the arms moved (deterministically) around it.
std::vector<Eigen::VectorXd> start_configurations(const reach_planner::ReachPlanner& planner, int count) {
  const auto& m = planner.model();
  std::vector<Eigen::VectorXd> out{planner.current_configuration()};
  const std::vector<std::vector<std::pair<const char*, double>>> moves{
      {{"l_shoulder_pitch", 0.25}, {"r_shoulder_pitch", 0.25}, {"l_elbow", -0.3}, {"r_elbow", -0.3}},
      {{"l_shoulder_roll", 0.2}, {"r_shoulder_roll", -0.2}, {"torso_yaw", 0.2}, {"l_elbow", -0.2}},
      {{"l_shoulder_yaw", 0.4}, {"r_shoulder_yaw", -0.4}, {"torso_pitch", 0.1}, {"r_elbow", -0.3}}};
  for (int k = 0; k + 1 < count && k < static_cast<int>(moves.size()); ++k) {
    Eigen::VectorXd q = out.front();
    for (const auto& [joint, delta] : moves[k]) q(m.joint_index(joint)) += delta;
    out.push_back(m.clamp(q));
  }
  return out;
}

namespace {

struct Run {
  std::string scenario;
  bool success = false, collision_free = false, bimanual = false;
  double plan_ms = 0.0;
};

// What a run did, for its line: the plan's timing and its dense re-check, or why it failed
// (the targets' axes, and the selection's or the planner's reason).
std::string run_detail(const pipeline::Outcome& outcome, const std::optional<std::string>& collision,
                       bool success) {
  std::string detail;
  if (success) {
    char timing[128];
    std::snprintf(timing, sizeof(timing), "ik %.0f ms, transit %.0f ms, %llu checks; ",
                  outcome.result.ik_time * 1e3, outcome.result.transit_time * 1e3,
                  static_cast<unsigned long long>(outcome.result.collision_checks));
    detail = timing + std::to_string(outcome.result.trajectory.positions.size()) + " waypoints, " +
             std::to_string(outcome.result.trajectory.duration()).substr(0, 4) + " s" +
             (collision ? ", DENSE RE-CHECK FAILED: " + *collision : ", dense re-check clean");
    for (const auto& f : outcome.failed_attempts) detail += "; before: " + f;
    return detail;
  }
  for (const auto& t : outcome.problem.targets) {
    const Eigen::Matrix3d R = t.X_W_grasp.linear();
    char axes[160];
    std::snprintf(axes, sizeof(axes), "[%s grasp x (%.2f %.2f %.2f) z (%.2f %.2f %.2f)] ",
                  t.end_effector.c_str(), R(0, 0), R(1, 0), R(2, 0), R(0, 2), R(1, 2), R(2, 2));
    detail += axes;
  }
  detail += outcome.attempts == 0
                ? outcome.selection.reason
                : std::string(reach_planner::to_string(outcome.result.status)) + ": " + outcome.result.reason;
  return detail;
}

// The figures over every run, as one JSON line.
nlohmann::json summary(const std::vector<Run>& runs, const std::string& planner_name) {
  std::vector<double> all, single, both;
  std::size_t successes = 0, clean = 0;
  std::map<std::string, std::pair<int, int>> per;
  for (const auto& r : runs) {
    all.push_back(r.plan_ms);
    (r.bimanual ? both : single).push_back(r.plan_ms);
    successes += r.success;
    clean += r.success && r.collision_free;
    per[r.scenario].first += r.success;
    per[r.scenario].second += 1;
  }
  nlohmann::json out;
  out["success_rate"] = double(successes) / runs.size();
  out["collision_free_rate"] = successes ? double(clean) / successes : 1.0;
  out["plan_ms_median"] = percentile(all, 0.5);
  out["plan_ms_p95"] = percentile(all, 0.95);
  out["single_arm_plan_ms_median"] = percentile(single, 0.5);
  out["bimanual_plan_ms_median"] = percentile(both, 0.5);
  out["runs"] = runs.size();
  out["planner"] = planner_name;
  for (const auto& [name, n] : per) out["success_" + name] = double(n.first) / n.second;
  return out;
}

}  // namespace

int evaluate_planning_scenarios(const PlanningEvalOptions& o) {
  const std::string dir = o.maps_dir.empty() ? std::string(AFFORD_SOURCE_DIR) + "/build/maps" : o.maps_dir;
  const auto model =
      robot::RobotModel::from_urdf_file(std::string(AFFORD_SOURCE_DIR) + "/robots/afford_humanoid.urdf");
  const std::vector<reachability::EndEffectorMap> maps = pipeline::hand_maps(dir, model, false);
  reach_planner::ReachPlanner::seed_random_generators(1);
  reach_planner::ReachPlannerParams params;
  params.planner = o.planner;
  params.planning_time = o.planning_time;
  std::vector<Run> runs;
  for (auto scenario : pipeline::builtin_scenarios()) {
    if (!o.only.empty() && scenario.name != o.only) continue;
    if (!o.base_pose.empty()) scenario.X_WB = geometry::pose_from_vector(o.base_pose, "--base-pose");
    for (int seed = 0; seed < o.seeds; ++seed) {
      const pipeline::PreparedScenario prepared =
          pipeline::prepare(scenario, maps, static_cast<std::uint64_t>(seed) * o.frames, o.frames);
      const reach_planner::ObstacleScene scene = pipeline::obstacle_scene(prepared, params.environment);
      params.seed = 1 + seed;
      reach_planner::ReachPlanner planner(model, params);
      const auto starts = start_configurations(planner, o.starts);
      for (std::size_t s = 0; s < starts.size(); ++s) {
        planner.set_current_configuration(starts[s]);
        const std::string id = scenario.name + "-" + std::to_string(seed) + "-" + std::to_string(s);
        const pipeline::Outcome outcome = pipeline::run(prepared, planner, scene, id);
        Run r;
        r.scenario = scenario.name;
        r.bimanual = execution_planning::is_bimanual(scenario.task.label);
        r.plan_ms = outcome.plan_ms;
        r.success = outcome.result.status == reach_planner::PlanStatus::Success && outcome.attempts > 0;
        const std::optional<std::string> collision =
            r.success ? planner.verify(outcome.result, outcome.problem, scene, scenario.X_WB.isometry(),
                                       M_PI / 180.0, 0.01)
                      : std::nullopt;
        r.collision_free = r.success && !collision;
        std::printf(
            "%-12s frame %d start %zu: %zu primitives, %zu %s affordances, %zu reachable; %s after %d "
            "attempt(s) "
            "in %.1f ms; %s\n",
            scenario.name.c_str(), seed, s, prepared.primitives, prepared.affordances,
            scenario.task.label.c_str(), prepared.hypotheses.size(), r.success ? "planned" : "FAILED",
            outcome.attempts, r.plan_ms, run_detail(outcome, collision, r.success).c_str());
        std::fflush(stdout);
        runs.push_back(r);
      }
    }
  }
  require_input(!runs.empty(), "no scenario named '" + o.only + "'");
  std::printf("%s\n", summary(runs, o.planner).dump().c_str());
  return 0;
}

}  // namespace afford::eval
