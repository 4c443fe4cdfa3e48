// The end-to-end pipeline on each synthetic scene yields a plan for its natural task: perception,
// the hierarchy, reachability with freshly built stability maps, selection and the
// reach planner on the built-in scenarios, every plan re-checked densely (1 cm / 1 deg).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "afford/pipeline/scenarios.hpp"
#include "humanoid.hpp"
#include "test_support.hpp"

namespace pl = afford::pipeline;
namespace ra = afford::reachability;
namespace rp = afford::reach_planner;

namespace {

// The maps run.sh builds, built by the first test process and kept in the test temp directory
// for the others (ctest runs every case in a process of its own), in a directory named by the
// robot's description hash so another robot's are not reused.
std::vector<ra::EndEffectorMap> maps() {
  static std::vector<ra::EndEffectorMap> built;
  if (built.empty()) {
    const auto model = afford::test::humanoid();
    char name[64];
    std::snprintf(name, sizeof(name), "afford_scenario_maps_%016llx",
                  static_cast<unsigned long long>(model->description_hash()));
    built = pl::hand_maps(::testing::TempDir() + "/" + name, model, true);
  }
  return built;
}

class Scenario : public ::testing::TestWithParam<std::string> {};

}  // namespace

// The maps every scenario loads, built here once: ctest runs this case first (fixture
// Scenario.Maps), so the scenarios running in parallel do not each build them.
TEST(ScenarioMaps, BuiltOnceForEveryScenario) {
  const auto built = maps();
  ASSERT_EQ(built.size(), 2u);
  for (const auto& m : built) EXPECT_FALSE(m.map->stability_cells().empty()) << m.name;
}

TEST_P(Scenario, YieldsACollisionFreePlanForItsNaturalTask) {
  rp::ReachPlanner::seed_random_generators(1);
  const pl::Scenario scenario = pl::builtin_scenario(GetParam());
  const pl::PreparedScenario prepared = pl::prepare(scenario, maps());
  ASSERT_GT(prepared.primitives, 0u);
  ASSERT_FALSE(prepared.hypotheses.empty()) << "no reachable " << scenario.task.label << " hypothesis";
  const rp::ObstacleScene scene = pl::obstacle_scene(prepared);
  rp::ReachPlannerParams params;
  params.planning_time =
      5.0 * afford::test::kSlowdown;  // generous: CI's two cores are shared with other tests
  const rp::ReachPlanner planner(afford::test::humanoid(), params);
  const pl::Outcome outcome = pl::run(prepared, planner, scene, scenario.name);
  ASSERT_EQ(outcome.result.status, rp::PlanStatus::Success)
      << scenario.name << ": " << rp::to_string(outcome.result.status) << ": " << outcome.result.reason
      << outcome.selection.reason;
  EXPECT_FALSE(
      planner.verify(outcome.result, outcome.problem, scene, scenario.X_WB.isometry(), M_PI / 180.0, 0.01));
  // The trajectory ends with each hand on its target, turned only as the affordance allows: about
  // z for contacts (z kept), about x and half a turn about z for grasps (the line of x kept).
  const Eigen::VectorXd q = outcome.result.configuration(outcome.result.trajectory.positions.size() - 1);
  const auto& z_free = params.z_free_labels;
  const bool contact = std::find(z_free.begin(), z_free.end(), scenario.task.label) != z_free.end();
  for (const auto& t : outcome.problem.targets) {
    const Eigen::Isometry3d X = planner.tool_pose(t.end_effector, q, scenario.X_WB.isometry());
    EXPECT_LT((X.translation() - t.X_W_grasp.translation()).norm(), 2e-4) << t.end_effector;
    const int axis = contact ? 2 : 0;
    const double alignment = X.linear().col(axis).dot(t.X_W_grasp.linear().col(axis));
    EXPECT_GT(contact ? alignment : std::abs(alignment), std::cos(2e-3)) << t.end_effector;
  }
  if (scenario.name == "valve_turn") {
    // Both hands close on the rim (the scene's wheel: an 18 cm ring of 1.5 cm tube about the axis
    // x at y = 0, z = 1.2 m, its centre line at x = 1.05 m), not on the spokes or the hub: the
    // grasp point lies on the tube's surface, to within the fit's few millimetres, and the
    // hands' x axes are opposed.
    ASSERT_EQ(outcome.problem.targets.size(), 2u);
    for (const auto& t : outcome.problem.targets) {
      const Eigen::Vector3d g = t.X_W_grasp.translation();
      const double from_axis = std::hypot(g.y(), g.z() - 1.2);
      EXPECT_NEAR(std::hypot(from_axis - 0.18, g.x() - 1.05), 0.015, 0.006)
          << t.end_effector << " at " << g.transpose() << ", " << from_axis << " m from the axis";
    }
    const double opposed = outcome.problem.targets[0].X_W_grasp.linear().col(0).dot(
        outcome.problem.targets[1].X_W_grasp.linear().col(0));
    EXPECT_LT(opposed, -std::cos(M_PI / 8)) << "the hands' x axes are not opposed";
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, Scenario,
                         ::testing::Values("valve_turn", "ladder_rung", "box_lift", "wall_lean", "handrail"),
                         [](const auto& info) { return info.param; });
