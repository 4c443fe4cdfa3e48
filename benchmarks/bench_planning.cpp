// Reach planning time per scenario and OMPL planner: RRTConnect, PRM, RRTstar,
// KPIECE1, and the collision checks per second behind it (checks/...). Each scenario is perceived
// once (5 frames, as afford_eval planning does); its selected hypothesis' request is then planned
// again and again. Counters: success (share of plans that succeeded), waypoints, ik_ms and
// transit_ms (means). Maps: build/maps of the source tree or $AFFORD_MAPS_DIR (run.sh builds
// them), else built there first (1 M samples per hand, about 20 s).
//   build/bin/bench_planning --benchmark_filter=RRTConnect
//   build/bin/bench_planning --benchmark_filter=checks
// AFFORD_BENCH_PLANS sets the plans per scenario and planner (default 10).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>

#include "afford/pipeline/scenarios.hpp"

namespace pl = afford::pipeline;
namespace ra = afford::reachability;
namespace rp = afford::reach_planner;

namespace {

std::shared_ptr<const afford::robot::RobotModel> model() {
  static const auto m = afford::robot::RobotModel::from_urdf_file(std::string(AFFORD_SOURCE_DIR) +
                                                                  "/robots/afford_humanoid.urdf");
  return m;
}

std::vector<ra::EndEffectorMap> maps() {
  const char* env = std::getenv("AFFORD_MAPS_DIR");
  return pl::hand_maps(env ? env : std::string(AFFORD_SOURCE_DIR) + "/build/maps", model(), true);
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

// Collision checks per second of one scenario's request, as its planner makes them (the
// request's moving links and contact, the robot grown by the environment's padding): on
// configurations drawn inside the limits of the planned joints (`random`: most collide, and a
// check ends at its first collision) and on the states along a planned path (`path`: all free, so
// every check runs in full). Counter `free`: the share of free configurations.
void checks(benchmark::State& state, std::size_t scenario, bool along_path) {
  const Prepared& p = prepared()[scenario];
  const rp::ReachPlanner planner(model(), {});
  const Eigen::Isometry3d X_WB = p.scenario.scenario.X_WB.isometry();
  const rp::ReachResult plan = planner.plan(p.problem, *p.scene, X_WB);
  if (plan.status != rp::PlanStatus::Success) {
    state.SkipWithError(("the request did not plan: " + plan.reason).c_str());
    return;
  }
  rp::CollisionChecker checker =
      planner.collision_checker(p.problem, *p.scene, X_WB, plan.start, p.scene->params().padding);
  std::vector<Eigen::VectorXd> states;
  std::mt19937_64 rng(7);
  if (along_path) {
    Eigen::VectorXd q, v;
    const double duration = plan.trajectory.duration();
    for (int k = 0; k <= 200; ++k) {
      rp::evaluate(plan.trajectory, duration * k / 200.0, q, v);
      Eigen::VectorXd full = plan.start;
      for (std::size_t j = 0; j < plan.joint_indices.size(); ++j) full(plan.joint_indices[j]) = q(j);
      states.push_back(full);
    }
  } else {
    for (int k = 0; k < 1000; ++k) {
      Eigen::VectorXd full = plan.start;
      for (int j : plan.joint_indices) {
        const auto& joint = model()->joints()[j];
        full(j) = std::uniform_real_distribution<double>(joint.lower, joint.upper)(rng);
      }
      states.push_back(full);
    }
  }
  std::size_t k = 0, free = 0, n = 0;
  for (auto _ : state) {
    free += checker.valid(states[k]);
    ++n;
    k = (k + 1) % states.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(n));
  state.counters["free"] = static_cast<double>(free) / std::max<std::size_t>(n, 1);
}

const int registered = [] {
  const auto scenarios = pl::builtin_scenarios();
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    for (const bool path : {false, true}) {
      benchmark::RegisterBenchmark(("checks/" + scenarios[i].name + (path ? "/path" : "/random")).c_str(),
                                   [i, path](benchmark::State& s) { checks(s, i, path); })
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (const char* planner : {"RRTConnect", "PRM", "RRTstar", "KPIECE1"}) {
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      benchmark::RegisterBenchmark(("plan/" + scenarios[i].name + "/" + planner).c_str(),
                                   [i, planner](benchmark::State& s) { plan(s, i, planner); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(std::getenv("AFFORD_BENCH_PLANS") ? std::atoi(std::getenv("AFFORD_BENCH_PLANS")) : 10);
    }
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
