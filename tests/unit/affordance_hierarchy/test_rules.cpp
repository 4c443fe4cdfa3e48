// The whole-body paper's rule set as an extractor: its Table I on primitives, with closed-form
// cases for each rule and its EEF.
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
      with_area(rectangle(1.0, 1.0), 1.0),                                                   // 0 floor
      with_area(rectangle(2.0, 1.0, Vector3d::UnitX(), Vector3d::UnitY(), {1, 0, 1}), 2.0),  // 1 wall
      with_area(rectangle(0.1, 0.08, Vector3d::UnitX(), Vector3d::UnitY(), {0, 1, 0.5}),
                0.008),                                                  // 2 box side
      with_area(afford::test::cylinder(0.015, 0.8, {0, 2, 1}), 0.0),     // 3 rail
      with_area(afford::test::cylinder(0.035, 0.12, {0, 3, 0.8}), 0.0),  // 4 can
      with_area(rectangle(1.0, 1.0, Vector3d(1, 0, 1).normalized(), Vector3d::UnitY()),
                1.0)};  // 5 45-degree ramp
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
