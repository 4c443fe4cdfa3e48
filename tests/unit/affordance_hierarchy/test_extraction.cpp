// S_red sampling (eq. 19) and extraction: sample counts and contact geometry in closed form, and
// the affordances a valve, a floor and a handrail yield, with the bimanual pruning bounds kept.
#include <gtest/gtest.h>

#include <set>

#include "afford/affordance_hierarchy/extraction.hpp"
#include "shapes.hpp"

using namespace afford::affordance_hierarchy;
using afford::perception::Primitive;
using Eigen::Vector3d;

TEST(Sampling, PlaneGridAndEdgeSamplesLieOnThePlaneFacingIntoIt) {
  const Primitive square = afford::test::rectangle(0.30, 0.30);
  std::vector<PoseSample> samples;
  ExtractionParams params;
  sample_poses(square, 0, params, samples);
  // Interior: 10 x 10 grid points (3 cm over 30 cm, half-step offset); edges: 10 per side; four
  // turns (pi/2) each.
  EXPECT_EQ(samples.size(), (100u + 40u) * 4u);
  for (const auto& s : samples) {
    EXPECT_NEAR(s.pose.translation().z(), 0.0, 1e-12);
    EXPECT_LE(std::abs(s.pose.translation().x()), 0.15);
    EXPECT_TRUE(s.pose.rotation_matrix().col(2).isApprox(-Vector3d::UnitZ(), 1e-12));  // into the plane
  }
}

TEST(Sampling, CylinderSamplesLieOnItsSurfaceFacingTheAxis) {
  const Primitive rail = afford::test::cylinder(0.02, 0.30);
  std::vector<PoseSample> samples;
  sample_poses(rail, 3, ExtractionParams{}, samples);
  // 10 rings along 30 cm, around: ceil(2 pi 2 cm / 3 cm) = 5, four turns.
  EXPECT_EQ(samples.size(), 10u * 5u * 4u);
  for (const auto& s : samples) {
    EXPECT_EQ(s.primitive, 3u);
    const Vector3d t = s.pose.translation();
    EXPECT_NEAR(std::hypot(t.x(), t.y()), 0.02, 1e-12);
    const Vector3d z = s.pose.rotation_matrix().col(2);
    EXPECT_NEAR(z.dot(-Vector3d(t.x(), t.y(), 0).normalized()), 1.0, 1e-12);
  }
}

TEST(Extraction, AValveYieldsBimanualTurnsAFloorSupportARailPrismaticGrasps) {
  const auto armar3 = load_embodiment("armar3");
  const Hierarchy hierarchy = Hierarchy::paper();
  ExtractionParams params;
  params.threshold = 0.7;
  const Extractor extractor(hierarchy, armar3, params);
  std::vector<Primitive> primitives = {afford::test::disc(0.20, 1.2),
                                       afford::test::rectangle(1.0, 1.0, Vector3d::UnitZ(), Vector3d::UnitX(),
                                                               Vector3d(2, 0, 0)),
                                       afford::test::cylinder(0.015, 0.8, Vector3d(0, 2, 1))};
  for (auto& p : primitives) p.up = Vector3d::UnitZ();
  std::vector<Extracted> out;
  ExtractionStats stats;
  extractor.extract(primitives, out, &stats, {"Bi-Tn", "Sp", "G-Pr", "Ln"});
  std::map<std::pair<std::string, std::uint32_t>, int> count;
  for (const auto& e : out) {
    EXPECT_GE(e.certainty, 0.7);
    ++count[{e.label, e.primitive}];
    if (e.label == "Bi-Tn") {
      ASSERT_TRUE(e.e2.has_value());
      // Opposed hands: x axes anti-parallel, the pair horizontal, both near the rim: G-Pr needs
      // the radial chord 2 (r - rho) below beta_S = 13 cm, so rho > 20 - 6.5 cm.
      EXPECT_LT(e.e1.rotation_matrix().col(0).dot(e.e2->rotation_matrix().col(0)), -0.9);
      EXPECT_LT(std::abs(e.e1.translation().z() - e.e2->translation().z()), 0.2 * 0.8);
      for (const auto& t : {e.e1.translation(), e.e2->translation()}) {
        EXPECT_GT(std::hypot(t.x(), t.z() - 1.2), 0.135);
      }
    }
  }
  EXPECT_GT((count[{"Bi-Tn", 0}]), 0);
  EXPECT_GT((count[{"Sp", 1}]), 100);  // the floor, away from its edges
  EXPECT_EQ((count[{"Sp", 0}]), 0);    // the valve is vertical
  EXPECT_GT((count[{"G-Pr", 2}]), 0);  // the 3 cm rail
  EXPECT_EQ((count[{"Ln", 1}]), 0);    // a floor is no wall
  EXPECT_GT(stats.pairs_evaluated, 0u);
  EXPECT_LE(stats.pairs_evaluated, stats.pairs_in_window);
}
