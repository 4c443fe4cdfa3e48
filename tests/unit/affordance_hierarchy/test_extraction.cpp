// S_red sampling (eq. 19) and extraction: sample counts and contact geometry in closed form, and
// the affordances a valve, a floor and a handrail yield, with the bimanual pruning bounds kept.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <tuple>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/common/error.hpp"
#include "shapes.hpp"

using namespace afford::affordance_hierarchy;
using afford::domain::Primitive;
using afford::geometry::Pose3;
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
  // 9 rings along 30 cm, every 3 cm from the middle (z = 0, +-3, ..., +-12 cm), around:
  // ceil(2 pi 2 cm / 3 cm) = 5, four turns.
  EXPECT_EQ(samples.size(), 9u * 5u * 4u);
  bool middle = false;
  for (const auto& s : samples) {
    EXPECT_EQ(s.primitive, 3u);
    const Vector3d t = s.pose.translation();
    EXPECT_LE(std::abs(t.z()), 0.12 + 1e-12);
    EXPECT_NEAR(std::remainder(t.z(), 0.03), 0.0, 1e-12);
    middle = middle || std::abs(t.z()) < 1e-12;
    EXPECT_NEAR(std::hypot(t.x(), t.y()), 0.02, 1e-12);
    const Vector3d z = s.pose.rotation_matrix().col(2);
    EXPECT_NEAR(z.dot(-Vector3d(t.x(), t.y(), 0).normalized()), 1.0, 1e-12);
  }
  EXPECT_TRUE(middle);  // the cross-section where the chord along the axis is longest
}

namespace {

// A 20 cm valve at 1.2 m, a 1 m square floor at x = 2 m and a 1.5 cm rail 0.8 m long, z up.
std::vector<Primitive> valve_floor_rail() {
  std::vector<Primitive> primitives = {
      afford::test::disc(0.20, 1.2),
      afford::test::rectangle(1.0, 1.0, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d(2, 0, 0)),
      afford::test::cylinder(0.015, 0.8, Vector3d(0, 2, 1))};
  for (auto& p : primitives) p.up = Vector3d::UnitZ();
  return primitives;
}

// Table II for ARMAR-III, reporting certainties at or above `threshold`.
struct PaperExtractor {
  Hierarchy hierarchy = Hierarchy::paper();
  Extractor extractor;
  explicit PaperExtractor(double threshold)
      : extractor(hierarchy, load_embodiment("armar3"), at(threshold)) {}
  static ExtractionParams at(double threshold) {
    ExtractionParams params;
    params.threshold = threshold;
    return params;
  }
};

}  // namespace

TEST(Extraction, AValveYieldsBimanualTurnsAFloorSupportARailPrismaticGrasps) {
  const PaperExtractor paper(0.7);
  const Extractor& extractor = paper.extractor;
  const std::vector<Primitive> primitives = valve_floor_rail();
  Extraction out;
  extractor.extract(primitives, out, {"Bi-Tn", "Sp", "G-Pr", "Ln"});
  const ExtractionStats& stats = out.stats;
  std::map<std::pair<std::string, std::uint32_t>, int> count;
  for (const auto& e : out.affordances) {
    EXPECT_GE(e.certainty, 0.7);
    ++count[{out.label(e), e.primitive}];
    EXPECT_EQ(out.poses[e.e1].primitive, e.primitive);
    if (out.label(e) == "Bi-Tn") {
      ASSERT_TRUE(e.bimanual());
      const Pose3 &e1 = out.e1(e), &e2 = out.e2(e);
      // Opposed hands: x axes anti-parallel, the pair horizontal, both near the rim: G-Pr needs
      // the radial chord 2 (r - rho) below beta_S = 13 cm, so rho > 20 - 6.5 cm.
      EXPECT_LT(e1.rotation_matrix().col(0).dot(e2.rotation_matrix().col(0)), -0.9);
      EXPECT_LT(std::abs(e1.translation().z() - e2.translation().z()), 0.2 * 0.8);
      for (const auto& t : {e1.translation(), e2.translation()}) {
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

// A valve's handwheel seen as the ring it is (an 18 cm torus of 1.5 cm tube): the hands close on
// the rim and only there — every Tn and Bi-Tn hand lies on the tube's surface (d(p, x, v) across
// the tube is its 3 cm diameter, below beta_S; along the tangent 2 sqrt(19.5^2 - 18^2) = 15 cm,
// above beta_B) — the bimanual turns are opposed, horizontal pairs, and no platform grasp fits
// the 3 cm tube.
TEST(Extraction, ARingIsTurnedWithBothHandsOnItsRim) {
  const PaperExtractor paper(0.7);
  const Extractor& extractor = paper.extractor;
  const double R = 0.18, r = 0.015;
  const std::vector<Primitive> primitives = {afford::test::ring(R, r, 1.2)};
  Extraction out;
  extractor.extract(primitives, out, {"Tn", "Bi-Tn", "G-Pl"});
  std::map<std::string, int> count;
  for (const auto& e : out.affordances) {
    ++count[out.label(e)];
    std::vector<Pose3> hands = {out.e1(e)};
    if (e.bimanual()) hands.push_back(out.e2(e));
    for (const Pose3& hand : hands) {
      const Vector3d t = hand.translation();
      EXPECT_NEAR(std::hypot(std::hypot(t.x(), t.z() - 1.2) - R, t.y()), r, 1e-9)
          << out.label(e) << " at " << t.transpose();
    }
    if (out.label(e) == "Bi-Tn") {
      EXPECT_LT(hands[0].rotation_matrix().col(0).dot(hands[1].rotation_matrix().col(0)), -0.9);
      // Horizontal: eq. 15's up(e1, e2) within epsilon = pi / 8 of pi / 2, a few degrees more
      // where the sigmoids at the threshold allow.
      const Vector3d d = hands[0].translation() - hands[1].translation();
      EXPECT_LT(std::asin(std::abs(d.z()) / d.norm()), M_PI / 8 + 5.0 * M_PI / 180.0);
    }
  }
  EXPECT_GT(count["Tn"], 20);
  EXPECT_GT(count["Bi-Tn"], 0);
  EXPECT_EQ(count["G-Pl"], 0);
  // The extents the certainties read: across the tube and along the ring's tangent.
  const Vector3d top(0, -r, 1.2 + R);  // the front of the tube at the top of the ring
  EXPECT_NEAR(extent(primitives[0], top, Vector3d::UnitZ()), 2 * r, 1e-6);
  EXPECT_NEAR(extent(primitives[0], top, Vector3d::UnitX()), 2 * std::sqrt((R + r) * (R + r) - R * R), 1e-6);
  EXPECT_NEAR(extent(primitives[0], top, Vector3d::UnitY()), 2 * r, 1e-6);
}

// The pruned extraction (pairs from the grid of cells, the distance window and G(e1) G(e2)
// bounds, certainties pruned at the threshold) reports exactly what evaluating every label on
// every sample and every pair of pair samples exactly, then thresholding, reports.
TEST(Extraction, PrunedExtractionReportsExactlyWhatBruteForceReports) {
  const auto armar3 = load_embodiment("armar3");
  const Hierarchy hierarchy = Hierarchy::paper();
  ExtractionParams params;
  params.threshold = 0.6;
  const Extractor extractor(hierarchy, armar3, params);
  std::vector<Primitive> primitives = {
      afford::test::disc(0.20, 1.2),
      afford::test::rectangle(0.6, 0.45, Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d(2, 0, 0.7)),
      afford::test::cylinder(0.015, 0.8, Vector3d(0, 2, 1))};
  for (auto& p : primitives) p.up = Vector3d::UnitZ();
  Extraction out;
  extractor.extract(primitives, out);
  const ExtractionStats& stats = out.stats;

  using Key = std::tuple<std::string, std::uint32_t, std::vector<double>>;
  auto key = [](const std::string& label, std::uint32_t primitive, const Pose3& e1, const Pose3* e2) {
    std::vector<double> v(e1.translation().data(), e1.translation().data() + 3);
    for (int k = 0; k < 4; ++k) v.push_back(e1.rotation().coeffs()[k]);
    if (e2 != nullptr) {
      v.insert(v.end(), e2->translation().data(), e2->translation().data() + 3);
      for (int k = 0; k < 4; ++k) v.push_back(e2->rotation().coeffs()[k]);
    }
    return Key{label, primitive, v};
  };
  std::map<Key, double> expected, got;
  const CompiledHierarchy compiled(hierarchy, armar3);
  const std::size_t n = compiled.size();
  ExtractionParams pair_params = params;
  pair_params.step = params.pair_step;
  std::size_t pairs = 0;
  for (std::uint32_t index = 0; index < primitives.size(); ++index) {
    const Primitive& p = primitives[index];
    const auto bound = compiled.bind(p);
    std::vector<PoseSample> samples, pair_samples;
    sample_poses(p, index, params, samples);
    sample_poses(p, index, pair_params, pair_samples);
    std::vector<double> values(n);
    for (const auto& s : samples) {
      compiled.unimanual(bound, extents_at(p, s.pose), 0.0, values.data());
      for (std::size_t i = 0; i < n; ++i) {
        if (compiled.hands(i) == 1 && values[i] >= params.threshold) {
          expected[key(hierarchy.labels()[i], index, s.pose, nullptr)] = values[i];
        }
      }
    }
    std::vector<std::vector<double>> u(pair_samples.size(), std::vector<double>(n));
    for (std::size_t k = 0; k < pair_samples.size(); ++k) {
      compiled.unimanual(bound, extents_at(p, pair_samples[k].pose), 0.0, u[k].data());
    }
    for (std::size_t i = 0; i < pair_samples.size(); ++i) {
      for (std::size_t j = i + 1; j < pair_samples.size(); ++j, ++pairs) {
        const Pose3& e1 = pair_samples[i].pose;
        const Pose3& e2 = pair_samples[j].pose;
        compiled.bimanual(bound, u[i].data(), u[j].data(), {e1.translation(), e1.rotation_matrix().col(0)},
                          {e2.translation(), e2.rotation_matrix().col(0)}, 0.0, values.data());
        for (std::size_t b = 0; b < n; ++b) {
          if (compiled.hands(b) == 2 && values[b] >= params.threshold) {
            expected[key(hierarchy.labels()[b], index, e1, &e2)] = values[b];
          }
        }
      }
    }
  }
  for (const auto& e : out.affordances) {
    got[key(out.label(e), e.primitive, out.e1(e), e.bimanual() ? &out.e2(e) : nullptr)] = e.certainty;
  }
  EXPECT_EQ(got.size(), out.affordances.size());  // nothing reported twice
  ASSERT_EQ(got.size(), expected.size());
  for (const auto& [k, c] : expected) {
    ASSERT_TRUE(got.count(k)) << std::get<0>(k) << " on primitive " << std::get<1>(k);
    // Equal up to rounding: extraction reuses the chord along v for -v (the same line).
    EXPECT_NEAR(got[k], c, 1e-12) << std::get<0>(k);
  }
  std::size_t bimanual = 0;
  for (const auto& e : out.affordances) bimanual += e.bimanual();
  EXPECT_GT(bimanual, 50u);                     // the valve's turns and the board's bimanual grasps
  EXPECT_LT(stats.pairs_evaluated, pairs / 4);  // the bounds prune most pairs
}

// Where the robot can act: on a 12 m x 12 m floor, a 2.5 m action radius around a base at
// (1, 0) keeps the full-resolution samples (and every bimanual pair pose) within 2.5 m, the
// count that area's share (pi 2.5^2 / 144, give or take the circle's 3 cm staircase); the
// certainties there are exactly those of the uncropped run; beyond it far_step samples only.
TEST(Extraction, AnActionRadiusKeepsFullResolutionWhereTheRobotCanAct) {
  const auto armar3 = load_embodiment("armar3");
  const Hierarchy hierarchy = Hierarchy::paper();
  std::vector<Primitive> floor = {afford::test::rectangle(12.0, 12.0)};
  floor[0].up = Vector3d::UnitZ();
  const Eigen::Vector2d base(1.0, 0.0);
  ExtractionParams everywhere;
  ExtractionParams near = everywhere;
  near.action_radius = 2.5;
  ExtractionParams coarse = near;
  coarse.far_step = 0.3;
  Extraction all, cropped, with_far;
  Extractor(hierarchy, armar3, everywhere).extract(floor, all, {"Sp", "Bi-Sp"}, base);
  Extractor(hierarchy, armar3, near).extract(floor, cropped, {"Sp", "Bi-Sp"}, base);
  Extractor(hierarchy, armar3, coarse).extract(floor, with_far, {"Sp", "Bi-Sp"}, base);

  const double share = M_PI * 2.5 * 2.5 / 144.0;
  EXPECT_NEAR(double(cropped.stats.samples) / double(all.stats.samples), share, 0.01);
  EXPECT_LT(cropped.stats.pair_samples, all.stats.pair_samples);
  for (const auto& s : cropped.poses) EXPECT_LE((s.pose.translation().head<2>() - base).norm(), 2.5 + 1e-9);
  // The same certainties at the same poses.
  std::map<std::tuple<std::uint32_t, long, long, long>, double> reference;
  const auto key = [](const Extraction& e, const Extraction::Affordance& a) {
    const Vector3d t = e.e1(a).translation();
    const Vector3d x = e.e1(a).rotation_matrix().col(0);
    return std::make_tuple(a.label, std::lround(t.x() * 1000), std::lround(t.y() * 1000),
                           std::lround(std::atan2(x.y(), x.x()) * 1000));
  };
  for (const auto& a : all.affordances)
    if (!a.bimanual()) reference[key(all, a)] = a.certainty;
  std::size_t compared = 0;
  for (const auto& a : cropped.affordances) {
    if (a.bimanual()) continue;
    const auto it = reference.find(key(cropped, a));
    ASSERT_NE(it, reference.end()) << "a pose the uncropped run does not have";
    EXPECT_DOUBLE_EQ(a.certainty, it->second);
    ++compared;
  }
  EXPECT_GT(compared, 1000u);
  // far_step: beyond the radius, samples 0.3 m apart; within it, as without.
  std::size_t far = 0;
  for (const auto& s : with_far.poses) far += (s.pose.translation().head<2>() - base).norm() > 2.5 ? 1 : 0;
  // Four turns of one interior sample per 0.3 m x 0.3 m cell beyond the radius, and of one edge
  // sample per 0.3 m of the 48 m boundary (all of it beyond).
  const double far_positions = (144.0 - M_PI * 2.5 * 2.5) / (0.3 * 0.3) + 48.0 / 0.3;
  EXPECT_NEAR(double(far) / 4.0, far_positions, 0.05 * far_positions);
  EXPECT_EQ(with_far.stats.pair_samples, cropped.stats.pair_samples) << "no pairs beyond the radius";
}

// Actions: a floor's support samples (a grid at four turns) are one action; a rail's prismatic
// grasps are one action per side of the rail the hand comes from, each spanning the rail; every
// sample is in exactly one action of its own label and primitive, and each action keeps its most
// certain sample first and the rest spread over its region (or inside a task's region).
TEST(Actions, AFloorIsOneSupportActionARailAFewGraspsEachSampleInOne) {
  const auto armar3 = load_embodiment("armar3");
  const Hierarchy hierarchy = Hierarchy::paper();
  const Extractor extractor(hierarchy, armar3, ExtractionParams{});
  const std::vector<Primitive> primitives = valve_floor_rail();
  Extraction out;
  extractor.extract(primitives, out, {"Bi-Tn", "Sp", "G-Pr"});
  ActionParams params;
  std::vector<Action> actions;
  group_actions(out, params, actions);
  std::size_t total = 0;
  std::map<std::pair<std::string, std::uint32_t>, std::vector<const Action*>> by;
  for (const auto& a : actions) {
    total += a.size;
    ASSERT_FALSE(a.samples.empty());
    EXPECT_LE(a.samples.size(), std::min<std::size_t>(a.size, params.max_samples));
    for (std::uint32_t i : a.samples) {
      EXPECT_EQ(out.affordances[i].label, a.label);
      EXPECT_EQ(out.affordances[i].primitive, a.primitive);
      EXPECT_EQ(out.affordances[i].bimanual(), a.bimanual);
      EXPECT_LE(out.affordances[i].certainty, out.affordances[a.samples[0]].certainty);
    }
    by[{out.labels[a.label], a.primitive}].push_back(&a);
  }
  EXPECT_EQ(total, out.affordances.size());
  // The floor: one support action, its samples spread so that every support sample lies within
  // 25 cm of one kept (24 over a square metre leave about 20 cm between them).
  ASSERT_EQ((by[{"Sp", 1}].size()), 1u);
  const Action& floor = *by[{"Sp", 1}][0];
  EXPECT_EQ(floor.samples.size(), params.max_samples);
  for (const auto& e : out.affordances) {
    if (out.label(e) != "Sp" || e.primitive != 1) continue;
    double nearest = 1e9;
    for (std::uint32_t k : floor.samples)
      nearest =
          std::min(nearest, (out.e1(out.affordances[k]).translation() - out.e1(e).translation()).norm());
    EXPECT_LT(nearest, 0.25);
  }
  // The 1.5 cm rail: sampled every 3 cm around, its grasp axes 120 deg apart, so one action per
  // side, each along the whole 80 cm rail.
  const auto& rail = by[{"G-Pr", 2}];
  ASSERT_FALSE(rail.empty());
  EXPECT_LE(rail.size(), 4u);
  double span = 0.0;
  for (const Action* a : rail) {
    for (std::uint32_t i : a->samples)
      for (std::uint32_t j : a->samples)
        span = std::max(
            span,
            (out.e1(out.affordances[i]).translation() - out.e1(out.affordances[j]).translation()).norm());
  }
  EXPECT_GT(span, 0.6);
  // The valve's turns: bimanual families, fewer than their pairs.
  const auto& turns = by[{"Bi-Tn", 0}];
  ASSERT_FALSE(turns.empty());
  std::size_t pairs = 0;
  for (const Action* a : turns) {
    EXPECT_TRUE(a->bimanual);
    pairs += a->size;
  }
  EXPECT_LT(turns.size(), pairs);
  // A task's region over one corner of the floor: the floor keeps samples from inside it only.
  const Eigen::AlignedBox3d corner(Vector3d(1.5, -0.5, -0.1), Vector3d(2.0, 0.0, 0.1));
  group_actions(out, params, actions, &corner);
  bool found = false;
  for (const auto& a : actions) {
    if (out.labels[a.label] != "Sp" || a.primitive != 1) continue;
    found = true;
    for (std::uint32_t i : a.samples) EXPECT_TRUE(corner.contains(out.e1(out.affordances[i]).translation()));
  }
  EXPECT_TRUE(found);
  ActionParams bad;
  bad.link_factor = 0.0;
  EXPECT_THROW(bad.validate(), afford::InvalidInput);
}
