// Inverse kinematics of each hand chain on random reachable poses: poses from configurations
// drawn uniformly inside the joint limits (forward kinematics), each solved from the neutral
// configuration with a 5 ms budget, by three searches of KinematicChain::solve_inverse_kinematics:
//   race     the bounded Levenberg-Marquardt solver and KDL's LMA taking turns, restarts inside
//            the limits (what the planner uses)
//   bounded  the bounded solver alone, with restarts
//   kdl      KDL's LMA alone, with restarts (a solution outside the limits does not count)
// A solution counts when the chain's own forward kinematics puts the tip within the tolerances
// (0.1 mm, 1 mrad) and the model's limits hold. Counters: success (share of poses), median_ms,
// mean_ms, p99_ms (time per pose, failures included at their full budget), attempts (mean),
// by_kdl (share of the race's solutions KDL found).
//   build/bin/bench_ik                     10 000 poses per chain (AFFORD_IK_POSES to change)
//   build/bin/bench_ik --benchmark_filter=race
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "afford/robot/kinematic_chain.hpp"
#include "afford/robot/robot_model.hpp"

namespace rb = afford::robot;

namespace {

std::shared_ptr<const rb::RobotModel> model() {
  static const auto m =
      rb::RobotModel::from_urdf_file(std::string(AFFORD_SOURCE_DIR) + "/robots/afford_humanoid.urdf");
  return m;
}

int pose_count() {
  const char* env = std::getenv("AFFORD_IK_POSES");
  return env ? std::max(1, std::atoi(env)) : 10000;
}

void solve(benchmark::State& state, const std::string& base, const std::string& tip,
           rb::InverseKinematicsSearch search) {
  const auto m = model();
  rb::KinematicChain chain(m, base, tip);
  const rb::InverseKinematicsParams params;
  // The same poses for every search of a chain.
  std::mt19937_64 pose_rng(7);
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> goals;
  Eigen::VectorXd q = m->neutral_configuration();
  for (int i = 0; i < pose_count(); ++i) {
    for (int j : chain.joint_indices()) {
      q[j] = std::uniform_real_distribution<double>(m->joints()[j].lower, m->joints()[j].upper)(pose_rng);
    }
    goals.push_back(chain.pose(q));
  }
  std::vector<double> ms;
  double successes = 0, attempts = 0, by_kdl = 0;
  for (auto _ : state) {
    std::mt19937_64 rng(11);
    ms.clear();
    successes = attempts = by_kdl = 0;
    for (const auto& goal : goals) {
      Eigen::VectorXd solution = m->neutral_configuration();
      const rb::InverseKinematicsOutcome out =
          chain.solve_inverse_kinematics(goal, solution, rng, params, search);
      ms.push_back(out.seconds * 1e3);
      attempts += out.attempts;
      if (!out.success) continue;
      const Eigen::Isometry3d X = chain.pose(solution);
      const double position = (X.translation() - goal.translation()).norm();
      const double angle = Eigen::AngleAxisd(Eigen::Matrix3d(goal.linear() * X.linear().transpose())).angle();
      if (position <= params.position_tolerance && angle <= params.orientation_tolerance &&
          m->within_limits(solution)) {
        successes += 1;
        by_kdl += out.by_kdl ? 1 : 0;
      }
    }
  }
  const double n = static_cast<double>(goals.size());
  std::sort(ms.begin(), ms.end());
  double mean = 0;
  for (double v : ms) mean += v / n;
  state.counters["success"] = successes / n;
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["mean_ms"] = mean;
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * n))];
  state.counters["attempts"] = attempts / n;
  state.counters["by_kdl"] = successes > 0 ? by_kdl / successes : 0.0;
  state.counters["poses"] = n;
}

struct Chain {
  const char* base;
  const char* tip;
};

const int registered = [] {
  // The single-arm chains start at the pelvis (torso and arm, 9 joints); the bimanual chains at
  // the torso (the arm's 7).
  for (const Chain c : {Chain{"pelvis", "l_hand_tcp"}, Chain{"pelvis", "r_hand_tcp"},
                        Chain{"torso", "l_hand_tcp"}, Chain{"torso", "r_hand_tcp"}}) {
    const std::string name = std::string("IK/") + c.base + "-" + c.tip + "/";
    rb::InverseKinematicsSearch race, bounded, kdl;
    bounded.kdl = false;
    kdl.bounded = false;
    const std::string base = c.base, tip = c.tip;
    benchmark::RegisterBenchmark((name + "race").c_str(),
                                 [=](benchmark::State& s) { solve(s, base, tip, race); })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((name + "bounded").c_str(),
                                 [=](benchmark::State& s) { solve(s, base, tip, bounded); })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((name + "kdl").c_str(),
                                 [=](benchmark::State& s) { solve(s, base, tip, kdl); })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
