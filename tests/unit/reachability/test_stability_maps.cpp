// Stability maps: eq. 9 against hand computations, the builder's verdicts on hand-built
// configurations, determinism and refinement, the file format's round trip and its refusals,
// and eqs. 12-14 on a hand-made map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <thread>

#include "afford/common/binary_file.hpp"
#include "afford/common/error.hpp"
#include "afford/common/hash.hpp"
#include "afford/reachability/map_builder.hpp"
#include "afford/reachability/map_render.hpp"
#include "afford/reachability/map_tools.hpp"
#include "afford/reachability/reachable.hpp"
#include "afford/reachability/stance.hpp"
#include "humanoid.hpp"
#include "test_support.hpp"

namespace ra = afford::reachability;
namespace robot = afford::robot;
using afford::geometry::Pose3;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
const std::string& kHumanoid = afford::test::humanoid_path();
using afford::test::humanoid;

// A small, coarse map that builds in about a second: what the tests need of a real one.
ra::MapBuildParams small_params(std::uint64_t samples = 32768) {
  ra::MapBuildParams p;
  p.samples = samples;
  p.seed = 7;
  p.threads = 2;
  p.position_resolution = 0.10;
  p.prepass_samples = 8192;
  return p;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/afford_reachability_" + name;
}

std::string error_of_load(const std::string& path) {
  try {
    ra::StabilityMap::load(path);
  } catch (const afford::InvalidInput& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Stability, Eq9AgainstAHandComputation) {
  // A 0.30 x 0.20 rectangle: its centre is 0.10 from the nearest edge.
  const auto polygon = ra::SupportPolygon::hull({{0, 0}, {0.3, 0}, {0.3, 0.2}, {0, 0.2}, {0.15, 0.1}});
  EXPECT_EQ(polygon.vertices().size(), 4u);
  EXPECT_TRUE(polygon.center().isApprox(Vector2d(0.15, 0.10)));
  EXPECT_NEAR(polygon.area(), 0.06, 1e-12);
  EXPECT_NEAR(ra::stability(polygon, {0.15, 0.10}), 1.0, 1e-12);
  // 0.04 off in y: 0.06 from the nearest edge, 0.06 / 0.10.
  EXPECT_NEAR(ra::stability(polygon, {0.15, 0.14}), 0.6, 1e-12);
  // Near a corner: 0.02 from the x = 0.3 edge.
  EXPECT_NEAR(ra::stability(polygon, {0.28, 0.05}), 0.2, 1e-12);
  EXPECT_EQ(ra::stability(polygon, {0.31, 0.1}), 0.0);  // outside: statically unstable
  EXPECT_THROW(ra::SupportPolygon::hull({{0, 0}, {1, 1}, {2, 2}}), afford::InvalidInput);
}

TEST(Stability, SymmetricDoubleSupportIsOneAtThePolygonCentre) {
  ra::MapBuilder builder(humanoid(), small_params());
  const auto& polygon = builder.support_polygon();
  // Both feet: soles 0.22 x 0.11 around x = +0.03 at y = +-0.10: the hull is 0.22 x 0.31.
  EXPECT_NEAR(polygon.area(), 0.22 * 0.31, 1e-9);
  EXPECT_NEAR(polygon.center().y(), 0.0, 1e-12);
  EXPECT_NEAR(ra::stability(polygon, polygon.center()), 1.0, 1e-12);
  // Standing upright at the reference pelvis pose: valid, and eq. 9 from its centre of mass by
  // hand: the nearest edges are the front and back ones, 0.11 from the centre.
  const auto e = builder.evaluate(humanoid()->neutral_configuration(), builder.reference_pelvis_pose());
  ASSERT_EQ(e.verdict, ra::Verdict::Valid);
  const double dx = std::abs(e.p_BCm.x() - polygon.center().x());
  EXPECT_NEAR(e.stability, (0.11 - dx) / 0.11, 1e-9);
  EXPECT_NEAR(e.p_BCm.y(), 0.0, 1e-12);
  // The whole robot 8 cm forward over the same polygon: the centre of mass follows, eq. 9 by hand.
  Eigen::Isometry3d forward = builder.reference_pelvis_pose();
  forward.translation().x() += 0.08;
  const auto leaning = builder.evaluate(humanoid()->neutral_configuration(), forward);
  ASSERT_EQ(leaning.verdict, ra::Verdict::Valid);
  EXPECT_NEAR(leaning.stability, (0.11 - std::abs(e.p_BCm.x() + 0.08 - polygon.center().x())) / 0.11, 1e-9);
  // 18 cm: past the front edge (0.14 m), statically unstable.
  forward.translation().x() += 0.10;
  EXPECT_EQ(builder.evaluate(humanoid()->neutral_configuration(), forward).verdict, ra::Verdict::Unstable);
}

TEST(Stability, TheBuilderRejectsHandBuiltInvalidConfigurations) {
  ra::MapBuilder builder(humanoid(), small_params());
  const auto& m = *humanoid();
  Eigen::VectorXd q = m.neutral_configuration();
  q[m.joint_index("l_shoulder_pitch")] = -M_PI / 2;  // the hand folded into the chest, as in
  q[m.joint_index("l_shoulder_yaw")] = -M_PI / 2;    // test_robot_model's self-collision case
  q[m.joint_index("l_elbow")] = -2.4;
  EXPECT_EQ(builder.evaluate(q, builder.reference_pelvis_pose()).verdict, ra::Verdict::SelfCollision);
  q = m.neutral_configuration();
  q[m.joint_index("l_knee")] = 3.0;  // beyond its 2.3 limit
  EXPECT_EQ(builder.evaluate(q, builder.reference_pelvis_pose()).verdict, ra::Verdict::OutOfLimits);
  // Pelvis 0.1 m lower with straight legs: the feet sink into the floor... they may, they are the
  // support; but bending forward 1.5 rad puts the head below the hips' height and the hands
  // into the floor.
  q = m.neutral_configuration();
  Eigen::Isometry3d low = builder.reference_pelvis_pose();
  low.translation().z() = 0.3;
  EXPECT_EQ(builder.evaluate(q, low).verdict, ra::Verdict::Ground);
}

TEST(StabilityMaps, BuiltMapsAreDeterministicAndRefinementEqualsOneBuild) {
  AFFORD_SKIP_UNDER_SANITIZERS("builds maps from the robot model; reads no outside input");
  auto p = small_params(16384);
  p.threads = 1;
  const ra::StabilityMap one = ra::MapBuilder(humanoid(), p).build();
  p.threads = 2;
  const ra::StabilityMap two = ra::MapBuilder(humanoid(), p).build();
  EXPECT_EQ(one.stability_cells(), two.stability_cells());
  EXPECT_EQ(one.manipulability_cells(), two.manipulability_cells());
  EXPECT_GT(one.header().valid_samples, 1000u);
  EXPECT_EQ(one.header().valid_samples, two.header().valid_samples);
  // Refine 16384 -> 32768 equals building 32768 at once.
  ra::StabilityMap refined = one;
  ra::MapBuilder(humanoid(), p).extend(refined, 32768);
  const ra::StabilityMap direct = ra::MapBuilder(humanoid(), small_params(32768)).build();
  EXPECT_EQ(refined.header().samples, 32768u);
  EXPECT_EQ(refined.stability_cells(), direct.stability_cells());
  EXPECT_GE(refined.filled_cells(), one.filled_cells());
  // Stopping early leaves a whole prefix of chunks (one round: 2 threads x 4 chunks of 4096),
  // which resumes to the same map.
  std::atomic<bool> stop{true};
  ra::StabilityMap partial = ra::MapBuilder(humanoid(), small_params(65536)).build({}, &stop);
  EXPECT_EQ(partial.header().samples, 32768u);
  EXPECT_EQ(partial.stability_cells(), direct.stability_cells());
  ra::MapBuilder(humanoid(), small_params(65536)).extend(partial, 65536);
  EXPECT_EQ(partial.header().samples, 65536u);
  EXPECT_GE(partial.filled_cells(), direct.filled_cells());
}

TEST(StabilityMaps, PosesBeyondReachHaveZeroStability) {
  AFFORD_SKIP_UNDER_SANITIZERS("builds a map from the robot model; reads no outside input");
  const ra::StabilityMap map = ra::MapBuilder(humanoid(), small_params()).build();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  // The arm (0.28 + 0.25 + 0.095 m) from a shoulder at most ~1.5 m up and 0.1 m + pelvis range
  // from B's origin cannot reach 1.5 m ahead, 2.3 m up or 1.2 m to the side.
  for (const Vector3d& p : {Vector3d(1.5, 0.2, 1.0), Vector3d(0.0, 0.2, 2.3), Vector3d(0.1, 1.2, 1.0),
                            Vector3d(-1.2, 0.0, 1.0)}) {
    EXPECT_EQ(map.stability(p, R), 0.0) << p.transpose();
    EXPECT_FALSE(map.reachable(p)) << p.transpose();
  }
  // Beside the left hip, where the hanging left hand is, something is reachable and stable.
  const Vector3d hip(0.0, 0.2, 0.75);
  EXPECT_TRUE(map.reachable(hip));
  EXPECT_GT(map.voxel_best(hip), 0.3);
  EXPECT_GT(map.projected(hip), 0.0);
  EXPECT_GT(map.filled_voxels(), 50u);
}

TEST(StabilityMaps, FileRoundTripAndRefusals) {
  // The file's round trip and refusals hold for any map: a smaller one under the sanitizers,
  // where building the usual one takes most of a minute.
  const ra::MapBuildParams params = afford::test::kSlowdown > 1.0 ? small_params(4096) : small_params();
  const ra::StabilityMap map = ra::MapBuilder(humanoid(), params).build();
  const std::string path = temp_path("left_hand.map");
  map.save(path);
  const ra::StabilityMap back = ra::StabilityMap::load(path);
  EXPECT_EQ(back.stability_cells(), map.stability_cells());
  EXPECT_EQ(back.manipulability_cells(), map.manipulability_cells());
  EXPECT_EQ(back.header().samples, map.header().samples);
  EXPECT_EQ(back.header().robot_hash, humanoid()->description_hash());
  EXPECT_TRUE(back.header().min.isApprox(map.header().min));
  EXPECT_EQ(back.header().end_effector, "left_hand");
  EXPECT_NO_THROW(ra::require_compatible(back.header(), humanoid()->description_hash(), "afford_humanoid",
                                         "left_hand", path));

  // Another robot: the same humanoid with a heavier torso has another description.
  std::ifstream in(kHumanoid);
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  urdf.replace(urdf.find("<mass value=\"15.0\"/>"), 20, "<mass value=\"25.0\"/>");
  const auto other = robot::RobotModel::from_urdf_string(urdf, "heavy.urdf");
  EXPECT_THROW(
      ra::require_compatible(back.header(), other->description_hash(), other->name(), "left_hand", path),
      afford::InvalidInput);
  EXPECT_THROW(ra::require_compatible(back.header(), humanoid()->description_hash(), "afford_humanoid",
                                      "right_hand", path),
               afford::InvalidInput);
  ra::StabilityMap copy = back;
  EXPECT_THROW(ra::MapBuilder(other, small_params()).extend(copy, 65536), afford::InvalidInput);

  // Truncated, corrupted, not a map.
  std::ifstream file(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const auto write = [](const std::string& p, const std::vector<char>& b) {
    std::ofstream out(p, std::ios::binary);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  const std::string bad = temp_path("bad.map");
  write(bad, std::vector<char>(bytes.begin(), bytes.begin() + bytes.size() / 2));
  EXPECT_NE(error_of_load(bad).find("truncated"), std::string::npos) << error_of_load(bad);
  std::vector<char> flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x5a;
  write(bad, flipped);
  EXPECT_NE(error_of_load(bad).find("corrupted"), std::string::npos) << error_of_load(bad);
  write(bad, std::vector<char>(bytes.begin(), bytes.begin() + 40));
  EXPECT_NE(error_of_load(bad).find("truncated"), std::string::npos) << error_of_load(bad);
  write(bad, {'h', 'e', 'l', 'l', 'o'});
  EXPECT_NE(error_of_load(bad).find("not an afford stability map"), std::string::npos);
  std::vector<char> version = bytes;
  version[8] = 9;
  write(bad, version);
  EXPECT_NE(error_of_load(bad).find("version 9"), std::string::npos) << error_of_load(bad);
  // A header claiming far more cells than follow it is refused before they are allocated (a
  // regression of fuzz_stability_map, which ran out of memory on such a header).
  {
    std::vector<char> huge = bytes;
    const auto& cells = map.header().position_cells;
    const auto at = std::search(huge.begin(), huge.end(), reinterpret_cast<const char*>(cells.data()),
                                reinterpret_cast<const char*>(cells.data()) + 3 * sizeof(std::int32_t));
    ASSERT_NE(at, huge.end());
    const std::int32_t big[3] = {100000, 100000, 100000};
    std::memcpy(&*at, big, sizeof big);
    // With a matching checksum, as a hand-made or maliciously crafted file would have.
    const std::uint64_t sum = afford::fnv1a64(huge.data() + afford::binary::kHeaderBytes,
                                              huge.size() - afford::binary::kHeaderBytes);
    std::memcpy(huge.data() + 24, &sum, sizeof sum);
    write(bad, huge);
    EXPECT_NE(error_of_load(bad).find("cells, but"), std::string::npos) << error_of_load(bad);
  }
  EXPECT_NE(error_of_load(temp_path("missing.map")).find("cannot open"), std::string::npos);

  // The PNG cut of eq. 11.
  const std::string png = temp_path("slice.png");
  ra::write_slice_png(back, {'y', 0.2, 6}, nullptr, png);
  EXPECT_GT(std::ifstream(png, std::ios::binary | std::ios::ate).tellg(), 1000);
  EXPECT_THROW(ra::write_slice_png(back, {'y', 9.0, 6}, nullptr, png), afford::InvalidInput);
}

namespace {
// A 1 m cube of 0.1 m voxels where one cell per voxel holds a known value.
std::shared_ptr<ra::StabilityMap> hand_made_map(const std::string& name) {
  ra::MapHeader h;
  h.robot_name = "test";
  h.end_effector = name;
  h.position_resolution = 0.1;
  h.orientation_resolution = 0.75;
  h.min = Vector3d(0, -0.5, 0);
  h.position_cells = {10, 10, 10};
  return std::make_shared<ra::StabilityMap>(h);
}

void set_cell(ra::StabilityMap& map, const Vector3d& p, const Eigen::Matrix3d& R, double value) {
  std::vector<std::uint8_t> s(map.stability_cells().size(), 0), m(s.size(), 0);
  s[map.cell_of(p, R)] = ra::StabilityMap::quantize(value);
  m[map.cell_of(p, R)] = ra::StabilityMap::quantize(0.5);
  map.merge_max(s, m);
}

Eigen::Matrix3d about(const Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}
}  // namespace

TEST(ReachableHypotheses, Eqs12To14OnAHandMadeMap) {
  auto left = hand_made_map("left_hand");
  auto right = hand_made_map("right_hand");
  const Eigen::Matrix3d R_h = about(Vector3d::UnitY(), 0.3);  // the hypothesis' own orientation
  // Reachable only turned 90 degrees about the grasp's x axis (in Omega), with stability 0.8.
  set_cell(*left, Vector3d(0.55, 0.25, 0.55), R_h * about(Vector3d::UnitX(), M_PI / 2), 0.8);
  // A second point of the same primitive with stability 0.4 at its own orientation.
  set_cell(*left, Vector3d(0.55, 0.05, 0.55), R_h, 0.4);
  // A support at a third point, reachable only turned 135 degrees about z (the contact normal).
  set_cell(*left, Vector3d(0.25, 0.25, 0.25), R_h * about(Vector3d::UnitZ(), 0.75 * M_PI), 0.7);
  // The right hand reaches a point at 0.3.
  set_cell(*right, Vector3d(0.35, -0.25, 0.55), R_h, 0.3);
  ra::ReachabilityScorer scorer({{"left_hand", left, {"*"}}, {"right_hand", right, {"*"}}}, {});

  // The base is 1 m behind the world origin: world points are base points minus 1 m in x.
  Pose3 X_WB(Eigen::Quaterniond::Identity(), Vector3d(-1.0, 0, 0));
  const auto at = [&](const Vector3d& p_B, const Eigen::Matrix3d& R) {
    return Pose3(R, p_B + X_WB.translation());
  };
  std::vector<ra::Candidate> c(6);
  c[0] = {1, {at({0.55, 0.25, 0.55}, R_h)}, 7, "G-Pr"};
  c[1] = {2, {at({0.55, 0.05, 0.55}, R_h)}, 7, "G-Pr"};
  c[2] = {3, {at({0.95, 0.45, 0.95}, R_h)}, 7, "G-Pr"};  // nothing reaches it
  c[3] = {4, {at({0.35, -0.25, 0.55}, R_h), at({0.55, 0.25, 0.55}, R_h)}, 8, "Bi-G-Pr"};
  c[4] = {5, {at({0.55, 0.25, 0.55}, R_h)}, 9, "Sp"};  // turns about z: never reaches x's 90 degrees
  c[5] = {6, {at({0.25, 0.25, 0.25}, R_h)}, 10, "Sp"};
  const auto scored = scorer.score(c, X_WB);
  ASSERT_EQ(scored.size(), 6u);
  EXPECT_NEAR(scored[5].stability, 0.7, 0.5 / 255);  // found by turning about z
  EXPECT_TRUE(scored[5].hotspot);
  EXPECT_NEAR(scored[0].stability, ra::StabilityMap::dequantize(ra::StabilityMap::quantize(0.8)), 1e-12);
  EXPECT_TRUE(scored[0].reachable);
  EXPECT_TRUE(scored[0].hotspot);  // eq. 14: the best point of primitive 7 for G-Pr
  EXPECT_NEAR(scored[1].stability, 0.4, 0.5 / 255);
  EXPECT_TRUE(scored[1].reachable);
  EXPECT_FALSE(scored[1].hotspot);
  EXPECT_EQ(scored[2].stability, 0.0);
  EXPECT_FALSE(scored[2].reachable);  // eq. 13: not in H_R
  // Bimanual: the weaker hand counts; the poses were given right first and are swapped.
  ASSERT_EQ(scored[3].scores.size(), 2u);
  EXPECT_EQ(scored[3].scores[0].end_effector, "left_hand");
  EXPECT_NEAR(scored[3].stability, 0.3, 0.5 / 255);
  EXPECT_TRUE(scored[3].hotspot);
  EXPECT_LT(scored[4].stability, 0.1);  // about z the 90 degree turn about x is not in Omega
  // The best pose found is in Omega and in the turned cell, and its manipulability is the cell's.
  EXPECT_NEAR(scored[0].scores[0].manipulability, 0.5, 0.01);
  const Eigen::Matrix3d best = scored[0].scores[0].best_pose_B.rotation().toRotationMatrix();
  EXPECT_TRUE(best.col(0).isApprox(R_h.col(0), 1e-9));  // the grasp's x axis is kept
  const Vector3d p0(0.55, 0.25, 0.55);
  EXPECT_EQ(left->cell_of(p0, best), left->cell_of(p0, R_h * about(Vector3d::UnitX(), M_PI / 2)));
  // An action whose samples are the three G-Pr points is as stable as its best sample, and says
  // which: eq. 12 at each place, the first (unreachable) one given as its end-effector pose.
  ra::Candidate action{7, {at({0.95, 0.45, 0.95}, R_h)}, 7, "G-Pr"};
  action.samples = {
      {at({0.95, 0.45, 0.95}, R_h)}, {at({0.55, 0.05, 0.55}, R_h)}, {at({0.55, 0.25, 0.55}, R_h)}};
  const auto region = scorer.score({action}, X_WB);
  EXPECT_EQ(region[0].best_sample, 2u);
  EXPECT_NEAR(region[0].stability, scored[0].stability, 1e-12);
  EXPECT_TRUE(region[0].reachable);
  ASSERT_EQ(region[0].sample_stability.size(), 3u);
  EXPECT_EQ(region[0].sample_stability[0], 0.0);
  EXPECT_NEAR(region[0].sample_stability[1], scored[1].stability, 1e-12);
  // sigma above 0.4 drops the second point from H_R.
  ra::ReachabilityParams strict;
  strict.stability_threshold = 0.5;
  const auto filtered =
      ra::ReachabilityScorer({{"left_hand", left, {"*"}}, {"right_hand", right, {"*"}}}, strict)
          .score(c, X_WB);
  EXPECT_TRUE(filtered[0].reachable);
  EXPECT_FALSE(filtered[1].reachable);
  // The robot walks 0.2 m forward: the same world poses are now 0.2 m closer in B, out of the
  // reached cells: re-scored, not dropped.
  Pose3 moved(Eigen::Quaterniond::Identity(), Vector3d(-0.8, 0, 0));
  const auto again = scorer.score(c, moved);
  ASSERT_EQ(again.size(), 6u);
  EXPECT_FALSE(again[0].reachable);
}

TEST(StabilityMaps, SingleSupportFootMap) {
  AFFORD_SKIP_UNDER_SANITIZERS("builds a map from the robot model; reads no outside input");
  // The whole-body paper's S_RightFoot: the robot stands on its left foot only.
  auto p = small_params(32768);
  p.end_effector = "right_foot";
  p.tip_link = "r_sole";
  p.support = "left_foot";
  const ra::MapBuilder builder(humanoid(), p);
  EXPECT_NEAR(builder.support_polygon().area(), 0.22 * 0.11, 1e-9);
  EXPECT_NEAR(builder.support_polygon().center().y(), 0.10, 1e-9);
  // Standing upright on one foot: the centre of mass (y = 0) is outside the left sole.
  EXPECT_EQ(builder.evaluate(humanoid()->neutral_configuration(), builder.reference_pelvis_pose()).verdict,
            ra::Verdict::Unstable);
  const ra::StabilityMap map = builder.build();
  EXPECT_GT(map.header().valid_samples, 500u);
  // The right foot can be put down beside the left one, and nowhere under the ground or 1.5 m up.
  EXPECT_TRUE(map.reachable(Vector3d(0.0, -0.10, 0.03)));
  EXPECT_FALSE(map.reachable(Vector3d(0.0, -0.10, 1.5)));
  EXPECT_FALSE(map.reachable(Vector3d(0.0, -0.10, -0.08)));
}

namespace {
// A hand pose X_BE the map holds as stable (> 0.5), searched over its voxels and orientation bins.
std::optional<afford::geometry::Pose3> stable_hand_pose(const ra::StabilityMap& map) {
  const auto& h = map.header();
  for (int iz = h.position_cells[2] - 1; iz >= 0; --iz)
    for (int ix = 0; ix < h.position_cells[0]; ++ix)
      for (int iy = 0; iy < h.position_cells[1]; ++iy) {
        const Vector3d p = map.voxel_center(ix, iy, iz);
        // In front of the robot (within 25 degrees of ahead), at a table's height or above.
        if (p.x() < 0.25 || p.z() < 0.7 || std::abs(std::atan2(p.y(), p.x())) > 25.0 * M_PI / 180.0) continue;
        for (int r = 0; r < h.orientation_cells[0]; ++r)
          for (int q = 0; q < h.orientation_cells[1]; ++q)
            for (int y = 0; y < h.orientation_cells[2]; ++y) {
              const Eigen::Matrix3d R = map.bin_rotation(r, q, y);
              if (map.stability(p, R) > 0.5) return afford::geometry::Pose3(R, p);
            }
      }
  return std::nullopt;
}
}  // namespace

// The stance search: from the origin, candidates 2.5 m away are out of reach; the stance it picks
// reaches them (as the scorer confirms), keeps its footprint clear of the seen points, avoids the
// stances already tried, and finds none where every stance is blocked.
TEST(Stance, StandsWhereTheMapsReachTheCandidatesClearOfObstacles) {
  AFFORD_SKIP_UNDER_SANITIZERS("builds a map from the robot model; reads no outside input");
  auto map = std::make_shared<const ra::StabilityMap>(ra::MapBuilder(humanoid(), small_params()).build());
  const ra::ReachabilityScorer scorer({{"left_hand", map, {"*"}}}, ra::ReachabilityParams{});
  const auto X_BE = stable_hand_pose(*map);
  ASSERT_TRUE(X_BE);
  // Candidates where a robot standing at (2.5, 0.5) facing +y would reach: a hand pose and two
  // neighbours 3 cm off along y.
  const afford::geometry::Pose3 X_WB_hidden(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ())), Vector3d(2.5, 0.5, 0.0));
  std::vector<ra::Candidate> candidates;
  for (double dy : {0.0, 0.03, -0.03}) {
    ra::Candidate c;
    c.id = candidates.size() + 1;
    c.label = "G";
    c.end_effector_poses = {
        X_WB_hidden * afford::geometry::Pose3(X_BE->rotation(), X_BE->translation() + Vector3d(0, dy, 0))};
    candidates.push_back(c);
  }
  const auto reachable_from = [&](const afford::geometry::Pose3& X_WB) {
    std::size_t n = 0;
    for (const auto& s : scorer.score(candidates, X_WB)) n += s.reachable ? 1 : 0;
    return n;
  };
  EXPECT_EQ(reachable_from(afford::geometry::Pose3()), 0u);
  ASSERT_GT(reachable_from(X_WB_hidden), 0u);
  // A wall of seen points 0.5 m beyond the candidates (x = const), from the floor up.
  const Vector3d target = candidates[0].end_effector_poses[0].translation();
  std::vector<Vector3d> seen;
  for (double y = -2.0; y <= 3.0; y += 0.05)
    for (double z = 0.0; z <= 2.0; z += 0.1) seen.emplace_back(target.x() + 0.5, y, z);
  const ra::Stance stance = ra::choose_stance(scorer, candidates, seen);
  EXPECT_GT(stance.reachable, 0u) << stance.describe();
  EXPECT_EQ(stance.reachable, reachable_from(stance.X_WB)) << stance.describe();
  EXPECT_EQ(stance.X_WB.translation().z(), 0.0);
  const Eigen::Vector2d base = stance.X_WB.translation().head<2>();
  for (const auto& p : seen) {
    if (p.z() > 0.08 && p.z() < 1.8) {
      ASSERT_GE((p.head<2>() - base).norm(), 0.35) << stance.describe();
    }
  }
  // Not where it stood before.
  ra::StanceSearch again;
  again.excluded = {base};
  const ra::Stance next = ra::choose_stance(scorer, candidates, seen, again);
  if (next.reachable > 0) {
    EXPECT_GE((next.X_WB.translation().head<2>() - base).norm(), again.exclusion_radius);
  }
  // Points everywhere around the candidates: nowhere to stand.
  std::vector<Vector3d> crowd;
  for (double x = target.x() - 1.5; x <= target.x() + 1.5; x += 0.1)
    for (double y = target.y() - 1.5; y <= target.y() + 1.5; y += 0.1) crowd.emplace_back(x, y, 0.5);
  const ra::Stance none = ra::choose_stance(scorer, candidates, crowd);
  EXPECT_EQ(none.reachable, 0u);
  EXPECT_GT(none.blocked, 0u);
  EXPECT_THROW(ra::choose_stance(scorer, {}, seen), afford::InvalidInput);
}

namespace {

// What a camera 1.5 m above the origin looking along +x sees of a floor and of a wall at x = 2 m
// spanning y 0..3 m and z 0..2 m: the nearest hit of each ray of a view 0.55 (tangent) to either
// side, 0.3 up and 0.75 down,
// with the camera's pose.
std::vector<Vector3d> raycast_room(Pose3& X_WC) {
  Eigen::Matrix3d R_WC;
  R_WC << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z along world x, x along -y, y along -z
  X_WC = Pose3(Eigen::Quaterniond(R_WC), Vector3d(0, 0, 1.5));
  std::vector<Vector3d> seen;
  for (double u = -0.55; u <= 0.55; u += 0.005) {
    for (double v = -0.3; v <= 0.75; v += 0.005) {
      const Vector3d d = R_WC * Vector3d(u, v, 1.0);
      double t = std::numeric_limits<double>::infinity();
      const Vector3d wall = X_WC.translation() + d * (2.0 / d.x());
      if (wall.y() >= 0.0 && wall.y() <= 3.0 && wall.z() >= 0.0 && wall.z() <= 2.0) t = 2.0 / d.x();
      if (d.z() < 0.0) t = std::min(t, -1.5 / d.z());
      const Vector3d p = X_WC.translation() + t * d;
      if (std::isfinite(t) && p.x() <= 8.0) seen.push_back(p);
    }
  }
  return seen;
}

}  // namespace

TEST(Stance, StandsOnlyWhereTheCameraSawTheFloorAndTheWayToIt) {
  AFFORD_SKIP_UNDER_SANITIZERS("builds a map from the robot model; reads no outside input");
  Pose3 X_WC;
  const std::vector<Vector3d> seen = raycast_room(X_WC);
  const ra::SeenFrom view(seen, X_WC);
  // The view itself: floor in front is seen, floor behind the wall is hidden, floor out of the
  // view's cone is neither.
  EXPECT_TRUE(view.seen(Vector3d(3.0, -1.0, 0.0), 0.25));
  EXPECT_FALSE(view.hidden(Vector3d(3.0, -1.0, 0.0), 0.25));
  EXPECT_TRUE(view.hidden(Vector3d(3.0, 1.0, 0.0), 0.25));
  EXPECT_FALSE(view.seen(Vector3d(3.0, 1.0, 0.0), 0.25));
  EXPECT_FALSE(view.hidden(Vector3d(3.0, -3.5, 0.0), 0.25));
  EXPECT_FALSE(view.seen(Vector3d(3.0, -3.5, 0.0), 0.25));
  EXPECT_FALSE(view.hidden(Vector3d(-1.0, 0.0, 0.0), 0.25));  // behind the camera
  EXPECT_DOUBLE_EQ((view.camera_position() - X_WC.translation()).norm(), 0.0);

  auto map = std::make_shared<const ra::StabilityMap>(ra::MapBuilder(humanoid(), small_params()).build());
  const ra::ReachabilityScorer scorer({{"left_hand", map, {"*"}}}, ra::ReachabilityParams{});
  const auto X_BE = stable_hand_pose(*map);
  ASSERT_TRUE(X_BE);
  const auto [lowest, highest] = map->reached_heights();
  EXPECT_LE(lowest, X_BE->translation().z());
  EXPECT_GE(highest, X_BE->translation().z());
  // Three candidates reached from behind the wall (3, 1), three from out of view (3, -3.5) and
  // one from seen floor (3, -1), each group facing -y, plus one on the floor that no height of
  // the map reaches.
  std::vector<ra::Candidate> candidates;
  const auto add = [&](const Vector2d& at, int count) {
    const Pose3 X_WB(Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitZ())),
                     Vector3d(at.x(), at.y(), 0.0));
    for (int k = 0; k < count; ++k) {
      ra::Candidate c;
      c.id = candidates.size() + 1;
      c.label = "G";
      c.end_effector_poses = {X_WB * Pose3(X_BE->rotation(), X_BE->translation() + Vector3d(0, 0.03 * k, 0))};
      candidates.push_back(c);
    }
  };
  add({3.0, 1.0}, 3);
  add({3.0, -3.5}, 3);
  add({3.0, -1.0}, 1);
  ra::Candidate floor;
  floor.id = 99;
  floor.label = "G";
  floor.end_effector_poses = {Pose3(Eigen::Quaterniond::Identity(), Vector3d(3.0, -1.0, lowest - 0.05))};
  candidates.insert(candidates.begin(), floor);  // the most certain, yet out of reach
  const Vector2d front(3.0, -1.0);

  const ra::Stance blind = ra::choose_stance(scorer, candidates, seen);
  ASSERT_GT(blind.reachable, 0u) << blind.describe();
  EXPECT_EQ(blind.out_of_height, 1u);
  EXPECT_GT((blind.X_WB.translation().head<2>() - front).norm(), 1.0)
      << "without the view, the groups of three should win: " << blind.describe();

  ra::StanceSearch search;
  search.seen_from = &view;
  const ra::Stance stance = ra::choose_stance(scorer, candidates, seen, search);
  ASSERT_GT(stance.reachable, 0u) << stance.describe();
  EXPECT_GT(stance.hidden, 0u);
  const Vector3d base = stance.X_WB.translation();
  EXPECT_LT((base.head<2>() - front).norm(), 1.0) << stance.describe();
  EXPECT_TRUE(view.seen(base, search.hidden_margin)) << stance.describe();
  for (double s = 0.0; s <= 1.0; s += 0.05) EXPECT_FALSE(view.hidden(s * base, search.hidden_margin)) << s;
  // Only candidates out of reach: nothing to stand for.
  const ra::Stance none = ra::choose_stance(scorer, {floor}, seen, search);
  EXPECT_EQ(none.reachable, 0u);
  EXPECT_EQ(none.out_of_height, 1u);
}

// afford_reachability build-map / info / query as core functions: a build resumes to more
// samples, a stale file is refused or (replace_stale) rebuilt, and info and query say what the map
// holds.
TEST(MapTools, BuildResumeReplaceInfoAndQuery) {
  ra::MapFileJob job;
  job.robot_path = kHumanoid;
  job.params = small_params(16384);
  job.params.end_effector = "left_hand";
  ra::apply_end_effector_defaults(job.params, "", "");
  EXPECT_EQ(job.params.tip_link, "l_hand_tcp");
  EXPECT_EQ(job.params.support, "both_feet");
  job.out_path = temp_path("tools/left_hand.map");  // the directory is made
  std::filesystem::remove_all(temp_path("tools"));

  const ra::MapFileResult first = ra::build_map_file(job);
  EXPECT_FALSE(first.interrupted);
  EXPECT_EQ(first.map.header().samples, 16384u);
  job.params.samples = 32768;
  const ra::MapFileResult resumed = ra::build_map_file(job);
  EXPECT_EQ(resumed.map.header().samples, 32768u) << "the existing file is resumed up to --samples";
  // The same as one build of all the samples (the builder's chunks are seeded by position).
  const ra::StabilityMap direct = ra::MapBuilder(humanoid(), job.params).build();
  EXPECT_EQ(resumed.map.stability_cells(), direct.stability_cells());

  // A right-hand job on the left hand's file: refused, unless it may replace it.
  ra::MapFileJob other = job;
  other.params.end_effector = "right_hand";
  ra::apply_end_effector_defaults(other.params, "", "");
  other.params.samples = 16384;
  EXPECT_THROW(ra::build_map_file(other), afford::InvalidInput);
  other.replace_stale = true;
  EXPECT_EQ(ra::build_map_file(other).map.header().end_effector, "right_hand");

  const std::string info = ra::map_info(direct, "m.map");
  EXPECT_EQ(info.rfind("m.map\n  robot afford_humanoid", 0), 0u) << info;
  EXPECT_NE(info.find("samples 32768, valid " + std::to_string(direct.header().valid_samples)),
            std::string::npos)
      << info;
  const std::string q = ra::query_map(direct, {0.4, 0.2, 1.0}, {0, 0, 0});
  EXPECT_EQ(q.rfind("stability ", 0), 0u) << q;
  EXPECT_EQ(ra::format_duration(65.2), "1m05s");
  EXPECT_EQ(ra::format_duration(41.6), "42s");

  ra::MapBuildParams unknown;
  unknown.end_effector = "tail";
  EXPECT_THROW(ra::apply_end_effector_defaults(unknown, "", ""), afford::InvalidInput);
  EXPECT_NO_THROW(ra::apply_end_effector_defaults(unknown, "tail_tip", "both_feet"));
  EXPECT_EQ(unknown.tip_link, "tail_tip");
  std::filesystem::remove_all(temp_path("tools"));
}
