// The declarative hierarchy of Table II: closed-form certainties on simple primitives for
// ARMAR-III (Table II), products never above the affordances they multiply, the human
// embodiment scaling with H, and user-defined affordances in YAML with their errors.
#include <gtest/gtest.h>

#include <random>

#include "afford/affordance_hierarchy/compiled.hpp"
#include "afford/affordance_hierarchy/hierarchy.hpp"
#include "afford/common/error.hpp"
#include "shapes.hpp"

using namespace afford::affordance_hierarchy;
using afford::domain::Primitive;
using afford::geometry::Pose3;
using Eigen::Vector3d;

namespace {

using afford::test::disc;
using afford::test::hand;
using afford::test::rectangle;

const Hierarchy& paper() {
  static const Hierarchy h = Hierarchy::paper();
  return h;
}

}  // namespace

TEST(Hierarchy, HasTheWholeOfTableIIInItsLayers) {
  const std::vector<std::string> expected = {
      "G-Pl",  "G-Pr",    "G",       "Sp",    "Ln",         "Hd",         "Lf",         "Ps",
      "Tn",    "Bi-G-Pl", "Bi-G-Pr", "Bi-G",  "Bi-G-Al-Pl", "Bi-G-Al-Pr", "Bi-G-Op-Pl", "Bi-G-Op-Pr",
      "Bi-Sp", "Bi-Ln",   "Bi-Hd",   "Bi-Lf", "Bi-Ps",      "Bi-Tn"};
  EXPECT_EQ(paper().labels(), expected);
  const std::string printed = paper().print();
  for (const char* layer : {"F0\n", "L1\n", "L2\n", "L3\n", "L4\n"})
    EXPECT_NE(printed.find(layer), std::string::npos);
  EXPECT_NE(printed.find("Bi-Tn(p, e1, e2) = Bi-G-Op-Pr * circular(p)"), std::string::npos) << printed;
  EXPECT_EQ(paper().definition("Bi-Hd").layer, "L4");
}

TEST(Hierarchy, SupportOnAFloorLeanOnAWall) {
  const auto armar3 = load_embodiment("armar3");
  const Primitive floor = rectangle(2, 2, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::Zero());
  const Primitive wall = rectangle(2, 2, -Vector3d::UnitY(), Vector3d::UnitX(), Vector3d(0, 1, 1));
  const Pose3 on_floor = hand({0.2, 0.1, 0}, -Vector3d::UnitZ(), Vector3d::UnitX());
  const Pose3 on_wall = hand({0.2, 1, 1.1}, Vector3d::UnitY(), Vector3d::UnitX());
  EXPECT_GT(paper().certainty("Sp", floor, on_floor, armar3), 0.99);
  EXPECT_LT(paper().certainty("Sp", wall, on_wall, armar3), 1e-3);
  EXPECT_GT(paper().certainty("Ln", wall, on_wall, armar3), 0.99);
  EXPECT_LT(paper().certainty("Ln", floor, on_floor, armar3), 1e-3);
  // A 2 m x 2 m floor is far too big to push.
  EXPECT_LT(paper().certainty("Ps", floor, on_floor, armar3), 1e-6);
}

// A 40 cm valve wheel: two prismatic grasps 1 cm inside the rim, left and right (a horizontal
// pair 38 cm apart, within beta_L = 17 cm and beta_Sh = 40 cm). Each hand's x runs along the
// rim's tangent (d_x = 2 sqrt(r^2 - (r - 1 cm)^2) = 12.5 cm > beta_B), y radially (d_y = 2 cm <
// beta_S). Opposed x axes turn the wheel; aligned ones do not.
TEST(Hierarchy, BimanualTurnOnAValveNeedsOpposedHorizontalHands) {
  const auto armar3 = load_embodiment("armar3");
  const Primitive valve = disc(0.20, 1.2);
  const Vector3d into = Vector3d::UnitY();
  const Pose3 left = hand({-0.19, 0, 1.2}, into, Vector3d::UnitZ());
  const Pose3 right_opposed = hand({0.19, 0, 1.2}, into, -Vector3d::UnitZ());
  const Pose3 right_aligned = hand({0.19, 0, 1.2}, into, Vector3d::UnitZ());
  EXPECT_GT(paper().certainty("G-Pr", valve, left, armar3), 0.99);
  EXPECT_GT(paper().certainty("Bi-Tn", valve, left, right_opposed, armar3), 0.95);
  EXPECT_LT(paper().certainty("Bi-Tn", valve, left, right_aligned, armar3), 1e-3);
  // One above the other is not a horizontal pair.
  const Pose3 top = hand({0, 0, 1.39}, into, Vector3d::UnitX());
  const Pose3 bottom = hand({0, 0, 1.01}, into, -Vector3d::UnitX());
  EXPECT_LT(paper().certainty("Bi-Tn", valve, top, bottom, armar3), 1e-3);
  // A square plate (circular = 0) does not turn.
  const Primitive plate = disc(0.20, 1.2, 0.0);
  EXPECT_EQ(paper().certainty("Bi-Tn", plate, left, right_opposed, armar3), 0.0);
}

// Lf bounds the object's size (lambda_2 = 0.40 m along the hand's x, lambda_3 = 0.30 m along z):
// a 12 cm can and the rim of a 30 cm box are lifted with one hand; a 1 m x 0.8 m table top is
// not, at its corner or slantwise over its rim either, where the symmetric d_x (eq. 2) is short
// but the table is as large as ever.
TEST(Hierarchy, LiftIsForObjectsSmallAlongTheHandNotForTheCornersOfLargeOnes) {
  const auto armar3 = load_embodiment("armar3");
  const Primitive can = afford::test::cylinder(0.033, 0.12, Vector3d(0, 0, 0.81));
  // Around the can: z into the axis, x along it (d_y across = the 6.6 cm diameter < beta_S).
  const Pose3 around = hand({-0.033, 0, 0.81}, Vector3d::UnitX(), Vector3d::UnitZ());
  EXPECT_GT(paper().certainty("G-Pr", can, around, armar3), 0.99);
  EXPECT_GT(paper().certainty("Lf", can, around, armar3), 0.99);
  EXPECT_NEAR(size_along(can, Vector3d::UnitZ()), 0.12, 1e-12);
  EXPECT_NEAR(size_along(can, Vector3d::UnitX()), 0.066, 1e-12);
  EXPECT_NEAR(size_along(can, Vector3d(1, 0, 1).normalized()), (0.12 + 0.066) / std::sqrt(2.0), 1e-12);
  // Box and table tops: a hand over the rim 1 cm inside the edge, x along the edge.
  const Primitive box = rectangle(0.30, 0.20);
  const Pose3 box_rim = hand({0.0, -0.09, 0}, -Vector3d::UnitZ(), Vector3d::UnitX());
  EXPECT_GT(paper().certainty("G-Pr", box, box_rim, armar3), 0.99);
  EXPECT_GT(paper().certainty("Lf", box, box_rim, armar3), 0.99);
  const Primitive table = rectangle(1.0, 0.8);
  const Pose3 table_rim = hand({0.0, -0.39, 0}, -Vector3d::UnitZ(), Vector3d::UnitX());
  const Pose3 near_corner = hand({0.44, -0.39, 0}, -Vector3d::UnitZ(), Vector3d::UnitX());
  EXPECT_GT(paper().certainty("G-Pr", table, near_corner, armar3), 0.99);  // d_x = 12 cm, d_y = 2 cm
  EXPECT_NEAR(extents_at(table, near_corner).dx, 0.12, 1e-9);
  EXPECT_NEAR(extents_at(table, near_corner).size_x(), 1.0, 1e-9);
  EXPECT_LT(paper().certainty("Lf", table, table_rim, armar3), 1e-6);
  EXPECT_LT(paper().certainty("Lf", table, near_corner, armar3), 1e-6);
  // Slantwise, 4.5 cm inside the rim at x = 0.5, x at 32 degrees to the rim: d_x = 17 cm, d_y
  // = 10.6 cm (a grasp over the rim), and the table measures 1.21 m along x.
  const Vector3d slant(0.53, 0.848, 0);
  const Pose3 slantwise = hand({0.455, 0.0, 0}, -Vector3d::UnitZ(), slant);
  EXPECT_NEAR(extents_at(table, slantwise).dy, 2 * 0.045 / 0.848 * slant.norm(), 1e-6);
  EXPECT_GT(paper().certainty("G-Pr", table, slantwise, armar3), 0.99);
  EXPECT_NEAR(extents_at(table, slantwise).size_x(), (0.53 * 1.0 + 0.848 * 0.8) / slant.norm(), 1e-9);
  EXPECT_LT(paper().certainty("Lf", table, slantwise, armar3), 1e-6);
  // A box seen beside another (the edge where they meet an occlusion boundary) measures what is
  // seen of it.
  Primitive beside = box;
  beside.boundary_occluded = {0, 1, 0, 0};
  EXPECT_GT(paper().certainty("Lf", beside, box_rim, armar3), 0.99);
}

TEST(Hierarchy, HumanShoulderLengthScalesTheBimanualWindow) {
  auto human = load_embodiment("human");
  const Primitive table = rectangle(2, 1, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::Zero());
  const Pose3 a = hand({-0.21, 0, 0}, -Vector3d::UnitZ(), Vector3d::UnitX());
  const Pose3 b = hand({0.21, 0, 0}, -Vector3d::UnitZ(), Vector3d::UnitX());  // 42 cm apart
  human.body_height = 1.90;                                                   // beta_Sh = 0.49 m
  EXPECT_GT(paper().certainty("Bi-Sp", table, a, b, human), 0.99);
  human.body_height = 1.50;  // beta_Sh = 0.387 m
  EXPECT_LT(paper().certainty("Bi-Sp", table, a, b, human), 1e-6);
}

// Table II's products: no certainty exceeds a lower certainty it multiplies, on random poses.
TEST(Hierarchy, ProductsNeverExceedTheirInputs) {
  const auto armar3 = load_embodiment("armar3");
  const std::vector<Primitive> primitives = {
      disc(0.2, 1.0), rectangle(0.3, 0.2, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::Zero())};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::size_t checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Primitive& p = primitives[trial % 2];
    const Vector3d c = p.pose.translation();
    const Pose3 e1 = hand(c + Vector3d(u(rng), u(rng), u(rng)) * 0.5, Vector3d(u(rng), u(rng), u(rng)),
                          Vector3d(u(rng), u(rng), u(rng)));
    const Pose3 e2 = hand(c + Vector3d(u(rng), u(rng), u(rng)), Vector3d(u(rng), u(rng), u(rng)),
                          Vector3d(u(rng), u(rng), u(rng)));
    for (const auto& label : paper().labels()) {
      const Definition& d = paper().definition(label);
      const double value = d.hands == 1 ? paper().certainty(label, p, e1, armar3)
                                        : paper().certainty(label, p, e1, e2, armar3);
      EXPECT_GE(value, 0.0);
      EXPECT_LE(value, 1.0);
      for (const auto& t : d.product) {
        if (t.kind == Term::Kind::Affordance) {
          const double lower = d.hands == 1 ? paper().certainty(t.name, p, e1, armar3)
                                            : paper().certainty(t.name, p, e1, e2, armar3);
          EXPECT_LE(value, lower + 1e-12) << label << " > " << t.name;
          ++checked;
        } else if (t.kind == Term::Kind::Each) {
          EXPECT_LE(value, paper().certainty(t.name, p, e1, armar3) + 1e-12) << label;
          EXPECT_LE(value, paper().certainty(t.name, p, e2, armar3) + 1e-12) << label;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 1000u);
}

TEST(Hierarchy, UserAffordancesComposeWithoutRecompiling) {
  Hierarchy h = Hierarchy::paper();
  h.add_yaml(R"(
- label: Sit
  layer: L2
  description: a seat is a support at least 30 cm deep
  product:
    - {affordance: Sp}
    - {gamma_t: dy, beta: 0.30}
)",
             "user.yaml");
  const auto armar3 = load_embodiment("armar3");
  const Primitive stool = rectangle(0.4, 0.4, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d(0, 0, 0.45));
  const Primitive step = rectangle(0.6, 0.2, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d(0, 0, 0.2));
  const Pose3 on = hand({0, 0, 0.45}, -Vector3d::UnitZ(), Vector3d::UnitX());
  const Pose3 on_step = hand({0, 0, 0.2}, -Vector3d::UnitZ(), Vector3d::UnitX());
  EXPECT_GT(h.certainty("Sit", stool, on, armar3), 0.99);
  EXPECT_LT(h.certainty("Sit", step, on_step, armar3), 1e-6);  // 20 cm deep: a step, not a seat
  EXPECT_NE(h.print().find("Sit(p, e) = Sp * gamma_t[0.30](dy)"), std::string::npos) << h.print();
}

TEST(Hierarchy, BadDefinitionsNameFileLineAndProblem) {
  auto error_of = [](const std::string& yaml) {
    Hierarchy h = Hierarchy::paper();
    try {
      h.add_yaml(yaml, "user.yaml");
    } catch (const afford::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of("- {label: X, product: [{affordance: Nope}]}").find("unknown affordance 'Nope'"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: G-Pl, product: [{score: planar}]}").find("already defined"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: X, product: [{gamma_t: width}]}").find("unknown property 'width'"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: X, product: [{gamma_t: dx, beta: tall}]}").find("unknown threshold 'tall'"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: X, hands: 2, product: [{gamma_t: dx}]}").find("one-hand property"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: X, hands: 2, product: [{affordance: G-Pl}]}").find("use 'each'"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: X, product: [{gamma_t: pair_distance}]}").find("needs hands: 2"),
            std::string::npos);
  EXPECT_NE(error_of("- {label: A, product: [{affordance: B}]}\n- {label: B, product: [{affordance: A}]}")
                .find("cyclic"),
            std::string::npos);
  const std::string bad_line =
      error_of("- {label: Ok, product: [{score: planar}]}\n- {label: Y, product: [{frobnicate: dx}]}");
  EXPECT_NE(bad_line.find("user.yaml:2"), std::string::npos) << bad_line;
  // A failed file adds nothing.
  Hierarchy h = Hierarchy::paper();
  EXPECT_THROW(
      h.add_yaml("- {label: Ok, product: [{score: planar}]}\n- {label: Z, product: [{affordance: Nope}]}",
                 "u"),
      afford::InvalidInput);
  EXPECT_FALSE(h.contains("Ok"));
  // Nor when the bad definition is malformed rather than unresolved, or repeats one of the file.
  EXPECT_THROW(
      h.add_yaml("- {label: Ok, product: [{score: planar}]}\n- {label: Y, product: [{frobnicate: dx}]}", "u"),
      afford::InvalidInput);
  EXPECT_FALSE(h.contains("Ok"));
  EXPECT_NE(error_of("- {label: Ok, product: [{score: planar}]}\n- {label: Ok, product: [{score: planar}]}")
                .find("user.yaml:2: affordance 'Ok' is already defined"),
            std::string::npos);
  EXPECT_THROW(h.certainty("Bi-Tn", Primitive{}, Pose3(), load_embodiment("armar3")), afford::InvalidInput);
}

// Pruning at a floor (compiled.hpp) changes no certainty at or above it and only zeroes the
// others, on random hand pairs around a valve and a floor.
TEST(Hierarchy, PruningAtAFloorKeepsEveryCertaintyAboveIt) {
  const auto armar3 = load_embodiment("armar3");
  const CompiledHierarchy compiled(paper(), armar3);
  std::vector<Primitive> primitives = {disc(0.2, 1.0), rectangle(1.0, 1.0)};
  for (auto& p : primitives) p.up = Vector3d::UnitZ();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const std::size_t n = compiled.size();
  std::size_t above = 0, below = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Primitive& p = primitives[trial % 2];
    const auto bound = compiled.bind(p);
    const Vector3d c = p.pose.translation();
    const Vector3d z = -p.normal();
    // Hands in the primitive's plane, their x axes at random in it, as S_red samples them.
    auto random_hand = [&] {
      const Vector3d x = z.cross(Vector3d(u(rng), u(rng), u(rng))).normalized();
      return hand(c + p.pose.rotation_matrix() * Vector3d(u(rng), u(rng), 0), z, x);
    };
    const Pose3 e1 = random_hand(), e2 = random_hand();
    const CompiledHierarchy::Hand h1{e1.translation(), e1.rotation_matrix().col(0)};
    const CompiledHierarchy::Hand h2{e2.translation(), e2.rotation_matrix().col(0)};
    for (const double floor : {0.5, 0.9}) {
      std::vector<double> u1(n), u2(n), pair(n), u1f(n), u2f(n), pairf(n);
      compiled.unimanual(bound, extents_at(p, e1), 0.0, u1.data());
      compiled.unimanual(bound, extents_at(p, e2), 0.0, u2.data());
      compiled.bimanual(bound, u1.data(), u2.data(), h1, h2, 0.0, pair.data());
      compiled.unimanual(bound, extents_at(p, e1), floor, u1f.data());
      compiled.unimanual(bound, extents_at(p, e2), floor, u2f.data());
      compiled.bimanual(bound, u1f.data(), u2f.data(), h1, h2, floor, pairf.data());
      for (std::size_t i = 0; i < n; ++i) {
        const double exact = compiled.hands(i) == 1 ? u1[i] : pair[i];
        const double pruned = compiled.hands(i) == 1 ? u1f[i] : pairf[i];
        if (exact >= floor) {
          EXPECT_EQ(pruned, exact) << paper().labels()[i];
          ++above;
        } else {
          EXPECT_EQ(pruned, 0.0) << paper().labels()[i];
          ++below;
        }
      }
    }
  }
  EXPECT_GT(above, 1000u);  // both sides are exercised
  EXPECT_GT(below, 1000u);
}
