// The affordance hierarchy's building blocks with closed-form expectations: the embodiments of
// Table I, the decision functions (eqs. 5-8), d(p, x, v) (eq. 2) on polygons, cylinders and
// spheres, the pair properties (eqs. 13-15), and the fundamental grasps (eqs. 9-10) they make.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "afford/affordance_hierarchy/embodiment.hpp"
#include "afford/affordance_hierarchy/properties.hpp"
#include "afford/common/decision.hpp"
#include "afford/common/error.hpp"
#include "shapes.hpp"

using namespace afford::affordance_hierarchy;
using namespace afford::decision;
using afford::domain::Primitive;
using afford::geometry::Pose3;
using Eigen::Vector3d;

namespace {

using afford::test::cylinder;
using afford::test::hand;

// A rectangle a x b in the world plane z = 0, normal up, centred at the origin.
Primitive rectangle(double a, double b) { return afford::test::rectangle(a, b); }

// A prismatic grasp pose on a vertical cylinder's surface: z into the grasp (towards the axis),
// x along the axis (the hand's breadth), y across (the span the fingers close over).
Pose3 grasp_on_vertical_cylinder(double r) {
  return hand(Vector3d(-r, 0, 0), Vector3d::UnitX(), Vector3d::UnitZ());
}

double g_pr(const Embodiment& e, const Primitive& p, const Pose3& pose) {
  const auto d = extents_at(p, pose);
  return gamma_t(e.hand_breadth, d.dx) * not_gamma_t(e.hand_span, d.dy);  // eq. 10
}
double g_pl(const Embodiment& e, const Primitive& p, const Pose3& pose) {
  const auto d = extents_at(p, pose);
  return gamma_t(e.hand_breadth, d.dx) * gamma_t(e.hand_length, d.dy);  // eq. 9
}

}  // namespace

TEST(Embodiment, ShippedFilesHoldTableI) {
  const auto armar3 = load_embodiment("armar3");
  EXPECT_DOUBLE_EQ(armar3.hand_length, 0.170);
  EXPECT_DOUBLE_EQ(armar3.hand_breadth, 0.100);
  EXPECT_DOUBLE_EQ(armar3.hand_span, 0.130);
  EXPECT_DOUBLE_EQ(armar3.shoulder(), 0.400);
  const auto armar4 = load_embodiment("armar4");
  EXPECT_DOUBLE_EQ(armar4.hand_breadth, 0.065);
  EXPECT_DOUBLE_EQ(armar4.hand_span, 0.100);
  const auto human = load_embodiment("human");
  EXPECT_DOUBLE_EQ(human.hand_length, 0.1971);
  EXPECT_NEAR(human.shoulder(), 0.258 * 1.75, 1e-12);
}

TEST(Embodiment, HumanShoulderScalesWithBodyHeight) {
  auto human = load_embodiment("human");
  human.body_height = 1.50;
  EXPECT_NEAR(human.shoulder(), 0.387, 1e-12);
  human.body_height = 2.00;
  EXPECT_NEAR(human.shoulder(), 0.516, 1e-12);
}

TEST(Embodiment, BadFilesNameTheFieldAndUnknownNamesTheKnownOnes) {
  const auto file = std::filesystem::temp_directory_path() / "afford_bad_embodiment.yaml";
  std::ofstream(file) << "name: crab\nhand_length: -0.1\n";
  try {
    load_embodiment(file.string());
    FAIL() << "accepted a negative hand length";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("hand_length"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
  try {
    load_embodiment("octopus");
    FAIL() << "accepted an unknown embodiment";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("armar3"), std::string::npos) << e.what();
  }
}

TEST(Decision, SigmoidsAndIntervals) {
  EXPECT_DOUBLE_EQ(sigm(1.0, 0.0, 0.0), 0.5);
  EXPECT_NEAR(gamma_t(0.10, 0.11), 1.0 / (1.0 + std::exp(-10.0)), 1e-12);  // 10 mm over: 1 - 4.5e-5
  EXPECT_NEAR(gamma_t(0.10, 0.09), 1.0 / (1.0 + std::exp(10.0)), 1e-12);
  EXPECT_NEAR(gamma_t(0.1, 0.12) + not_gamma_t(0.1, 0.12), 1.0, 1e-15);
  EXPECT_NEAR(gamma_r(1.0, 1.3) + not_gamma_r(1.0, 1.3), 1.0, 1e-15);
  // Delta^r_{0, pi/8}: ~1 at 0, 1/2 x ~1 at the interval's edge, ~0 far out.
  EXPECT_GT(delta_r(0.0, kEpsilon, 0.0), 0.999);
  EXPECT_NEAR(delta_r(0.0, kEpsilon, kEpsilon), 0.5, 1e-3);
  EXPECT_LT(delta_r(0.0, kEpsilon, M_PI / 2), 1e-3);
  // No overflow far from beta.
  EXPECT_EQ(gamma_t(0.0, 1e6), 1.0);
  EXPECT_EQ(gamma_t(0.0, -1e6), 0.0);
}

TEST(Extent, RectangleChordsAreSymmetric) {
  const auto p = rectangle(1.0, 0.5);
  EXPECT_NEAR(extent(p, {0, 0, 0}, Vector3d::UnitX()), 1.0, 1e-12);
  EXPECT_NEAR(extent(p, {0, 0, 0}, Vector3d::UnitY()), 0.5, 1e-12);
  EXPECT_NEAR(extent(p, {0.4, 0, 0}, Vector3d::UnitX()), 0.2, 1e-12);  // 0.1 to the nearer edge
  EXPECT_NEAR(extent(p, {0, 0, 0}, Vector3d(1, 1, 0)), std::sqrt(2.0) * 0.5, 1e-12);
  EXPECT_EQ(extent(p, {0.6, 0, 0}, Vector3d::UnitX()), 0.0);  // outside
  EXPECT_EQ(extent(p, {0, 0, 0}, Vector3d::UnitZ()), 0.0);    // the plane is thin
  // x above the plane is projected onto it.
  EXPECT_NEAR(extent(p, {0, 0, 0.02}, Vector3d::UnitX()), 1.0, 1e-12);
}

TEST(Extent, ConcavePolygonStopsAtTheNotch) {
  // An L: the square [0, 1]^2 without [0.5, 1]^2.
  Primitive p = rectangle(1, 1);
  p.boundary = {{0, 0, 0}, {1, 0, 0}, {1, 0.5, 0}, {0.5, 0.5, 0}, {0.5, 1, 0}, {0, 1, 0}};
  p.pose = Pose3();
  EXPECT_NEAR(extent(p, {0.25, 0.75, 0}, Vector3d::UnitX()), 0.5, 1e-12);  // 0.25 each way
  EXPECT_EQ(extent(p, {0.75, 0.75, 0}, Vector3d::UnitX()), 0.0);           // in the notch
  EXPECT_NEAR(extent(p, {0.25, 0.25, 0}, Vector3d::UnitX()), 0.5, 1e-12);
}

TEST(Extent, CylinderAndSphere) {
  const auto c = cylinder(0.015, 1.0);
  EXPECT_NEAR(extent(c, {-0.015, 0, 0}, Vector3d::UnitY()), 0.03, 1e-12);   // across: the diameter
  EXPECT_NEAR(extent(c, {-0.015, 0, 0}, Vector3d::UnitZ()), 1.0, 1e-12);    // along, at the middle
  EXPECT_NEAR(extent(c, {-0.015, 0, 0.3}, Vector3d::UnitZ()), 0.4, 1e-12);  // 0.2 to the nearer end
  EXPECT_NEAR(extent(c, {0, 0, 0}, Vector3d(1, 0, 1)), 0.03 * std::sqrt(2.0), 1e-12);
  Primitive s;
  s.type = Primitive::Type::Sphere;
  s.parameters = {0, 0, 0, 0.05};
  EXPECT_DOUBLE_EQ(extent(s, {0.05, 0, 0}, Vector3d::UnitY()), 0.1);
}

TEST(PairProperties, DistanceAngleAndUp) {
  const Pose3 a(Eigen::Quaterniond::Identity(), Vector3d(0, 0, 0));
  const Pose3 b(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitZ())), Vector3d(0.3, 0, 0.4));
  EXPECT_NEAR(pair_distance(a, b), 0.5, 1e-12);
  EXPECT_NEAR(pair_angle(a, b), M_PI, 1e-9);  // opposed x axes
  EXPECT_NEAR(pair_angle(a, a), 0.0, 1e-9);
  EXPECT_NEAR(pair_up(b, a, Vector3d::UnitZ()), std::acos(0.8), 1e-12);
  EXPECT_NEAR(pair_up(a, a, Vector3d::UnitZ()), M_PI / 2, 1e-12);
}

// Closed forms for ARMAR-III: G-Pr ~1 on a 3 cm handrail and ~0 on a 30 cm pillar;
// G-Pl ~1 on a floor.
TEST(FundamentalGrasps, PrismaticOnAHandrailNotOnAPillarPlatformOnAFloor) {
  const auto armar3 = load_embodiment("armar3");
  const auto rail = cylinder(0.015, 1.0);
  EXPECT_GT(g_pr(armar3, rail, grasp_on_vertical_cylinder(0.015)), 0.99);
  const auto pillar = cylinder(0.15, 2.0);
  EXPECT_LT(g_pr(armar3, pillar, grasp_on_vertical_cylinder(0.15)), 1e-6);
  // A hand flat on a 2 m x 2 m floor: z into the floor, y along the hand's length.
  const auto floor = rectangle(2.0, 2.0);
  const Pose3 palm_down(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())),
                        Vector3d(0.3, 0.2, 0));
  EXPECT_GT(g_pl(armar3, floor, palm_down), 0.99);
  // At the floor's edge the hand overhangs: no platform.
  const Pose3 at_edge(palm_down.rotation(), Vector3d(0.99, 0.0, 0));
  EXPECT_LT(g_pl(armar3, floor, at_edge), 1e-6);
  // A 5 cm strip is too narrow for a palm but fits a prismatic grasp across it.
  const auto strip = rectangle(1.0, 0.05);
  const Pose3 across(palm_down.rotation(), Vector3d(0, 0, 0));
  EXPECT_LT(g_pl(armar3, strip, across), 1e-6);
}

// Edges perception marks as occlusion or view boundaries do not end a chord (eq. 2): the surface
// may go on behind them.
TEST(Extent, OccludedEdgesDoNotBoundTheChord) {
  Primitive board = afford::test::rectangle(0.40, 0.20);  // x in [-0.2, 0.2], y in [-0.1, 0.1]
  const Vector3d x(0.15, 0.0, 0.0);
  EXPECT_NEAR(extent(board, x, Vector3d::UnitX()), 0.10, 1e-12);  // 5 cm to the edge x = 0.2
  // Edges: 0 bottom (y = -0.1), 1 right (x = 0.2), 2 top, 3 left. The right one occluded: the
  // chord along x is bounded by the left edge, 35 cm away.
  board.boundary_occluded = {0, 1, 0, 0};
  EXPECT_NEAR(extent(board, x, Vector3d::UnitX()), 0.70, 1e-12);
  EXPECT_NEAR(extent(board, x, Vector3d::UnitY()), 0.20, 1e-12);  // across: unchanged
  board.boundary_occluded = {0, 1, 0, 1};
  EXPECT_TRUE(std::isinf(extent(board, x, Vector3d::UnitX())));
}

TEST(Extent, ManyQueriesOfOneShapeAnswerAsOneQueryEach) {
  // A prepared ShapeQuery indexes the polygon's edges by the directions it is asked for again
  // and again; its answers must be those of a fresh query over every edge (the same arithmetic
  // on the same edges: equal, not near). A jagged 400-gon (radius 1-2 m, concave everywhere) with
  // every seventh edge occluded, asked along the four turns a plane's samples use and along
  // directions never repeated, inside and outside.
  Primitive p = rectangle(1, 1);
  p.boundary.clear();
  p.boundary_occluded.clear();
  constexpr int kVertices = 400;
  for (int k = 0; k < kVertices; ++k) {
    const double phi = 2.0 * M_PI * k / kVertices, r = 1.5 + 0.5 * std::sin(37.0 * phi) * std::cos(5.0 * phi);
    p.boundary.emplace_back(r * std::cos(phi), r * std::sin(phi), 0.0);
    p.boundary_occluded.push_back(k % 7 == 3);
  }
  const ShapeQuery prepared(p);
  std::uint64_t state = 12345;
  const auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  int inside = 0, unbounded = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vector3d t(4.4 * uniform() - 2.2, 4.4 * uniform() - 2.2, 0.0);
    const double turn = (k % 5 == 4) ? 2.0 * M_PI * uniform() : (k % 4) * M_PI / 4.0;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(turn, Vector3d::UnitZ()).toRotationMatrix();
    const auto got = prepared.extents_at(t, R);
    EXPECT_EQ(got.dx, extent(p, t, R.col(0))) << "query " << k;
    EXPECT_EQ(got.dy, extent(p, t, R.col(1))) << "query " << k;
    EXPECT_EQ(got.dz, 0.0);
    inside += got.dx > 0.0;
    unbounded += std::isinf(got.dx);
  }
  // The queries cover both sides of the boundary and chords that only occluded edges would end.
  EXPECT_GT(inside, 1000);
  EXPECT_LT(inside, 3500);
  EXPECT_GT(unbounded, 0);
}
