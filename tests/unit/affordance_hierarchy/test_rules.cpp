// The other papers' rule sets as extractors: the whole-body paper's Table I on primitives and the
// fusion paper's Table I on surface patches, with closed-form cases for each rule and its EEF.
#include <gtest/gtest.h>

#include <map>

#include "afford/affordance_hierarchy/rules.hpp"
#include "shapes.hpp"

using namespace afford::affordance_hierarchy;
using afford::domain::Primitive;
using Eigen::Vector3d;

namespace {

// Label -> (count, max certainty) per primitive.
std::map<std::pair<std::string, std::uint32_t>, std::pair<int, double>> tally(const Extraction& out) {
  std::map<std::pair<std::string, std::uint32_t>, std::pair<int, double>> t;
  for (const auto& a : out.affordances) {
    auto& [count, best] = t[{out.label(a), a.primitive}];
    ++count;
    best = std::max(best, a.certainty);
  }
  return t;
}

Primitive with_area(Primitive p, double area) {
  p.area = area;
  p.up = Vector3d::UnitZ();
  return p;
}

}  // namespace

TEST(WholeBodyRules, TableOneOnAFloorAWallABoxFaceARailAndACan) {
  using afford::test::rectangle;
  std::vector<Primitive> primitives = {
      with_area(rectangle(1.0, 1.0), 1.0),                                                     // 0 floor
      with_area(rectangle(2.0, 1.0, Vector3d::UnitX(), Vector3d::UnitY(), {1, 0, 1}), 2.0),     // 1 wall
      with_area(rectangle(0.1, 0.08, Vector3d::UnitX(), Vector3d::UnitY(), {0, 1, 0.5}), 0.008),  // 2 box side
      with_area(afford::test::cylinder(0.015, 0.8, {0, 2, 1}), 0.0),                            // 3 rail
      with_area(afford::test::cylinder(0.035, 0.12, {0, 3, 0.8}), 0.0),                         // 4 can
      with_area(rectangle(1.0, 1.0, Vector3d(1, 0, 1).normalized(), Vector3d::UnitY()), 1.0)};  // 5 45-degree ramp
  Extraction out;
  ExtractionParams sampling;
  whole_body_rules(primitives, WholeBodyRuleParams{}, sampling, out);
  auto t = tally(out);
  // Delta^r_{0, pi/8}(0) = sigm(20, -pi/8, 0)^2 (eq. 8).
  const double level = std::pow(1.0 / (1.0 + std::exp(-20.0 * M_PI / 8.0)), 2);
  EXPECT_NEAR((t[{"Sp", 0}].second), level, 1e-9);
  EXPECT_EQ((t[{"Ln", 0}].first), 0);
  EXPECT_NEAR((t[{"Ln", 1}].second), level, 1e-9);
  EXPECT_EQ((t[{"Sp", 1}].first), 0);
  EXPECT_GT((t[{"G", 2}].first), 0);   // 80 cm^2 face: graspable
  EXPECT_EQ((t[{"Sp", 2}].first), 0);  // too small and vertical
  EXPECT_GT((t[{"Hd", 3}].first), 0);  // a long thin rail is held ...
  EXPECT_EQ((t[{"G", 3}].first), 0);   // ... not grasped as a whole (80 cm > lambda7)
  EXPECT_GT((t[{"G", 4}].first), 0);   // a can is grasped ...
  EXPECT_EQ((t[{"Hd", 4}].first), 0);  // ... not held
  EXPECT_EQ((t[{"Sp", 5}].first), 0);  // 45 degrees is neither up ...
  EXPECT_EQ((t[{"Ln", 5}].first), 0);  // ... nor perpendicular to up
  for (const auto& a : out.affordances) {
    const Eigen::Matrix3d R = out.e1(a).rotation_matrix();
    const Primitive& p = primitives[a.primitive];
    if (p.type == Primitive::Type::Plane) {
      EXPECT_NEAR(R.col(2).dot(-p.normal()), 1.0, 1e-9);  // z into the surface
      if (out.label(a) == "G") {
        EXPECT_GT(std::abs(R.col(1).dot(p.pose.rotation_matrix().col(0))), 0.98);  // y along d
      }
    } else {
      EXPECT_GT(std::abs(R.col(0).z()), 0.98);  // x along the (vertical) axis, y closing around it
    }
  }
}

TEST(PatchHeuristics, FusionTableOneGraspablePushablePlacable) {
  const auto armar3 = load_embodiment("armar3");
  auto patch = [](const Vector3d& n, double kmin, double kmax, double area, double radius) {
    PatchObservation p;
    p.normal = n.normalized();
    p.kappa_min = kmin, p.kappa_max = kmax, p.area = area, p.radius = radius;
    p.local_curvature_frame = afford::test::hand({0, 0, 0}, n, n.unitOrthogonal());
    return p;
  };
  const std::vector<PatchObservation> patches = {
      patch({0, 0, 1}, -25, -20, 0.003, 0.03),                       // 0 top of a ball: graspable
      patch({1, 0, 0}, -0.5, 0.5, 0.003, 0.03),                      // 1 flat wall patch: pushable
      patch({0, 0, 1}, -0.5, 0.5, 0.003, 0.03),                      // 2 flat up: placable
      patch(Vector3d(1, 0, 1), -0.5, 0.5, 0.003, 0.03),              // 3 flat 45 degrees: none
      patch({0, 0, 1}, -25, -20, 0.05, 0.2),                         // 4 convex but too big for the hand
      patch({0, 0, -1}, -25, -20, 0.003, 0.03)};                     // 5 convex facing down: not graspable
  Extraction out;
  patch_heuristics(patches, Vector3d::UnitZ(), armar3, PatchHeuristicParams{}, 0.5, out);
  auto t = tally(out);
  EXPECT_GT((t[{"G", 0}].second), 0.99);
  EXPECT_EQ((t[{"Sp", 0}].first), 0);
  EXPECT_GT((t[{"Ps", 1}].second), 0.99);
  EXPECT_EQ((t[{"G", 1}].first), 0);
  EXPECT_GT((t[{"Sp", 2}].second), 0.99);
  EXPECT_EQ((t[{"Ps", 2}].first), 0);
  for (const char* label : {"G", "Ps", "Sp"}) EXPECT_EQ((t[{label, 3}].first), 0) << label;
  EXPECT_EQ((t[{"G", 4}].first), 0);
  EXPECT_EQ((t[{"G", 5}].first), 0);
  for (const auto& a : out.affordances) {
    const Eigen::Matrix3d R = out.e1(a).rotation_matrix();
    const PatchObservation& p = patches[a.primitive];
    EXPECT_NEAR(R.col(2).dot(-p.normal), 1.0, 1e-9);  // z into the surface
    EXPECT_NEAR(R.col(1).dot(p.local_curvature_frame.rotation_matrix().col(1)), 1.0, 1e-9);  // y = LCF's y
  }
}
