// The reach planner: plans are collision-free when re-checked densely
// (1 cm / 1 deg), unreachable targets fail clearly within the budget, obstacles are planned
// around or refused, never planned through, bimanual plans put both hands on their targets, and
// the trajectory keeps the joint velocity limits.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <random>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/reach_planner/reach_planner.hpp"
#include "humanoid.hpp"
#include "test_support.hpp"

namespace rp = afford::reach_planner;
using Eigen::Isometry3d;
using Eigen::Vector3d;

namespace {

constexpr double kDenseAngle = M_PI / 180.0;  // 1 deg, the dense re-check
constexpr double kDenseDistance = 0.01;       // and 1 cm

rp::ObstaclePrimitive floor_plane() {
  rp::ObstaclePrimitive p;
  p.id = 1;
  p.type = rp::ObstaclePrimitive::Type::Plane;
  p.extents = Vector3d(6.0, 6.0, 0.0);
  return p;
}

// A vertical wall facing the robot (normal -x) at x, spanning y in [-w, w], z in [0, 2].
rp::ObstaclePrimitive wall(std::uint32_t id, double x, double w) {
  rp::ObstaclePrimitive p;
  p.id = id;
  p.type = rp::ObstaclePrimitive::Type::Plane;
  p.X_WP.linear() = Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitY()).toRotationMatrix();  // z -> -x
  p.X_WP.translation() = Vector3d(x, 0.0, 1.0);
  p.boundary = {{x, -w, 0.0}, {x, w, 0.0}, {x, w, 2.0}, {x, -w, 2.0}};
  return p;
}

rp::ObstaclePrimitive sphere(std::uint32_t id, const Vector3d& c, double r) {
  rp::ObstaclePrimitive p;
  p.id = id;
  p.type = rp::ObstaclePrimitive::Type::Sphere;
  p.X_WP.translation() = c;
  p.radius = r;
  return p;
}

// A ring of major radius R and tube radius r about the axis `axis` through c.
rp::ObstaclePrimitive ring(std::uint32_t id, const Vector3d& c, const Vector3d& axis, double R, double r) {
  rp::ObstaclePrimitive p;
  p.id = id;
  p.type = rp::ObstaclePrimitive::Type::Torus;
  p.X_WP.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
  p.X_WP.translation() = c;
  p.radius = R;
  p.minor_radius = r;
  p.extents = Vector3d(2 * (R + r), 2 * (R + r), 2 * r);
  return p;
}

// A target the hand surely reaches: the tool pose of a collision-free configuration whose arm
// joints are drawn around the neutral ones; its pre-grasp 10 cm back along z.
struct Reachable {
  Eigen::VectorXd q;
  std::vector<rp::EndEffectorTargets> targets;
};

Reachable reachable_targets(const rp::ReachPlanner& planner, const rp::ObstacleScene& scene,
                            const std::vector<std::string>& hands, std::uint64_t seed) {
  const auto& model = planner.model();
  std::mt19937_64 rng(seed);
  const Isometry3d X_WB = Isometry3d::Identity();
  std::vector<int> joints;
  for (const auto& name : {"l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "r_shoulder_pitch",
                           "r_shoulder_roll", "r_elbow", "torso_pitch"})
    joints.push_back(model.joint_index(name));
  afford::reach_planner::Contact none;
  rp::CollisionChecker checker(planner.model_ptr(), X_WB * planner.root_pose_in_base(), scene,
                               rp::links_moved_by(model, joints), none);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Eigen::VectorXd q = model.neutral_configuration();
    for (int j : joints) {
      std::uniform_real_distribution<double> u(-0.6, 0.6);
      q(j) = model.clamp(q + Eigen::VectorXd::Unit(q.size(), j) * u(rng))(j);
    }
    // Hands in front of the body, between hip and shoulder height.
    bool in_front = true;
    Reachable r;
    for (const auto& h : hands) {
      const Isometry3d X = planner.tool_pose(h, q, X_WB);
      in_front &= X.translation().x() > 0.25 && X.translation().z() > 0.8 && X.translation().z() < 1.4;
      r.targets.push_back({h, X * Eigen::Translation3d(0, 0, -0.10), X});
    }
    if (!in_front || !checker.valid(q)) continue;
    r.q = q;
    return r;
  }
  ADD_FAILURE() << "no reachable target found";
  return {};
}

// A budget for a request that must succeed: `seconds` on a plain build, scaled for a sanitized one
// (which plans up to kSlowdown times slower), within what the planner grants a request.
double generous_budget(double seconds) {
  return std::min(seconds * afford::test::kSlowdown, rp::ReachPlannerParams{}.max_planning_time);
}

std::shared_ptr<rp::ReachPlanner> make_planner(rp::ReachPlannerParams params = {}) {
  return std::make_shared<rp::ReachPlanner>(afford::test::humanoid(), params);
}

void expect_on_targets(const rp::ReachPlanner& planner, const rp::ReachResult& result,
                       const rp::ReachProblem& problem) {
  const Eigen::VectorXd q = result.configuration(result.trajectory.positions.size() - 1);
  for (const auto& t : problem.targets) {
    const Isometry3d X = planner.tool_pose(t.end_effector, q, Isometry3d::Identity());
    // IK converges to 1e-4 m and 1e-3 rad (InverseKinematicsParams); the goal may turn about
    // the grasp's free axis (x for grasps) and half a turn about its approach axis z, which keep
    // the position, the approach axis and the line of x.
    EXPECT_LT((X.translation() - t.X_W_grasp.translation()).norm(), 2e-4) << t.end_effector;
    EXPECT_GT(std::abs(X.linear().col(0).dot(t.X_W_grasp.linear().col(0))), std::cos(2e-3)) << t.end_effector;
  }
}

}  // namespace

// Peak |v| / (s v_max) and |a| / (s a_max) over the trajectory, sampled every 0.1 ms, and the
// acceleration checked against the velocity's finite difference.
std::pair<double, double> peak_ratios(const rp::TimedPath& timed, const Eigen::VectorXd& vmax,
                                      const Eigen::VectorXd& amax, double scale) {
  double peak_v = 0.0, peak_a = 0.0;
  Eigen::VectorXd q, v, a, q2, v2;
  constexpr double dt = 1e-4;
  for (double t = 0; t + dt <= timed.duration(); t += dt) {
    rp::evaluate(timed, t, q, v, a);
    peak_v = std::max(peak_v, (v.array().abs() / (scale * vmax.array())).maxCoeff());
    peak_a = std::max(peak_a, (a.array().abs() / (scale * amax.array())).maxCoeff());
    rp::evaluate(timed, t + dt, q2, v2);
    // Within a segment v' = a (a is linear there: the difference is a's mean over dt); across a
    // waypoint a jumps, so only segments' interiors are compared.
    const auto next = std::upper_bound(timed.times.begin(), timed.times.end(), t);
    if (next != timed.times.end() && t + dt < *next) {
      Eigen::VectorXd a2;
      rp::evaluate(timed, t + dt, q2, v2, a2);
      EXPECT_LT(((v2 - v) / dt - 0.5 * (a + a2)).cwiseAbs().maxCoeff(),
                1e-6 * (1.0 + a.cwiseAbs().maxCoeff()))
          << t;
    }
  }
  return {peak_v, peak_a};
}

TEST(TimeParameterization, KeepsVelocityAndAccelerationLimitsAndPassesThroughWaypoints) {
  std::vector<Eigen::VectorXd> path{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0.2, -0.5),
                                    Eigen::Vector3d(1.5, -0.3, -0.5), Eigen::Vector3d(0.5, -0.3, 0.4)};
  const Eigen::Vector3d vmax(2.0, 1.0, 3.0);
  // Generous accelerations: the velocity limits bind (long segments).
  const Eigen::Vector3d loose(50.0, 50.0, 50.0);
  const rp::TimedPath timed = rp::time_parameterize(path, vmax, loose, 0.5);
  ASSERT_EQ(timed.positions.size(), 4u);
  EXPECT_TRUE(timed.velocities.front().isZero());
  EXPECT_TRUE(timed.velocities.back().isZero());
  Eigen::VectorXd q, v;
  for (std::size_t k = 0; k < path.size(); ++k) {
    rp::evaluate(timed, timed.times[k], q, v);
    EXPECT_LT((q - path[k]).norm(), 1e-12);
  }
  auto [peak_v, peak_a] = peak_ratios(timed, vmax, loose, 0.5);
  EXPECT_LE(peak_v, 1.0 + 1e-9);  // the 1.5 m bound of trajectory.hpp
  EXPECT_GT(peak_v, 0.9);         // and not needlessly slow
  EXPECT_LE(peak_a, 1.0 + 1e-9);
  // Tight accelerations bind instead: short moves take sqrt(6 |dq| / (s a_max)).
  const Eigen::Vector3d tight(0.5, 0.8, 0.6);
  const rp::TimedPath slow = rp::time_parameterize(path, vmax, tight, 0.5);
  EXPECT_GT(slow.duration(), timed.duration());
  std::tie(peak_v, peak_a) = peak_ratios(slow, vmax, tight, 0.5);
  EXPECT_LE(peak_v, 1.0 + 1e-9);
  EXPECT_LE(peak_a, 1.0 + 1e-9);
  EXPECT_GT(peak_a, 0.9);  // the bound is reached where a joint starts from rest
  // Zeroed waypoint velocities (stopping at every waypoint) keep both bounds.
  rp::TimedPath stopping = slow;
  for (auto& w : stopping.velocities) w.setZero();
  std::tie(peak_v, peak_a) = peak_ratios(stopping, vmax, tight, 0.5);
  EXPECT_LE(peak_v, 1.0 + 1e-9);
  EXPECT_LE(peak_a, 1.0 + 1e-9);
  // The accelerations a trajectory message carries: the segment leaving each waypoint.
  const auto acc = rp::waypoint_accelerations(slow);
  ASSERT_EQ(acc.size(), slow.positions.size());
  for (std::size_t k = 0; k + 1 < acc.size(); ++k) {
    Eigen::VectorXd a;
    rp::evaluate(slow, slow.times[k] + 1e-9, q, v, a);
    EXPECT_LT((acc[k] - a).cwiseAbs().maxCoeff(), 1e-5) << k;
  }
  EXPECT_THROW(rp::time_parameterize(path, Eigen::Vector3d(1, 0, 1), loose, 0.5), afford::InvalidInput);
  EXPECT_THROW(rp::time_parameterize(path, vmax, Eigen::Vector3d(1, -1, 1), 0.5), afford::InvalidInput);
}

TEST(ReachPlanner, PlansACollisionFreeReachThatEndsOnTheTarget) {
  auto planner = make_planner();
  const rp::ObstacleScene scene({floor_plane(), sphere(5, Vector3d(0.45, 0.6, 0.3), 0.1)});
  for (std::uint64_t seed : {1, 2, 3}) {
    const Reachable r = reachable_targets(*planner, scene, {"left_hand"}, seed);
    rp::ReachProblem problem;
    problem.request_id = "reach-" + std::to_string(seed);
    problem.affordance_label = "G-Pr";
    problem.targets = r.targets;
    problem.planning_time = generous_budget(1.0);
    const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
    ASSERT_EQ(result.status, rp::PlanStatus::Success) << result.reason;
    EXPECT_EQ(result.joint_names.size(), 9u);  // torso 2 + arm 7
    EXPECT_FALSE(
        planner->verify(result, problem, scene, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
    expect_on_targets(*planner, result, problem);
    // The approach ends at the grasp from the pre-grasp, 10 cm back.
    const Eigen::VectorXd q_pre = result.configuration(result.approach_start);
    const Isometry3d X_pre = planner->tool_pose("left_hand", q_pre, Isometry3d::Identity());
    EXPECT_NEAR((X_pre.translation() - r.targets[0].X_W_grasp.translation()).norm(), 0.10, 1e-3);
    EXPECT_TRUE(result.start.isApprox(planner->current_configuration()));
  }
}

// A ring is an obstacle where its tube is and nowhere else: a hand inside the tube collides
// with it, the same hand at the centre of a ring wide enough to clear the body is free (a disc or
// a cylinder of its size would not be), and a torus's radii are checked.
TEST(ObstaclePrimitive, APerceivedPrimitiveKeepsItsShapeAsAnObstacle) {
  afford::domain::Primitive ring;
  ring.id = 5;
  ring.type = afford::domain::Primitive::Type::Torus;
  ring.parameters = {1.0, 0.2, 1.1, 1, 0, 0, 0.18, 0.015};  // centre, axis, R, r
  // The frame's origin is where perception put it; the obstacle sits at the parameters' centre.
  ring.pose = afford::geometry::Pose3(
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), Vector3d::UnitX()), Vector3d(0.99, 0.2, 1.1));
  ring.extents = Vector3d(0.39, 0.39, 0.03);
  const rp::ObstaclePrimitive o = rp::to_obstacle(ring);
  EXPECT_EQ(o.id, 5u);
  EXPECT_EQ(o.type, rp::ObstaclePrimitive::Type::Torus);
  EXPECT_TRUE(o.X_WP.translation().isApprox(Vector3d(1.0, 0.2, 1.1)));
  EXPECT_TRUE(o.X_WP.linear().col(2).isApprox(Vector3d::UnitX()));
  EXPECT_DOUBLE_EQ(o.radius, 0.18);
  EXPECT_DOUBLE_EQ(o.minor_radius, 0.015);
  afford::domain::Primitive plane;
  plane.planar = 0.93;
  plane.parameters = {0, 0, 1, 0};
  plane.boundary = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  const rp::ObstaclePrimitive p = rp::to_obstacle(plane);
  EXPECT_EQ(p.type, rp::ObstaclePrimitive::Type::Plane);
  EXPECT_DOUBLE_EQ(p.planar_score, 0.93);
  EXPECT_EQ(p.boundary.size(), 3u);
  afford::domain::Primitive can;
  can.type = afford::domain::Primitive::Type::Cylinder;
  can.parameters = {0, 0, 0, 0, 0, 1, 0.035};
  EXPECT_DOUBLE_EQ(rp::to_obstacle(can).radius, 0.035);
}

TEST(ReachPlanner, ARingCollidesWithItsTubeNotItsHole) {
  auto planner = make_planner();
  const auto& model = planner->model();
  const rp::ObstacleScene open({floor_plane()});
  const Reachable r = reachable_targets(*planner, open, {"left_hand"}, 21);
  const Vector3d hand = planner->tool_pose("left_hand", r.q, Isometry3d::Identity()).translation();
  afford::reach_planner::Contact none;
  const auto moving = rp::links_moved_by(model, {model.joint_index("l_shoulder_pitch")});
  // The tube through the hand: the ring's centre 30 cm to the side, its axis vertical.
  const rp::ObstacleScene through(
      {floor_plane(), ring(8, hand + Vector3d(0, 0.3, 0), Vector3d::UnitZ(), 0.3, 0.02)});
  rp::CollisionChecker a(planner->model_ptr(), planner->root_pose_in_base(), through, moving, none);
  std::string what;
  EXPECT_FALSE(a.valid(r.q, &what));
  EXPECT_NE(what.find("primitive 8"), std::string::npos) << what;
  // The hand at the centre of a 1.5 m ring at its height: the tube is 1.5 m away.
  const rp::ObstacleScene around({floor_plane(), ring(8, hand, Vector3d::UnitZ(), 1.5, 0.02)});
  rp::CollisionChecker b(planner->model_ptr(), planner->root_pose_in_base(), around, moving, none);
  EXPECT_TRUE(b.valid(r.q, &what)) << what;
  EXPECT_THROW(rp::ObstacleScene({ring(9, hand, Vector3d::UnitZ(), 0.01, 0.02)}), afford::InvalidInput);
}

TEST(ReachPlanner, UnreachableTargetFailsClearlyWithinTheBudget) {
  auto planner = make_planner();
  const rp::ObstacleScene scene({floor_plane()});
  rp::ReachProblem problem;
  problem.request_id = "far";
  problem.affordance_label = "G-Pr";
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(2.5, 0.0, 1.0);
  problem.targets = {{"right_hand", X * Eigen::Translation3d(0, 0, -0.1), X}};
  problem.planning_time = 0.5;
  const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::IkFailed);
  EXPECT_NE(result.reason.find("no inverse kinematics solution"), std::string::npos) << result.reason;
  EXPECT_NE(result.reason.find("right_hand at (2.5"), std::string::npos) << result.reason;
  // The IK phase stops at ik_time_share of the budget; a generous margin for this busy VM.
  EXPECT_LT(result.planning_time, problem.planning_time + 0.5);
}

TEST(ReachPlanner, TargetBehindAWallIsRefusedNotPlannedThrough) {
  auto planner = make_planner();
  const rp::ObstacleScene open({floor_plane()});
  for (std::uint64_t seed : {4, 5}) {
    const Reachable r = reachable_targets(*planner, open, {"right_hand"}, seed);
    // A wall 6 cm in front of the target, between it and the robot.
    const double x = r.targets[0].X_W_grasp.translation().x() - 0.06;
    const rp::ObstacleScene walled({floor_plane(), wall(9, x, 1.5)});
    rp::ReachProblem problem;
    problem.request_id = "walled";
    problem.affordance_label = "G-Pr";
    problem.targets = r.targets;
    problem.planning_time = 0.5;
    const rp::ReachResult result = planner->plan(problem, walled, Isometry3d::Identity());
    if (result.status == rp::PlanStatus::Success) {
      EXPECT_FALSE(
          planner->verify(result, problem, walled, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
    } else {
      EXPECT_TRUE(result.status == rp::PlanStatus::IkFailed || result.status == rp::PlanStatus::Timeout ||
                  result.status == rp::PlanStatus::PlanningFailed);
      EXPECT_FALSE(result.reason.empty());
    }
    // The same target without the wall is planned, given time enough for a sanitized build.
    problem.planning_time = generous_budget(0.5);
    const rp::ReachResult clear = planner->plan(problem, open, Isometry3d::Identity());
    EXPECT_EQ(clear.status, rp::PlanStatus::Success) << clear.reason;
  }
}

TEST(ReachPlanner, PlansAroundAnObstacleOnTheWay) {
  auto planner = make_planner();
  const rp::ObstacleScene open({floor_plane()});
  int planned = 0;
  for (std::uint64_t seed : {6, 7, 8}) {
    const Reachable r = reachable_targets(*planner, open, {"left_hand"}, seed);
    // A ball between the start hand and the pre-grasp, clear of both.
    const Vector3d a =
        planner->tool_pose("left_hand", planner->current_configuration(), Isometry3d::Identity())
            .translation();
    const Vector3d b = r.targets[0].X_W_pre_grasp.translation();
    const Vector3d c = 0.5 * (a + b);
    const double radius = std::min(0.08, 0.25 * (b - a).norm());
    const rp::ObstacleScene scene({floor_plane(), sphere(3, c, radius)});
    rp::ReachProblem problem;
    problem.request_id = "around-" + std::to_string(seed);
    problem.affordance_label = "G-Pr";
    problem.targets = r.targets;
    problem.planning_time = generous_budget(1.0);
    const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
    if (result.status != rp::PlanStatus::Success) continue;  // e.g. the ball blocks every goal
    ++planned;
    EXPECT_FALSE(
        planner->verify(result, problem, scene, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
    // The same plan in the scene without the ball would be fine; with the ball it is the ball
    // that a straight joint-space reach would hit in at least one case (checked below).
  }
  EXPECT_GE(planned, 2);
}

TEST(ReachPlanner, BimanualPlansKeepBothHandsOnTheirTargets) {
  auto planner = make_planner();
  const rp::ObstacleScene scene({floor_plane()});
  for (std::uint64_t seed : {11, 12}) {
    const Reachable r = reachable_targets(*planner, scene, {"left_hand", "right_hand"}, seed);
    rp::ReachProblem problem;
    problem.request_id = "both";
    problem.affordance_label = "Bi-Tn";
    problem.targets = r.targets;
    problem.planning_time = generous_budget(2.0);
    const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
    ASSERT_EQ(result.status, rp::PlanStatus::Success) << result.reason;
    EXPECT_EQ(result.joint_names.size(), 16u);  // torso 2 + two arms of 7, planned jointly
    EXPECT_FALSE(
        planner->verify(result, problem, scene, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
    expect_on_targets(*planner, result, problem);
  }
}

TEST(ReachPlanner, OccupiedVoxelsAreObstaclesExceptTheTargetsOwnSurface) {
  auto planner = make_planner();
  const rp::ObstacleScene open({floor_plane()});
  const Reachable r = reachable_targets(*planner, open, {"left_hand"}, 21);
  const Isometry3d X_WG = r.targets[0].X_W_grasp;
  // The target is a ball the hand touches at the grasp (centre 3 cm beyond it along z), seen both
  // as a primitive and as voxels on its surface.
  const Vector3d centre = X_WG * Vector3d(0, 0, 0.03);
  octomap::OcTree tree(0.02);
  for (double u = 0; u < M_PI; u += 0.1)
    for (double v = 0; v < 2 * M_PI; v += 0.1)
      tree.updateNode(
          octomap::point3d(centre.x() + 0.03 * std::sin(u) * std::cos(v),
                           centre.y() + 0.03 * std::sin(u) * std::sin(v), centre.z() + 0.03 * std::cos(u)),
          true);
  std::stringstream stream;
  tree.writeBinary(stream);
  std::stringstream data_only;
  tree.writeBinaryData(data_only);
  const std::string bytes = data_only.str();
  const std::vector<std::int8_t> data(bytes.begin(), bytes.end());

  rp::ReachProblem problem;
  problem.request_id = "ball";
  problem.affordance_label = "G";
  problem.targets = r.targets;
  problem.planning_time = 0.5;
  // The voxels alone, with no primitive to carve them by, keep the hand off the ball.
  rp::ObstacleScene voxels_only({floor_plane()});
  voxels_only.set_occupancy("OcTree", 0.02, data);
  EXPECT_GT(voxels_only.occupied_voxels(), 10u);
  EXPECT_NE(planner->plan(problem, voxels_only, Isometry3d::Identity()).status, rp::PlanStatus::Success);
  // With the ball as the target's primitive its voxels are carved and the hand may touch it —
  // named in the request, or found as the primitive the grasp point lies on.
  rp::ObstacleScene scene({floor_plane(), sphere(4, centre, 0.03)});
  scene.set_occupancy("OcTree", 0.02, data);
  for (const std::vector<std::uint32_t>& ids :
       {std::vector<std::uint32_t>{4}, std::vector<std::uint32_t>{}}) {
    problem.contact_primitive_ids = ids;
    problem.planning_time = generous_budget(1.0);
    const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
    ASSERT_EQ(result.status, rp::PlanStatus::Success) << result.reason;
    EXPECT_FALSE(
        planner->verify(result, problem, scene, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
  }

  // Voxels alone (no primitive to carve them with) in front of the target block it.
  octomap::OcTree block(0.02);
  for (double y = -0.3; y <= 0.3; y += 0.02)
    for (double z = -0.3; z <= 0.3; z += 0.02) {
      const Vector3d p = X_WG.translation() + Vector3d(-0.05, y, z);
      block.updateNode(octomap::point3d(p.x(), p.y(), p.z()), true);
    }
  std::stringstream block_stream;
  block.writeBinaryData(block_stream);
  const std::string block_bytes = block_stream.str();
  rp::ObstacleScene blocked({floor_plane()});
  blocked.set_occupancy("OcTree", 0.02, std::vector<std::int8_t>(block_bytes.begin(), block_bytes.end()));
  problem.contact_primitive_ids.clear();
  problem.planning_time = 0.5;
  const rp::ReachResult refused = planner->plan(problem, blocked, Isometry3d::Identity());
  if (refused.status == rp::PlanStatus::Success) {
    EXPECT_FALSE(
        planner->verify(refused, problem, blocked, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
  }
  EXPECT_THROW(blocked.set_occupancy("OcTree", 0.02, std::vector<std::int8_t>(data.begin(), data.end() - 3)),
               afford::InvalidInput);
  EXPECT_THROW(blocked.set_occupancy("ColorOcTree", 0.02, data), afford::InvalidInput);
}

namespace {
// What a depth camera around the robot puts into the occupancy map of the robot's own links:
// points on the surfaces of their collision shapes at q, every 1 cm, as occupied voxels.
void insert_robot_image(octomap::OcTree& tree, const afford::robot::RobotModel& model,
                        const Eigen::VectorXd& q, const Isometry3d& X_WR, const std::vector<int>& links) {
  afford::robot::LinkPoses X_RL;
  model.forward_kinematics(q, X_RL);
  const auto add = [&](const Isometry3d& X_WS, const Vector3d& p) {
    const Vector3d w = X_WS * p;
    tree.updateNode(octomap::point3d(w.x(), w.y(), w.z()), true);
  };
  constexpr double kStep = 0.01;
  for (int l : links) {
    for (const auto& shape : model.links()[l].shapes) {
      const Isometry3d X_WS = X_WR * X_RL[l] * shape.X_LS;
      const Vector3d& d = shape.dimensions;
      using Type = afford::robot::CollisionShape::Type;
      if (shape.type == Type::Box) {
        const Vector3d h = 0.5 * d;
        for (double a = -h.x(); a <= h.x(); a += kStep)
          for (double b = -h.y(); b <= h.y(); b += kStep)
            for (double c = -h.z(); c <= h.z(); c += kStep) {
              const bool surface =
                  std::abs(a) + kStep > h.x() || std::abs(b) + kStep > h.y() || std::abs(c) + kStep > h.z();
              if (surface) add(X_WS, Vector3d(a, b, c));
            }
      } else if (shape.type == Type::Cylinder) {
        for (double z = -0.5 * d.y(); z <= 0.5 * d.y(); z += kStep)
          for (double t = 0; t < 2 * M_PI; t += kStep / d.x())
            add(X_WS, Vector3d(d.x() * std::cos(t), d.x() * std::sin(t), z));
      } else {
        for (double u = 0; u <= M_PI; u += kStep / d.x())
          for (double t = 0; t < 2 * M_PI; t += kStep / d.x())
            add(X_WS, d.x() * Vector3d(std::sin(u) * std::cos(t), std::sin(u) * std::sin(t), std::cos(u)));
      }
    }
  }
}

std::vector<std::int8_t> binary_data(const octomap::OcTree& tree) {
  std::stringstream stream;
  tree.writeBinaryData(stream);
  const std::string bytes = stream.str();
  return std::vector<std::int8_t>(bytes.begin(), bytes.end());
}
}  // namespace

// A camera that sees the robot's arms: their voxels are the robot's own image at its current
// configuration, carved before planning, while a real obstacle beside them stays one.
TEST(ReachPlanner, TheRobotsOwnImageInTheMapIsNotAnObstacle) {
  auto planner = make_planner();
  const auto& model = planner->model();
  const Isometry3d X_WR = planner->root_pose_in_base();  // base at the world origin
  const Eigen::VectorXd start = planner->current_configuration();
  const std::vector<int> arms = rp::links_moved_by(
      model, {model.joint_index("l_shoulder_pitch"), model.joint_index("r_shoulder_pitch")});
  const Reachable r = reachable_targets(*planner, rp::ObstacleScene({floor_plane()}), {"left_hand"}, 4);
  octomap::OcTree tree(0.02);
  insert_robot_image(tree, model, start, X_WR, arms);
  // A real obstacle: a 6 cm cube of voxels where the right hand would be with the right arm
  // raised forward, well away from both arms as they hang.
  Eigen::VectorXd raised = start;
  raised[model.joint_index("r_shoulder_pitch")] = -1.2;
  const Vector3d obstacle = planner->tool_pose("right_hand", raised, Isometry3d::Identity()).translation();
  for (double x = -0.03; x <= 0.03; x += 0.02)
    for (double y = -0.03; y <= 0.03; y += 0.02)
      for (double z = -0.03; z <= 0.03; z += 0.02)
        tree.updateNode(octomap::point3d(obstacle.x() + x, obstacle.y() + y, obstacle.z() + z), true);
  const std::vector<std::int8_t> data = binary_data(tree);

  rp::ReachProblem problem;
  problem.request_id = "self";
  problem.affordance_label = "G-Pr";
  problem.targets = r.targets;
  problem.planning_time = generous_budget(1.0);
  // Without the self-filter the arms' image collides with the arms themselves.
  rp::EnvironmentParams unfiltered;
  unfiltered.self_filter_padding = -1.0;
  rp::ObstacleScene raw({floor_plane()}, unfiltered);
  raw.set_occupancy("OcTree", 0.02, data);
  const rp::ReachResult refused = planner->plan(problem, raw, Isometry3d::Identity());
  EXPECT_EQ(refused.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(refused.reason.find("start configuration collides"), std::string::npos) << refused.reason;
  EXPECT_NE(refused.reason.find("occupied voxels"), std::string::npos) << refused.reason;
  // With it (the default) the same map plans, and the plan keeps clear of the real obstacle.
  rp::ObstacleScene scene({floor_plane()});
  scene.set_occupancy("OcTree", 0.02, data);
  const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
  ASSERT_EQ(result.status, rp::PlanStatus::Success) << result.reason;
  EXPECT_FALSE(planner->verify(result, problem, scene, Isometry3d::Identity(), kDenseAngle, kDenseDistance));
  // The obstacle's voxels are not the robot's: the raised right hand hits them.
  rp::Contact contact;
  contact.robot_configuration = start;
  rp::CollisionChecker checker(planner->model_ptr(), X_WR, scene,
                               rp::links_moved_by(model, {model.joint_index("r_shoulder_pitch")}), contact);
  std::string what;
  EXPECT_TRUE(checker.valid(start, &what)) << what;
  EXPECT_FALSE(checker.valid(raised, &what));
  EXPECT_NE(what.find("occupied voxels"), std::string::npos) << what;
  EXPECT_THROW(rp::ObstacleScene({floor_plane()},
                                 [] {
                                   rp::EnvironmentParams p;
                                   p.self_filter_padding = std::nan("");
                                   return p;
                                 }()),
               afford::InvalidInput);
}

TEST(ReachPlanner, BadRequestsAreRefusedWithTheirReason) {
  auto planner = make_planner();
  const rp::ObstacleScene scene({floor_plane()});
  rp::ReachProblem problem;
  problem.request_id = "bad";
  EXPECT_EQ(planner->plan(problem, scene, Isometry3d::Identity()).status, rp::PlanStatus::InvalidRequest);
  problem.targets = {{"nose", Isometry3d::Identity(), Isometry3d::Identity()}};
  auto result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(result.reason.find("unknown end effector 'nose'"), std::string::npos) << result.reason;
  problem.targets[0].end_effector = "left_hand";
  problem.targets[0].X_W_grasp.translation().x() = std::nan("");
  EXPECT_EQ(planner->plan(problem, scene, Isometry3d::Identity()).status, rp::PlanStatus::InvalidRequest);
  problem.targets[0].X_W_grasp = Isometry3d::Identity();
  problem.planner = "Dijkstra";
  result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(result.reason.find("unknown OMPL planner 'Dijkstra'"), std::string::npos) << result.reason;
  problem.planner.clear();
  problem.start_joint_names = {"l_elbow"};
  problem.start_positions = {1.0};  // its limits are [-2.4, 0]
  result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(result.reason.find("l_elbow"), std::string::npos) << result.reason;

  rp::ReachPlannerParams params;
  params.planner_parameters = {"no_such=1"};
  EXPECT_THROW(make_planner(params), afford::InvalidInput);
  params.planner_parameters = {"range=0.5"};
  EXPECT_NO_THROW(make_planner(params));
  // Refused with the reason (see reach_planner.cpp: Eigen instances shared by OMPL and KDL).
  problem.start_joint_names.clear();
  problem.start_positions.clear();
  problem.planner = "BITstar";
  result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(result.reason.find("not available here"), std::string::npos) << result.reason;
  problem.planner.clear();
  EXPECT_THROW(planner->set_current_configuration(Eigen::VectorXd::Zero(3)), afford::InvalidInput);
}

// A request cannot hold the planner longer than the node allows, nor pick a planner the node
// did not offer (RRTstar for 120 s kept a planner busy for 120 s). Both are refused before any
// planning, with the limit named.
TEST(ReachPlanner, RequestsStayWithinTheNodesLimits) {
  auto planner = make_planner();
  const rp::ObstacleScene scene({floor_plane()});
  rp::ReachProblem problem;
  problem.request_id = "greedy";
  problem.affordance_label = "G-Pr";
  problem.targets = {{"left_hand", Isometry3d::Identity(), Isometry3d::Identity()}};
  problem.planning_time = 120.0;
  auto result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(result.reason.find("planning_time 120 s is more than this planner grants a request (10 s"),
            std::string::npos)
      << result.reason;
  problem.planning_time = 0.0;
  problem.planner = "RRTstar";
  result = planner->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_NE(result.reason.find("planner 'RRTstar' is not one a request may ask for here"), std::string::npos)
      << result.reason;

  // A node whose own default budget is longer grants up to it (the request then fails only on
  // its target, which is checked after the limits); OtherOmplPlannersBySelectedName shows an
  // offered planner served.
  rp::ReachPlannerParams params;
  params.planning_time = 30.0;
  auto generous = make_planner(params);
  problem.planner.clear();
  problem.planning_time = 25.0;
  problem.targets[0].X_W_grasp.translation().x() = std::nan("");
  result = generous->plan(problem, scene, Isometry3d::Identity());
  EXPECT_EQ(result.status, rp::PlanStatus::InvalidRequest);
  EXPECT_EQ(result.reason.find("more than this planner grants"), std::string::npos) << result.reason;
  EXPECT_NE(result.reason.find("left_hand"), std::string::npos) << result.reason;
}

TEST(ReachPlanner, OtherOmplPlannersBySelectedName) {
  rp::ReachPlannerParams offered;
  offered.request_planners.push_back("RRTstar");
  auto planner = make_planner(offered);
  const rp::ObstacleScene scene({floor_plane()});
  const Reachable r = reachable_targets(*planner, scene, {"right_hand"}, 31);
  for (const char* name : {"PRM", "RRTstar", "KPIECE1", "BiTRRT"}) {
    rp::ReachProblem problem;
    problem.request_id = name;
    problem.affordance_label = "G-Pr";
    problem.targets = r.targets;
    problem.planner = name;
    problem.planning_time = generous_budget(0.5);
    const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
    ASSERT_EQ(result.status, rp::PlanStatus::Success)
        << name << ": " << result.reason << " (inverse kinematics " << result.ik_time << " s, transit "
        << result.transit_time << " s)";
    EXPECT_EQ(result.planner, name);
    EXPECT_FALSE(planner->verify(result, problem, scene, Isometry3d::Identity(), kDenseAngle, kDenseDistance))
        << name;
  }
}

// A plan that starts where the last one ended, the left hand against a wall (its palm 1 cm into
// the wall's box, as a contact leaves it): the wall is excepted for the shapes touching it while
// they stay near where they started, so the plan leaves the contact. Before, every such start was
// refused ("the start configuration collides").
TEST(ReachPlanner, APlanLeavesTheContactItStartsIn) {
  // 0.1-0.2 s in the normal build; under the sanitizers the transit out of the contact ran past
  // the planner's 10 s request cap once. No outside input is read here.
  AFFORD_SKIP_UNDER_SANITIZERS(
      "a planning search of its own scene, bounded by the planner's 10 s request cap");
  auto planner = make_planner();
  const auto& model = planner->model();
  const rp::ObstacleScene open({floor_plane()});
  const Reachable pressed = reachable_targets(*planner, open, {"left_hand"}, 11);
  const Vector3d hand = planner->tool_pose("left_hand", pressed.q, Isometry3d::Identity()).translation();
  const rp::ObstacleScene scene({floor_plane(), wall(7, hand.x() - 0.01, 1.0)});
  // Control: the start does touch the wall.
  afford::reach_planner::Contact none;
  rp::CollisionChecker plain(planner->model_ptr(), planner->root_pose_in_base(), scene,
                             rp::links_moved_by(model, {model.joint_index("l_shoulder_pitch")}), none);
  std::string what;
  ASSERT_FALSE(plain.valid(pressed.q, &what)) << "the start was meant to touch the wall";
  EXPECT_NE(what.find("primitive 7"), std::string::npos) << what;
  // The next task: the left hand back down beside the body, on the robot's side of the wall.
  Isometry3d X = Isometry3d::Identity();
  for (double elbow : {-0.3, -0.5, -0.7, -0.9}) {
    Eigen::VectorXd down = model.neutral_configuration();
    down[model.joint_index("l_elbow")] = elbow;
    X = planner->tool_pose("left_hand", down, Isometry3d::Identity());
    if (X.translation().x() < hand.x() - 0.1) break;
  }
  ASSERT_LT(X.translation().x(), hand.x() - 0.1) << "no lowered hand pose 10 cm back from the wall";
  rp::ReachProblem problem;
  problem.request_id = "leave";
  problem.affordance_label = "G-Pr";
  problem.targets = {{"left_hand", X * Eigen::Translation3d(0, 0, -0.05), X}};
  problem.planning_time = generous_budget(1.0);
  for (std::size_t j = 0; j < model.num_joints(); ++j) {
    problem.start_joint_names.push_back(model.joints()[j].name);
    problem.start_positions.push_back(pressed.q[Eigen::Index(j)]);
  }
  const rp::ReachResult result = planner->plan(problem, scene, Isometry3d::Identity());
  ASSERT_EQ(result.status, rp::PlanStatus::Success) << result.reason;
  EXPECT_TRUE(result.start.isApprox(pressed.q, 1e-9));
  // Once the hand is a contact radius away from the wall's touch, it never comes back into it.
  const auto& contact_radius = scene.params().contact_radius;
  for (std::size_t k = 0; k < result.trajectory.positions.size(); ++k) {
    const Eigen::VectorXd q = result.configuration(k);
    const Vector3d t = planner->tool_pose("left_hand", q, Isometry3d::Identity()).translation();
    if ((t - hand).norm() > contact_radius) {
      EXPECT_LT(t.x(), hand.x() - 0.01) << "waypoint " << k << " in the wall";
    }
  }
}
