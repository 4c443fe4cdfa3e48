// Reach planning time per scenario and OMPL planner (issue 7 item 6): RRTConnect, PRM, RRTstar,
// KPIECE1. Each scenario is perceived
// once (5 frames, as afford_eval planning does); its selected hypothesis' request is then planned
// again and again. Counters: success (share of plans that succeeded), waypoints, ik_ms and
// transit_ms (means). Maps: build/maps of the source tree or $AFFORD_MAPS_DIR (run.sh builds
// them), else built here (1 M samples per hand, about 20 s).
//   build/bin/bench_planning --benchmark_filter=RRTConnect
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "afford/pipeline/scenarios.hpp"
#include "afford/reachability/map_builder.hpp"

namespace pl = afford::pipeline;
namespace ra = afford::reachability;
namespace rp = afford::reach_planner;

namespace {

std::shared_ptr<const afford::robot::RobotModel> model() {
  static const auto m = afford::robot::RobotModel::from_urdf_file(std::string(AFFORD_SOURCE_DIR) + "/robots/afford_humanoid.urdf");
  return m;
}

std::vector<ra::EndEffectorMap> maps() {
  const char* env = std::getenv("AFFORD_MAPS_DIR");
  const std::string dir = env ? env : std::string(AFFORD_SOURCE_DIR) + "/build/maps";
  std::vector<ra::EndEffectorMap> out;
  for (const char* hand : {"left_hand", "right_hand"}) {
    const std::string path = dir + "/" + hand + ".map";
    std::shared_ptr<ra::StabilityMap> map;
    if (std::filesystem::exists(path)) {
      map = std::make_shared<ra::StabilityMap>(ra::StabilityMap::load(path));
    } else {
      ra::MapBuildParams p;
      p.end_effector = hand;
      p.tip_link = std::string(hand) == "left_hand" ? "l_hand_tcp" : "r_hand_tcp";
      map = std::make_shared<ra::StabilityMap>(ra::MapBuilder(model(), p).build());
    }
    out.push_back({hand, map, {"*"}});
  }
  return out;
}

struct Prepared {
  pl::PreparedScenario scenario;
  rp::ReachProblem problem;  // the request of the hypothesis execution planning selects
  std::shared_ptr<rp::ObstacleScene> scene;
};

const std::vector<Prepared>& prepared() {
  static const std::vector<Prepared> all = [] {
    std::vector<Prepared> out;
    const auto m = maps();
    rp::ReachPlanner::seed_random_generators(1);
    const rp::ReachPlanner planner(model(), {});
    for (const auto& s : pl::builtin_scenarios()) {
      Prepared p;
      p.scenario = pl::prepare(s, m);
      p.scene = std::make_shared<rp::ObstacleScene>(pl::obstacle_scene(p.scenario));
      p.problem = pl::run(p.scenario, planner, *p.scene, s.name).problem;
      out.push_back(std::move(p));
    }
    return out;
  }();
  return all;
}

void plan(benchmark::State& state, std::size_t scenario, const std::string& planner_name) {
  const Prepared& p = prepared()[scenario];
  rp::ReachPlannerParams params;
  params.planner = planner_name;
  const rp::ReachPlanner planner(model(), params);
  double successes = 0, waypoints = 0, ik = 0, transit = 0, n = 0;
  for (auto _ : state) {
    const rp::ReachResult r = planner.plan(p.problem, *p.scene, p.scenario.scenario.X_WB.isometry());
    benchmark::DoNotOptimize(r.status);
    ++n;
    successes += r.status == rp::PlanStatus::Success;
    waypoints += r.trajectory.positions.size();
    ik += r.ik_time * 1e3;
    transit += r.transit_time * 1e3;
  }
  state.counters["success"] = successes / n;
  state.counters["waypoints"] = waypoints / n;
  state.counters["ik_ms"] = ik / n;
  state.counters["transit_ms"] = transit / n;
}

const int registered = [] {
  const auto scenarios = pl::builtin_scenarios();
  for (const char* planner : {"RRTConnect", "PRM", "RRTstar", "KPIECE1"}) {
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      benchmark::RegisterBenchmark(("plan/" + scenarios[i].name + "/" + planner).c_str(),
                                   [i, planner](benchmark::State& s) { plan(s, i, planner); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(10);
    }
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
