// The robot model: our humanoid loads with the expected structure, kinematics agree with a hand
// computation, the centre of mass with the masses, self-collision with a hand-built pose, and
// bad URDFs are refused naming the element.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/robot/kinematic_chain.hpp"
#include "afford/robot/robot_model.hpp"
#include "humanoid.hpp"

namespace robot = afford::robot;
using Eigen::Vector3d;

namespace {
const std::string& kHumanoid = afford::test::humanoid_path();
using afford::test::humanoid;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string error_of(const std::string& urdf) {
  try {
    robot::RobotModel::from_urdf_string(urdf, "test.urdf");
  } catch (const afford::InvalidInput& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RobotModel, HumanoidStructure) {
  const auto m = humanoid();
  EXPECT_EQ(m->name(), "afford_humanoid");
  // 2 torso + 2 neck + 2 x 7 arm + 2 x 6 leg joints.
  EXPECT_EQ(m->num_joints(), 30u);
  EXPECT_EQ(m->links()[0].name, "pelvis");
  // Masses are the sum of the URDF's <mass> values: 8 + 15 + 3 + 2 (0.7 + 1.5 + 2) + 2 (5 + 3 + 1)
  // + 0.3 for each of the 16 small joint links.
  EXPECT_NEAR(m->total_mass(), 8 + 15 + 3 + 2 * (0.7 + 1.5 + 2.0) + 2 * (5 + 3 + 1) + 16 * 0.3, 1e-9);
  for (const char* link : {"l_hand_tcp", "r_hand_tcp", "l_sole", "r_sole", "camera_link"})
    EXPECT_TRUE(m->has_link(link)) << link;
  // Parents come before children.
  for (std::size_t i = 1; i < m->num_links(); ++i) EXPECT_LT(m->links()[i].parent, static_cast<int>(i));
}

TEST(RobotModel, ForwardKinematicsMatchesTheDescription) {
  const auto m = humanoid();
  robot::LinkPoses X;
  Eigen::VectorXd q = m->neutral_configuration();
  m->forward_kinematics(q, X);
  // Upright: the left sole is 0.06 + 0.38 + 0.38 + 0.06 m below the pelvis, 0.10 m to the left.
  EXPECT_TRUE(X[m->link_index("l_sole")].translation().isApprox(Vector3d(0, 0.10, -0.88), 1e-12));
  // Hand TCP: shoulder (0, 0.2, 0.08 + 0.40), down the arm 0.28 + 0.25 + 0.095, palm 2 cm inwards.
  EXPECT_TRUE(X[m->link_index("l_hand_tcp")].translation().isApprox(Vector3d(0, 0.18, 0.48 - 0.625), 1e-12));
  // The palm's z points at the body (-y for the left hand), the fingers (y) down.
  const Eigen::Matrix3d R = X[m->link_index("l_hand_tcp")].linear();
  EXPECT_TRUE(R.col(2).isApprox(-Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(R.col(1).isApprox(-Vector3d::UnitZ(), 1e-12));
  // Elbow at -pi/2 (forearm forward): the hand TCP moves to 0.345 m in front of the elbow.
  q[m->joint_index("l_elbow")] = -M_PI / 2;
  m->forward_kinematics(q, X);
  EXPECT_NEAR(X[m->link_index("l_hand_tcp")].translation().x(), 0.345, 1e-12);
  EXPECT_NEAR(X[m->link_index("l_hand_tcp")].translation().z(), 0.48 - 0.28, 1e-12);
  // KDL's chain solver agrees with the tree walk.
  robot::KinematicChain chain(m, "pelvis", "l_hand_tcp");
  EXPECT_EQ(chain.joint_indices().size(), 9u);  // torso 2 + arm 7
  EXPECT_TRUE(chain.pose(q).isApprox(X[m->link_index("l_hand_tcp")], 1e-12));
}

TEST(RobotModel, CenterOfMassIsTheMassWeightedMean) {
  const auto m = humanoid();
  robot::LinkPoses X;
  m->forward_kinematics(m->neutral_configuration(), X);
  Vector3d sum = Vector3d::Zero();
  for (std::size_t i = 0; i < m->num_links(); ++i) sum += m->links()[i].mass * (X[i] * m->links()[i].p_LCm);
  EXPECT_TRUE(m->center_of_mass(X).isApprox(sum / m->total_mass(), 1e-12));
  // Symmetric in y at the neutral (mirror-symmetric) configuration.
  EXPECT_NEAR(m->center_of_mass(X).y(), 0.0, 1e-12);
}

TEST(RobotModel, JacobianMatchesFiniteDifferencesAndManipulabilityIsYoshikawas) {
  const auto m = humanoid();
  robot::KinematicChain chain(m, "pelvis", "l_hand_tcp");
  Eigen::VectorXd q = m->neutral_configuration();
  q[m->joint_index("l_elbow")] = -1.0;
  q[m->joint_index("l_shoulder_pitch")] = -0.5;
  const Eigen::MatrixXd J = chain.jacobian(q);
  const double h = 1e-6;
  for (std::size_t k = 0; k < chain.joint_indices().size(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[chain.joint_indices()[k]] += h;
    qm[chain.joint_indices()[k]] -= h;
    const Vector3d dp = (chain.pose(qp).translation() - chain.pose(qm).translation()) / (2 * h);
    EXPECT_TRUE(J.col(k).head<3>().isApprox(dp, 1e-6)) << k;
  }
  EXPECT_NEAR(chain.manipulability(q), std::sqrt((J * J.transpose()).determinant()), 1e-12);
}

TEST(RobotModel, InverseKinematicsReachesAPoseAndRespectsLimits) {
  const auto m = humanoid();
  robot::KinematicChain leg(m, "pelvis", "l_sole");
  Eigen::VectorXd q = m->neutral_configuration();
  q[m->joint_index("l_knee")] = 0.8;
  q[m->joint_index("l_hip_pitch")] = -0.4;
  q[m->joint_index("l_ankle_pitch")] = -0.4;
  const Eigen::Isometry3d goal = leg.pose(q);
  Eigen::VectorXd start = m->neutral_configuration();
  start[m->joint_index("l_knee")] = 1.1;  // bent, away from the straight-knee singularity
  ASSERT_TRUE(leg.inverse_kinematics(goal, start));
  EXPECT_TRUE(leg.pose(start).isApprox(goal, 1e-3));
  // Beyond the leg's length: no solution.
  Eigen::Isometry3d far = goal;
  far.translation().z() -= 0.5;
  EXPECT_FALSE(leg.inverse_kinematics(far, start));
}

// Poses of the hand chains from configurations drawn inside the limits: each is reachable within
// them, so a solver that keeps the limits as bounds must find nearly all. The searches here are
// bounded by attempts, not time, so a loaded machine changes nothing.
TEST(RobotModel, BoundedInverseKinematicsReachesRandomPosesWithinTheLimits) {
  const auto m = humanoid();
  const robot::InverseKinematicsParams params;
  for (const char* base : {"pelvis", "torso"}) {
    robot::KinematicChain arm(m, base, "l_hand_tcp");
    std::mt19937_64 rng(3);
    int solved = 0, single = 0;
    constexpr int kPoses = 200;
    for (int i = 0; i < kPoses; ++i) {
      Eigen::VectorXd q = m->neutral_configuration();
      for (int j : arm.joint_indices())
        q[j] = std::uniform_real_distribution<double>(m->joints()[j].lower, m->joints()[j].upper)(rng);
      const Eigen::Isometry3d goal = arm.pose(q);
      // One attempt from the neutral configuration: whatever it ends on stays inside the box.
      Eigen::VectorXd once = m->neutral_configuration();
      single += arm.bounded_inverse_kinematics(goal, once, params) ? 1 : 0;
      EXPECT_TRUE(m->within_limits(once)) << base << " pose " << i;
      // The search with restarts, the bounded solver alone.
      robot::InverseKinematicsSearch search;
      search.kdl = false;
      search.timeout = 1e9;
      search.max_attempts = 30;
      Eigen::VectorXd solution = m->neutral_configuration();
      const auto out = arm.solve_inverse_kinematics(goal, solution, rng, params, search);
      if (!out.success) {
        EXPECT_EQ(solution, m->neutral_configuration()) << "a failed search leaves q as it was";
        continue;
      }
      ++solved;
      EXPECT_FALSE(out.by_kdl);
      EXPECT_TRUE(m->within_limits(solution)) << base << " pose " << i;
      const Eigen::Isometry3d X = arm.pose(solution);
      EXPECT_LE((X.translation() - goal.translation()).norm(), params.position_tolerance)
          << base << " pose " << i;
      EXPECT_LE(Eigen::AngleAxisd(Eigen::Matrix3d(goal.linear() * X.linear().transpose())).angle(),
                params.orientation_tolerance)
          << base << " pose " << i;
      // Only the chain's joints move.
      for (int j = 0; j < solution.size(); ++j) {
        if (std::find(arm.joint_indices().begin(), arm.joint_indices().end(), j) ==
            arm.joint_indices().end()) {
          EXPECT_EQ(solution[j], m->neutral_configuration()[j]) << m->joints()[j].name;
        }
      }
    }
    // bench_ik measures 100 % of 10 000 poses within 5 ms (about 1.6 attempts each); 30
    // attempts leave a wide margin, and one miss in 200 is allowed.
    EXPECT_GE(solved, kPoses - 1) << base;
    // A single attempt from the neutral configuration solves most (about 60 % measured): the
    // restarts are there for the rest, not for every pose.
    EXPECT_GE(single, kPoses / 3) << base;
  }
}

TEST(RobotModel, InverseKinematicsSearchReportsUnreachablePosesAndRacesKdl) {
  const auto m = humanoid();
  robot::KinematicChain arm(m, "pelvis", "r_hand_tcp");
  std::mt19937_64 rng(5);
  robot::InverseKinematicsSearch search;
  search.timeout = 1e9;
  search.max_attempts = 12;
  // Two metres in front of the pelvis: beyond the arm and torso.
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 2.0, 0.0, 0.3;
  Eigen::VectorXd q = m->neutral_configuration();
  const auto miss = arm.solve_inverse_kinematics(far, q, rng, {}, search);
  EXPECT_FALSE(miss.success);
  EXPECT_EQ(miss.attempts, 12);
  EXPECT_EQ(q, m->neutral_configuration());
  // KDL alone finds solutions too (its out-of-limit ones are not counted): the race's other side.
  search.bounded = false;
  int kdl_solved = 0;
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd target = m->neutral_configuration();
    for (int j : arm.joint_indices())
      target[j] =
          0.5 * (m->joints()[j].lower + m->joints()[j].upper) +
          0.3 * std::uniform_real_distribution<double>(m->joints()[j].lower, m->joints()[j].upper)(rng);
    target = m->clamp(target);
    Eigen::VectorXd solution = m->neutral_configuration();
    const auto out = arm.solve_inverse_kinematics(arm.pose(target), solution, rng, {}, search);
    if (!out.success) continue;
    ++kdl_solved;
    EXPECT_TRUE(out.by_kdl);
    EXPECT_TRUE(m->within_limits(solution));
  }
  EXPECT_GE(kdl_solved, 10);
}

TEST(RobotModel, SelfCollisionOfAHandBuiltPoseIsFound) {
  const auto m = humanoid();
  robot::LinkPoses X;
  Eigen::VectorXd q = m->neutral_configuration();
  m->forward_kinematics(q, X);
  EXPECT_FALSE(m->in_self_collision(X)) << "standing upright, arms hanging";
  // Left arm forward, turned so the elbow bends sideways, forearm folded back across the chest:
  // by hand the hand ends near (0.03, -0.03) at shoulder height, inside the torso.
  q[m->joint_index("l_shoulder_pitch")] = -M_PI / 2;  // upper arm forward
  q[m->joint_index("l_shoulder_yaw")] = -M_PI / 2;    // elbow axis vertical
  q[m->joint_index("l_elbow")] = -2.4;                // forearm back across the chest
  m->forward_kinematics(q, X);
  const Vector3d hand = X[m->link_index("l_hand")].translation();
  // The hand is inside the torso's box (0.20 x 0.30 x 0.42 centred 0.32 m above the pelvis).
  ASSERT_LT(std::abs(hand.y()), 0.15) << hand.transpose();
  EXPECT_TRUE(m->in_self_collision(X));
  // Knees crossed: the right foot through the left one.
  q = m->neutral_configuration();
  q[m->joint_index("r_hip_roll")] = 0.4;
  q[m->joint_index("l_hip_roll")] = -0.4;
  m->forward_kinematics(q, X);
  EXPECT_TRUE(m->in_self_collision(X));
}

// The checked pairs leave out only pairs that cannot touch: on configurations drawn with another
// seed than the model's own sampling, no left-out pair ever collides (the sampling keeps pairs
// that come within 2 cm, so one that touches between its samples was kept), while the checked
// pairs do collide in some of them. Pairs no arm or leg can bring together are left out.
TEST(RobotModel, SelfCollisionPairsLeaveOutOnlyPairsThatNeverTouch) {
  const auto m = humanoid();
  const auto& checked = m->checked_link_pairs();
  const auto& never = m->never_colliding_link_pairs();
  ASSERT_FALSE(checked.empty());
  ASSERT_FALSE(never.empty());
  const auto named = [&](const std::string& a, const std::string& b) {
    const int i = m->link_index(a), j = m->link_index(b);
    return std::make_pair(std::min(i, j), std::max(i, j));
  };
  const auto has = [](const std::vector<std::pair<int, int>>& pairs, const std::pair<int, int>& p) {
    return std::find(pairs.begin(), pairs.end(), p) != pairs.end();
  };
  EXPECT_TRUE(has(never, named("head", "l_foot")));
  EXPECT_TRUE(has(never, named("pelvis", "head")));
  EXPECT_TRUE(has(never, named("l_upper_arm", "r_upper_arm")));
  EXPECT_TRUE(has(checked, named("l_hand", "torso")));
  // Rare among uniform samples (about 1 in 10^5 collide): found by the descent from the closest.
  EXPECT_TRUE(has(checked, named("r_foot", "l_forearm")));
  EXPECT_TRUE(has(checked, named("l_hand", "r_hand")));
  EXPECT_TRUE(has(checked, named("l_foot", "r_foot")));
  for (const auto& p : never) EXPECT_FALSE(has(checked, p));

  std::mt19937_64 rng(42);
  robot::LinkPoses X;
  Eigen::VectorXd q(m->num_joints());
  std::size_t checked_collisions = 0;
  for (int s = 0; s < 20000; ++s) {
    for (std::size_t j = 0; j < m->num_joints(); ++j)
      q[j] = std::uniform_real_distribution<double>(m->joints()[j].lower, m->joints()[j].upper)(rng);
    m->forward_kinematics(q, X);
    std::pair<int, int> pair;
    ASSERT_FALSE(m->in_self_collision(X, never, &pair))
        << m->links()[pair.first].name << " vs " << m->links()[pair.second].name << " collide at sample "
        << s;
    checked_collisions += m->in_self_collision(X);
  }
  EXPECT_GT(checked_collisions, 100u);
  // The choice is the robot's: another load chooses the same pairs.
  const auto again = robot::RobotModel::from_urdf_file(kHumanoid);
  EXPECT_EQ(again->checked_link_pairs(), checked);
}

TEST(RobotModel, BadUrdfsAreRefusedNamingTheElement) {
  const std::string good = read(kHumanoid);
  EXPECT_NE(error_of("<robot"), "");
  EXPECT_NE(error_of(""), "");
  EXPECT_NE(error_of(replaced(good, "<box size=\"0.20 0.28 0.12\"/>", "<mesh filename=\"pelvis.stl\"/>"))
                .find("link 'pelvis'"),
            std::string::npos);
  const std::string limits =
      error_of(replaced(good, "lower=\"0.0\" upper=\"2.3\"", "lower=\"2.3\" upper=\"0.0\""));
  EXPECT_NE(limits.find("joint 'l_knee'"), std::string::npos) << limits;
  const std::string mass = error_of(replaced(good, "<mass value=\"15.0\"/>", "<mass value=\"-1\"/>"));
  EXPECT_NE(mass.find("link 'torso'"), std::string::npos) << mass;
  const std::string floating = error_of(replaced(good, "<joint name=\"neck_yaw\" type=\"revolute\">",
                                                 "<joint name=\"neck_yaw\" type=\"floating\">"));
  EXPECT_NE(floating.find("joint 'neck_yaw'"), std::string::npos) << floating;
  // urdfdom's own complaint comes through: a joint naming a link that does not exist.
  const std::string dangling =
      error_of(replaced(good, "<parent link=\"torso\"/>\n    <child link=\"neck_yaw_link\"/>",
                        "<parent link=\"chest\"/>\n    <child link=\"neck_yaw_link\"/>"));
  EXPECT_NE(dangling.find("test.urdf"), std::string::npos) << dangling;
  // A missing end effector names it.
  try {
    humanoid()->link_index("l_gripper", "end effector 'left_hand'");
    FAIL();
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("l_gripper"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("left_hand"), std::string::npos);
  }
  EXPECT_THROW(robot::RobotModel::from_urdf_file("/nonexistent.urdf"), afford::InvalidInput);
}
