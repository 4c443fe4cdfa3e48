// The planning messages between components, written by one and read by another: execution
// planning's ReachRequest as the reach planner reads it, reachability's annotated Hypothesis as
// execution planning reads it, and a TaskRequest; each field arrives as it was sent, and a bad
// one is refused naming it.
#include <gtest/gtest.h>

#include <functional>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/execution_planning/execution_messages.hpp"
#include "afford/reach_planner/planner_messages.hpp"
#include "afford/reachability/reachability_messages.hpp"
#include "test_support.hpp"

namespace ep = afford::execution_planning;
namespace ra = afford::reachability;
namespace rp = afford::reach_planner;
using afford::geometry::Pose3;
using Eigen::Vector3d;

namespace {

Pose3 pose(double angle, const Vector3d& axis, const Vector3d& t) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())), t);
}

std::string error_of(const std::function<void()>& f) { return afford::test::invalid_input_message(f); }

}  // namespace

TEST(PlanningMessages, TheTargetsExecutionPlanningSendsAreTheOnesThePlannerReads) {
  ep::Selection s;
  s.status = ep::SelectionStatus::Selected;
  s.hypothesis_id = 42;
  s.contact_primitive_ids = {3, 7};
  s.targets = {
      {"left_hand", pose(0.3, {1, 2, 3}, {0.5, 0.2, 1.1}), pose(0.3, {1, 2, 3}, {0.55, 0.2, 1.1})},
      {"right_hand", pose(-1.2, {0, 0, 1}, {0.5, -0.2, 1.0}), pose(-1.2, {0, 0, 1}, {0.5, -0.25, 1.0})}};
  ep::Task task;
  task.request_id = "t";
  task.label = "Bi-Tn";
  afford_msgs::msg::ReachRequest m;
  ep::to_msg(s, task, "t#2", m);
  EXPECT_EQ(m.hypothesis_id(), 42u);

  const rp::ReachProblem p = rp::from_msg(m);
  EXPECT_EQ(p.request_id, "t#2");
  EXPECT_EQ(p.affordance_label, "Bi-Tn");
  EXPECT_EQ(p.contact_primitive_ids, s.contact_primitive_ids);
  ASSERT_EQ(p.targets.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(p.targets[k].end_effector, s.targets[k].end_effector);
    // Doubles on the wire: the poses arrive to rounding (the quaternion is renormalized).
    EXPECT_TRUE(p.targets[k].X_W_pre_grasp.isApprox(s.targets[k].pre_grasp.isometry(), 1e-12)) << k;
    EXPECT_TRUE(p.targets[k].X_W_grasp.isApprox(s.targets[k].grasp.isometry(), 1e-12)) << k;
  }
  // A grasp that is no pose is refused, naming the target.
  m.targets()[1].grasp().orientation().w(0.0);
  m.targets()[1].grasp().orientation().x(0.0);
  m.targets()[1].grasp().orientation().y(0.0);
  m.targets()[1].grasp().orientation().z(0.0);
  EXPECT_NE(error_of([&] { rp::from_msg(m); }).find("targets[1] (right_hand).grasp"), std::string::npos)
      << error_of([&] { rp::from_msg(m); });
}

TEST(PlanningMessages, AReachableHypothesisArrivesWithItsStabilityAndItsBestSampleFirst) {
  afford_msgs::msg::Hypothesis h;
  h.id(9);
  h.primitive_ids({4});
  afford_msgs::msg::AffordanceBelief b;
  b.label("G-Pr");
  b.certainty(0.9);
  b.existence(0.8);
  h.affordances({b});
  const Pose3 first = pose(0.1, {0, 1, 0}, {0.4, 0.1, 0.9}), second = pose(0.2, {0, 1, 0}, {0.4, 0.2, 0.9});
  for (const Pose3& X : {first, second}) {
    afford_msgs::msg::ActionSample sample;
    geometry_msgs::msg::Pose m;
    afford::dds::to_msg(X, m);
    sample.end_effector_poses({m});
    sample.certainty(X.translation().y() > 0.15 ? 0.7 : 0.95);
    h.samples().push_back(sample);
  }
  h.end_effector_poses(h.samples()[0].end_effector_poses());

  // Reachability scored the second sample best: left hand reachable there, right hand not.
  ra::ScoredCandidate scored;
  const auto scores = [](double left, double right) {
    return std::vector<ra::EndEffectorScore>{{"left_hand", left, 0.1, left > 0.5, Pose3()},
                                             {"right_hand", right, 0.1, right > 0.5, Pose3()}};
  };
  scored.sample_scores = {scores(0.3, 0.2), scores(0.8, 0.1)};
  scored.scores = scored.sample_scores[1];
  scored.best_sample = 1;
  scored.hotspot = true;
  ra::annotate(scored, h);

  const ep::ReachableHypothesis r = afford::dds::from_msg(h);
  EXPECT_EQ(r.id, 9u);
  EXPECT_EQ(r.primitive_ids, std::vector<std::uint32_t>{4});
  EXPECT_TRUE(r.hotspot);
  ASSERT_EQ(r.beliefs.size(), 1u);
  EXPECT_EQ(r.beliefs[0].label, "G-Pr");
  EXPECT_DOUBLE_EQ(r.beliefs[0].existence, 0.8);
  ASSERT_EQ(r.stability.size(), 2u);
  EXPECT_EQ(r.stability[0].end_effector, "left_hand");
  EXPECT_DOUBLE_EQ(r.stability[0].stability, 0.8);
  EXPECT_TRUE(r.stability[0].reachable);
  EXPECT_FALSE(r.stability[1].reachable);
  ASSERT_EQ(r.samples.size(), 2u);
  EXPECT_TRUE(r.samples[0].end_effector_poses[0].is_approx(second, 1e-12)) << "the best sample first";
  EXPECT_DOUBLE_EQ(r.samples[0].certainty, 0.7);
  EXPECT_DOUBLE_EQ(r.samples[0].stability[0].stability, 0.8);
  EXPECT_TRUE(r.end_effector_poses[0].is_approx(second, 1e-12))
      << "the hypothesis' poses are its best sample's";
  EXPECT_TRUE(r.samples[1].end_effector_poses[0].is_approx(first, 1e-12));

  h.samples()[1].certainty(std::nan(""));
  EXPECT_NE(
      error_of([&] { afford::dds::from_msg(h); }).find("hypothesis 9: samples[1].certainty is not finite"),
      std::string::npos);
  h.end_effector_poses().clear();
  EXPECT_NE(error_of([&] { afford::dds::from_msg(h); }).find("hypothesis 9: no end_effector_poses"),
            std::string::npos);
}

TEST(PlanningMessages, ATaskRequestArrivesAsSent) {
  afford_msgs::msg::TaskRequest m;
  m.request_id("lean-1");
  m.affordance_label("Ln");
  m.end_effectors({"left_hand"});
  m.use_region(true);
  m.region_min().x(0.1), m.region_min().y(-0.5), m.region_min().z(0.8);
  m.region_max().x(1.0), m.region_max().y(0.5), m.region_max().z(1.6);
  const ep::Task t = ep::from_msg(m);
  EXPECT_EQ(t.request_id, "lean-1");
  EXPECT_EQ(t.label, "Ln");
  EXPECT_EQ(t.end_effectors, std::vector<std::string>{"left_hand"});
  EXPECT_TRUE(t.use_region);
  EXPECT_EQ(t.region_min, Vector3d(0.1, -0.5, 0.8));
  EXPECT_EQ(t.region_max, Vector3d(1.0, 0.5, 1.6));
}
