// Execution planning's selection: the best reachable hypothesis by certainty x
// existence x stability with the documented tie-break, targets with the pre-grasp offset, and a
// clear reason when nothing fits.
#include <gtest/gtest.h>

#include <cmath>

#include "afford/execution_planning/selection.hpp"

namespace ep = afford::execution_planning;
using afford::geometry::Pose3;
using Eigen::Vector3d;

namespace {

Pose3 at(const Vector3d& p) { return Pose3(Eigen::Quaterniond::Identity(), p); }

ep::ReachableHypothesis hypothesis(std::uint64_t id, const std::string& label, std::vector<Pose3> poses,
                                   double certainty, double existence, double left, double right) {
  ep::ReachableHypothesis h;
  h.id = id;
  h.end_effector_poses = std::move(poses);
  h.primitive_ids = {static_cast<std::uint32_t>(100 + id)};
  h.beliefs = {{label, certainty, existence}, {"G", 1.0, 1.0}};
  h.stability = {{"left_hand", left, left > 0.1}, {"right_hand", right, right > 0.1}};
  return h;
}

ep::Task task(const std::string& label) {
  ep::Task t;
  t.request_id = "t";
  t.label = label;
  return t;
}

}  // namespace

TEST(Selection, BestScoreWinsAndTargetsBackOffAlongTheGraspAxis) {
  const std::vector<ep::ReachableHypothesis> hs{
      hypothesis(1, "G-Pr", {at({0.5, 0.2, 1.0})}, 0.9, 0.9, 0.5, 0.2),   // 0.405 with the left hand
      hypothesis(2, "G-Pr", {at({0.5, -0.2, 1.0})}, 1.0, 0.8, 0.1, 0.6),  // 0.48 with the right hand
      hypothesis(3, "Sp", {at({0.5, 0.0, 0.7})}, 1.0, 1.0, 0.9, 0.9)};
  const ep::Selection s = ep::select(hs, task("G-Pr"), Pose3(), {});
  ASSERT_EQ(s.status, ep::SelectionStatus::Selected) << s.reason;
  EXPECT_EQ(s.hypothesis_id, 2u);
  EXPECT_NEAR(s.score, 1.0 * 0.8 * 0.6, 1e-12);
  EXPECT_EQ(s.candidates, 2u);
  ASSERT_EQ(s.targets.size(), 1u);
  EXPECT_EQ(s.targets[0].end_effector, "right_hand");
  // The grasp axis is z (identity rotation): the pre-grasp is 10 cm back along -z.
  EXPECT_LT((s.targets[0].pre_grasp.translation() - Vector3d(0.5, -0.2, 0.9)).norm(), 1e-12);
  EXPECT_EQ(s.contact_primitive_ids, std::vector<std::uint32_t>{102});
  // Only the left hand allowed: hypothesis 1.
  ep::Task left = task("G-Pr");
  left.end_effectors = {"left_hand"};
  EXPECT_EQ(ep::select(hs, left, Pose3(), {}).hypothesis_id, 1u);
  // Tried ones are left out.
  EXPECT_EQ(ep::select(hs, task("G-Pr"), Pose3(), {}, {{2, Vector3d(0.5, -0.2, 1.0)}}).hypothesis_id, 1u);
}

TEST(Selection, TiesGoToTheHotspotThenTheNearestThenTheSmallestId) {
  std::vector<ep::ReachableHypothesis> hs{hypothesis(7, "Sp", {at({0.9, 0.0, 0.7})}, 1.0, 1.0, 0.5, 0.5),
                                          hypothesis(5, "Sp", {at({0.4, 0.0, 0.7})}, 1.0, 1.0, 0.5, 0.5),
                                          hypothesis(3, "Sp", {at({0.4, 0.0, 0.7})}, 1.0, 1.0, 0.5, 0.5)};
  EXPECT_EQ(ep::select(hs, task("Sp"), Pose3(), {}).hypothesis_id, 3u);  // nearest, then smallest id
  hs[0].hotspot = true;
  EXPECT_EQ(ep::select(hs, task("Sp"), Pose3(), {}).hypothesis_id, 7u);  // the hotspot first
  // Nearest is measured from the base: with the robot at x = 1 the far one is near.
  hs[0].hotspot = false;
  EXPECT_EQ(ep::select(hs, task("Sp"), at({1.0, 0.0, 0.0}), {}).hypothesis_id, 7u);
}

TEST(Selection, BimanualPairsGiveTheLeftPoseToTheLeftHand) {
  const std::vector<ep::ReachableHypothesis> hs{
      hypothesis(1, "Bi-Tn", {at({0.6, -0.18, 1.2}), at({0.6, 0.18, 1.2})}, 0.8, 0.9, 0.4, 0.3)};
  const ep::Selection s = ep::select(hs, task("Bi-Tn"), Pose3(), {});
  ASSERT_EQ(s.status, ep::SelectionStatus::Selected) << s.reason;
  EXPECT_NEAR(s.stability, 0.3, 1e-12);  // the weaker hand
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_EQ(s.targets[0].end_effector, "right_hand");  // y = -0.18: the robot's right
  EXPECT_EQ(s.targets[1].end_effector, "left_hand");
  // Turned around (facing -x), the robot's left is -y.
  const Pose3 facing_back(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitZ())),
                          Vector3d(1.2, 0, 0));
  EXPECT_EQ(ep::select(hs, task("Bi-Tn"), facing_back, {}).targets[0].end_effector, "left_hand");
  // One hand out of reach: not reachable, and said so.
  std::vector<ep::ReachableHypothesis> weak = hs;
  weak[0].stability[1].reachable = false;
  const ep::Selection none = ep::select(weak, task("Bi-Tn"), Pose3(), {});
  EXPECT_EQ(none.status, ep::SelectionStatus::NotReachable);
  EXPECT_NE(none.reason.find("left_hand and right_hand"), std::string::npos) << none.reason;
}

TEST(Selection, SaysWhyNothingFits) {
  const std::vector<ep::ReachableHypothesis> hs{
      hypothesis(1, "G-Pr", {at({0.5, 0.2, 1.0})}, 0.9, 0.9, 0.05, 0.02)};
  ep::Selection s = ep::select(hs, task("Bi-Tn"), Pose3(), {});
  EXPECT_EQ(s.status, ep::SelectionStatus::NoHypothesis);
  EXPECT_NE(s.reason.find("no hypothesis affords 'Bi-Tn'"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("G-Pr 1"), std::string::npos) << s.reason;  // the labels seen
  s = ep::select(hs, task("G-Pr"), Pose3(), {});
  EXPECT_EQ(s.status, ep::SelectionStatus::NotReachable);
  EXPECT_NE(s.reason.find("best stability 0.050"), std::string::npos) << s.reason;
  ep::Task region = task("G-Pr");
  region.use_region = true;
  region.region_min = Vector3d(1, 1, 1);
  region.region_max = Vector3d(2, 2, 2);
  s = ep::select(hs, region, Pose3(), {});
  EXPECT_EQ(s.status, ep::SelectionStatus::NoHypothesis);
  EXPECT_NE(s.reason.find("none lies inside the region"), std::string::npos) << s.reason;
  std::swap(region.region_min, region.region_max);
  EXPECT_EQ(ep::select(hs, region, Pose3(), {}).status, ep::SelectionStatus::InvalidRequest);
  ep::Task bad = task("G-Pr");
  bad.end_effectors = {"tail"};
  EXPECT_EQ(ep::select(hs, bad, Pose3(), {}).status, ep::SelectionStatus::InvalidRequest);
  EXPECT_EQ(ep::select(hs, task(""), Pose3(), {}).status, ep::SelectionStatus::InvalidRequest);
}

TEST(Selection, LeansAndPushesArePreferredBetweenHipAndShoulder) {
  // A wall 0.5 m ahead: a contact above the head the maps rate highly, one at the chest rated
  // lower. Heights are in B: with the base raised by 0.3 m both are 0.3 m lower in B.
  const std::vector<ep::ReachableHypothesis> hs{
      hypothesis(1, "Ln", {at({0.5, 0.0, 1.59})}, 1.0, 1.0, 0.9, 0.9),
      hypothesis(2, "Ln", {at({0.5, 0.0, 1.10})}, 1.0, 1.0, 0.6, 0.6)};
  const ep::SelectionParams params;
  const ep::Selection lean = ep::select(hs, task("Ln"), Pose3(), params);
  ASSERT_EQ(lean.status, ep::SelectionStatus::Selected) << lean.reason;
  EXPECT_EQ(lean.hypothesis_id, 2u);
  EXPECT_DOUBLE_EQ(lean.body, 1.0);  // 1.10 m lies between 0.82 and 1.36
  // The one above the shoulders, alone: chosen, its score lowered by exp(-d^2 / 2 falloff^2).
  const ep::Selection high = ep::select({hs[0]}, task("Ln"), Pose3(), params);
  const double d = 1.59 - params.shoulder_height;
  EXPECT_NEAR(high.body, std::exp(-0.5 * d * d / (params.height_falloff * params.height_falloff)), 1e-12);
  EXPECT_NEAR(high.score, 0.9 * high.body, 1e-12);
  // Heights are the base's: from 0.3 m higher the contact at 1.59 m is at 1.29 m, within the band.
  EXPECT_EQ(ep::select(hs, task("Ln"), at({0.0, 0.0, 0.3}), params).hypothesis_id, 1u);
  // Not a body label (a grasp goes where the maps say), or no falloff: the maps' choice.
  std::vector<ep::ReachableHypothesis> grasps = hs;
  for (auto& h : grasps) h.beliefs[0].label = "G-Pr";
  EXPECT_EQ(ep::select(grasps, task("G-Pr"), Pose3(), params).hypothesis_id, 1u);
  ep::SelectionParams flat = params;
  flat.height_falloff = 0.0;
  EXPECT_EQ(ep::select(hs, task("Ln"), Pose3(), flat).hypothesis_id, 1u);
  // A pair's two hands each count.
  const std::vector<ep::ReachableHypothesis> pairs{
      hypothesis(3, "Bi-Ln", {at({0.5, 0.3, 1.1}), at({0.5, -0.3, 1.6})}, 1.0, 1.0, 0.9, 0.9),
      hypothesis(4, "Bi-Ln", {at({0.5, 0.3, 1.1}), at({0.5, -0.3, 1.2})}, 1.0, 1.0, 0.7, 0.7)};
  EXPECT_EQ(ep::select(pairs, task("Bi-Ln"), Pose3(), params).hypothesis_id, 4u);
  // Parameters that make no band are refused.
  ep::SelectionParams upside = params;
  upside.hip_height = 1.5;
  EXPECT_EQ(ep::select(hs, task("Ln"), Pose3(), upside).status, ep::SelectionStatus::InvalidRequest);
}

// An action is taken at one of its samples, each scored on its own: the wall's lean goes to its
// sample between hip and shoulder, not to its most certain sample overhead; a failed plan leaves
// out the place tried and its neighbours, not the whole wall.
TEST(Selection, ChoosesAmongAnActionsSamplesAndRetriesElsewhereOnIt) {
  ep::ReachableHypothesis wall = hypothesis(1, "Ln", {at({0.6, 0.0, 1.55})}, 1.0, 0.9, 0.8, 0.8);
  const auto place = [](const Vector3d& p, double certainty, double stability) {
    return ep::Place{{at(p)},
                     certainty,
                     {{"left_hand", stability, stability > 0.1}, {"right_hand", stability, stability > 0.1}}};
  };
  wall.samples = {place({0.6, 0.0, 1.55}, 1.0, 0.8),   // overhead: the most certain
                  place({0.6, 0.2, 1.10}, 0.9, 0.7),   // at the chest
                  place({0.6, -0.2, 1.05}, 0.9, 0.6),  // at the chest, less stable
                  place({0.6, 0.0, 0.30}, 0.9, 0.9)};  // at the shins
  ep::Selection s = ep::select({wall}, task("Ln"), Pose3(), {});
  ASSERT_EQ(s.status, ep::SelectionStatus::Selected) << s.reason;
  EXPECT_EQ(s.sample, 1u);
  EXPECT_NEAR(s.score, 0.9 * 0.9 * 0.7, 1e-12);
  EXPECT_EQ(s.candidates, 4u);
  EXPECT_LT((s.targets[0].grasp.translation() - Vector3d(0.6, 0.2, 1.10)).norm(), 1e-12);
  // Tried there: the next place on the same wall, 40 cm away.
  s = ep::select({wall}, task("Ln"), Pose3(), {}, {{1, Vector3d(0.6, 0.2, 1.10)}});
  ASSERT_EQ(s.status, ep::SelectionStatus::Selected) << s.reason;
  EXPECT_EQ(s.hypothesis_id, 1u);
  EXPECT_EQ(s.sample, 2u);
  // A place no hand reaches is never chosen, however certain.
  wall.samples[1].stability = {{"left_hand", 0.05, false}, {"right_hand", 0.05, false}};
  wall.samples[2].stability = wall.samples[1].stability;
  s = ep::select({wall}, task("Ln"), Pose3(), {});
  EXPECT_NE(s.sample, 1u);
  EXPECT_NE(s.sample, 2u);
}
