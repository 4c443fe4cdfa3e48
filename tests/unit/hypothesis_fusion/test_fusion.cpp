// Hypothesis fusion core: the UKF on manifolds (accuracy, consistency, conventions), the existence
// HMM against a hand-computed forward pass, and the fusion step (vanishing, no merging, frames).
#include <gtest/gtest.h>

#include <set>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>

#include "afford/common/error.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"
#include "afford/hypothesis_fusion/patch_heuristics.hpp"
#include "afford/hypothesis_fusion/snapshot.hpp"
#include "test_support.hpp"

namespace hf = afford::hypothesis_fusion;
using afford::geometry::Matrix6d;
using afford::geometry::minus_r3so3;
using afford::geometry::plus_r3so3;
using afford::geometry::Pose3;
using afford::geometry::so3_exp;
using afford::geometry::Vector6d;
using Eigen::Vector3d;

namespace {

Matrix6d diag(double sigma_rotation, double sigma_position) {
  Vector6d d;
  d << Vector3d::Constant(sigma_rotation * sigma_rotation),
      Vector3d::Constant(sigma_position * sigma_position);
  return d.asDiagonal();
}

// v ~ N(0, diag(sr^2 I, sp^2 I)) in the tangent [rotation; translation].
Vector6d noise(std::mt19937_64& rng, double sigma_rotation, double sigma_position) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d v;
  for (int i = 0; i < 3; ++i) v[i] = sigma_rotation * n(rng);
  for (int i = 3; i < 6; ++i) v[i] = sigma_position * n(rng);
  return v;
}

Pose3 random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Pose3(so3_exp(Vector3d(n(rng), n(rng), n(rng))), Vector3d(n(rng), n(rng), n(rng)));
}

// Wilson-Hilferty approximation of the chi^2 quantile with k degrees of freedom at the normal
// quantile z (accurate to < 0.1 % for k in the thousands).
double chi2_quantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3.0);
}

Pose3 at_pose(const Vector3d& t) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())), t);
}

hf::ActionObservation observation(const Pose3& X_WA, const std::string& label = "G-Pr",
                                  double certainty = 1.0) {
  hf::ActionObservation o;
  o.X_WA = X_WA;
  o.affordances.push_back({label, certainty, 0});
  o.X_AE.push_back(Pose3());
  return o;
}

}  // namespace

// UKF-M with the paper's 1 cm / 0.1 rad: 20 observations of a static pose with exactly that noise
// leave a mean error of about 1/sqrt(20) = 0.22 of one observation's; asserted <= 1/3 over 200
// seeds, where the sampling error of the ratio is about 3 %.
TEST(PoseUkf, TwentyObservationsCutTheErrorToAThird) {
  const double sr = 0.1, sp = 0.01;
  double single_t = 0.0, single_r = 0.0, fused_t = 0.0, fused_r = 0.0;
  for (int seed = 0; seed < 200; ++seed) {
    std::mt19937_64 rng(1000 + seed);
    const Pose3 truth = random_pose(rng);
    Pose3 y = plus_r3so3(truth, noise(rng, sr, sp));
    hf::PoseUkf ukf(y, diag(sr, sp));
    single_t += (y.translation() - truth.translation()).norm();
    single_r += y.rotation().angularDistance(truth.rotation());
    for (int k = 1; k < 20; ++k) ukf.update_pose(plus_r3so3(truth, noise(rng, sr, sp)), diag(sr, sp));
    fused_t += (ukf.mean().translation() - truth.translation()).norm();
    fused_r += ukf.mean().rotation().angularDistance(truth.rotation());
  }
  EXPECT_LE(fused_t, single_t / 3.0) << "fused " << fused_t / 200 << " m, single " << single_t / 200 << " m";
  EXPECT_LE(fused_r, single_r / 3.0) << "fused " << fused_r / 200 << " rad, single " << single_r / 200
                                     << " rad";
  EXPECT_GT(fused_t, single_t / 8.0);  // not better than a perfect average could be (1/sqrt(20))
}

// Consistency: e = truth (-) mean, NEES = e^T P^-1 e. Over N runs the sum of NEES is chi^2(6N)
// when the filter is consistent; its 95 % band is checked after 1, 5 and 20 observations.
TEST(PoseUkf, IsConsistentNeesInsideTheChiSquareBand) {
  const double sr = 0.1, sp = 0.01;
  const int runs = 400;
  const int checks[] = {1, 5, 20};
  double nees[3] = {0, 0, 0};
  for (int seed = 0; seed < runs; ++seed) {
    std::mt19937_64 rng(1 + seed);
    const Pose3 truth = random_pose(rng);
    hf::PoseUkf ukf(plus_r3so3(truth, noise(rng, sr, sp)), diag(sr, sp));
    int c = 0;
    for (int k = 1; k <= 20; ++k) {
      if (k > 1) {
        ukf.propagate_static(diag(0.0, 0.0));
        ukf.update_pose(plus_r3so3(truth, noise(rng, sr, sp)), diag(sr, sp));
      }
      if (k == checks[c]) {
        const Vector6d e = minus_r3so3(truth, ukf.mean());
        nees[c] += e.dot(ukf.covariance().ldlt().solve(e));
        if (++c == 3) break;
      }
    }
  }
  const double lo = chi2_quantile(6.0 * runs, -1.959964) / runs,
               hi = chi2_quantile(6.0 * runs, 1.959964) / runs;
  for (int c = 0; c < 3; ++c) {
    std::printf("average NEES after %d observations: %.3f (95 %% band %.3f..%.3f)\n", checks[c],
                nees[c] / runs, lo, hi);
    EXPECT_GT(nees[c] / runs, lo) << "after " << checks[c] << " observations";
    EXPECT_LT(nees[c] / runs, hi) << "after " << checks[c] << " observations";
  }
}

// The filter's retraction is common/geometry's plus_r3so3: with P = R a measurement X (+) xi moves
// the mean exactly to X (+) xi/2 — the rotation right-multiplied by Exp(omega/2), the translation
// moved by v/2 in the world frame — and halves the covariance.
TEST(PoseUkf, UsesTheGeometryConventions) {
  std::mt19937_64 rng(7);
  const Pose3 x = random_pose(rng);
  Vector6d xi;
  xi << 0.3, -0.2, 0.1, 0.05, 0.02, -0.04;
  hf::PoseUkf ukf(x, diag(0.1, 0.01));
  ukf.update_pose(plus_r3so3(x, xi), diag(0.1, 0.01));
  EXPECT_LT(ukf.mean().rotation().angularDistance(x.rotation() * so3_exp(0.5 * xi.head<3>())), 1e-9);
  EXPECT_LT((ukf.mean().translation() - x.translation() - 0.5 * xi.tail<3>()).norm(), 1e-9);
  EXPECT_LT((minus_r3so3(ukf.mean(), x) - 0.5 * xi).norm(), 1e-9);
  EXPECT_LT((ukf.covariance() - 0.5 * diag(0.1, 0.01)).norm(), 1e-9);
  // The covariance stays symmetric positive definite.
  EXPECT_LT((ukf.covariance() - ukf.covariance().transpose()).norm(), 1e-15);
  EXPECT_EQ(Eigen::LLT<Matrix6d>(ukf.covariance()).info(), Eigen::Success);
}

TEST(PoseUkf, KeepsANearlySingularCovariancePositiveDefinite) {
  Matrix6d p = diag(0.1, 0.01);
  p(0, 1) = p(1, 0) = 0.0100000001;  // makes the rotation block indefinite
  hf::PoseUkf ukf(Pose3(), p);
  EXPECT_EQ(Eigen::LLT<Matrix6d>(ukf.covariance()).info(), Eigen::Success);
  ukf.update_pose(Pose3(), diag(1e-9, 1e-9));
  EXPECT_EQ(Eigen::LLT<Matrix6d>(ukf.covariance()).info(), Eigen::Success);
}

// The forward pass worked by hand with pi = (1, 0), a11 = 0.9, b22 = 0.5:
//  o1 p=0.8: (0.9*0.8, 0.1*0.5) = (0.72, 0.05)                        -> 0.72/0.77 = 0.935065
//  o2 p=0.9: (0.935065*0.9*0.1, (0.064935 + 0.0935065)*0.5)           -> 0.515103
//  o1 p=1.0: (0.515103*0.9*1.0, (0.484897 + 0.0515103)*0.5)           -> 0.633500
//  o2 p=0.9, o2 p=0.9                                                 -> 0.209660, 0.044449
TEST(Existence, MatchesAHandComputedForwardPass) {
  hf::Existence e;
  const hf::ExistenceParams params;
  EXPECT_DOUBLE_EQ(e.probability(), 1.0);
  EXPECT_NEAR(e.step(true, 0.8, params), 0.9350649350649352, 1e-12);
  EXPECT_NEAR(e.step(false, 0.9, params), 0.5151033386327504, 1e-12);
  EXPECT_NEAR(e.step(true, 1.0, params), 0.63349989137519, 1e-12);
  EXPECT_NEAR(e.step(false, 0.9, params), 0.20966015306693078, 1e-12);
  EXPECT_NEAR(e.step(false, 0.9, params), 0.04444857615363132, 1e-12);
}

TEST(Existence, OnceGoneStaysGone) {
  hf::Existence e;
  const hf::ExistenceParams params;
  EXPECT_DOUBLE_EQ(e.step(true, 0.0, params), 0.0);  // p = 0: S1 cannot emit o1
  EXPECT_DOUBLE_EQ(e.step(true, 1.0, params), 0.0);  // S2 is absorbing
}

// Two objects 8 cm apart, each observed every frame with 3 mm noise; then B is taken away. B's
// hypothesis must drop below 0.5 existence within 5 frames (A's observations show the region was
// seen) and disappear; A keeps its id and its existence.
TEST(Fusion, ARemovedObjectVanishesWithinFiveFrames) {
  hf::Fusion fusion{hf::FusionParams{}};
  std::mt19937_64 rng(3);
  const Pose3 a(Eigen::Quaterniond::Identity(), Vector3d(0.5, 0.0, 0.8)),
      b(Eigen::Quaterniond::Identity(), Vector3d(0.5, 0.08, 0.8));
  for (int f = 0; f < 10; ++f) {
    fusion.step(0.1 * f, {observation(plus_r3so3(a, noise(rng, 0.02, 0.003))),
                          observation(plus_r3so3(b, noise(rng, 0.02, 0.003)))});
  }
  ASSERT_EQ(fusion.hypotheses().size(), 2u);
  const std::uint64_t id_a = fusion.hypotheses()[0].id, id_b = fusion.hypotheses()[1].id;
  int frames_to_vanish = -1;
  bool b_gone = false;
  for (int f = 10; f < 20; ++f) {
    fusion.step(0.1 * f, {observation(plus_r3so3(a, noise(rng, 0.02, 0.003)))});
    const hf::Hypothesis* hb = nullptr;
    for (const auto& h : fusion.hypotheses()) {
      if (h.id == id_b) hb = &h;
    }
    if (frames_to_vanish < 0 && (!hb || hb->existence() < 0.5)) frames_to_vanish = f - 9;
    b_gone = !hb;
  }
  EXPECT_GE(frames_to_vanish, 1);
  EXPECT_LE(frames_to_vanish, 5);
  EXPECT_TRUE(b_gone);
  ASSERT_EQ(fusion.hypotheses().size(), 1u);
  EXPECT_EQ(fusion.hypotheses()[0].id, id_a);
  EXPECT_GT(fusion.hypotheses()[0].existence(), 0.8);
}

// Out of the camera's view nothing is missed: a hypothesis the camera turned away from is kept.
TEST(Fusion, WhatTheCameraCannotSeeDoesNotDecay) {
  hf::Fusion fusion{hf::FusionParams{}};
  const Pose3 a(Eigen::Quaterniond::Identity(), Vector3d(0.0, 0.0, 2.0)),
      b(Eigen::Quaterniond::Identity(), Vector3d(0.1, 0.0, 2.0));
  const Pose3 X_WC_looking(Eigen::Quaterniond::Identity(), Vector3d::Zero());  // optical z = world z
  fusion.step(0.0, {observation(a), observation(b)}, X_WC_looking);
  // Turned so that b (0.1 m right) is outside a 0.1-px-wide image: make the image tiny instead.
  hf::FusionParams narrow;
  narrow.camera.width = 2, narrow.camera.height = 2, narrow.camera.cx = 0.5, narrow.camera.cy = 0.5;
  narrow.camera.border = 0.0;
  hf::Fusion tiny(narrow);
  tiny.step(0.0, {observation(a), observation(b)}, X_WC_looking);
  for (int f = 1; f < 10; ++f) tiny.step(0.1 * f, {observation(a)}, X_WC_looking);
  ASSERT_EQ(tiny.hypotheses().size(), 2u)
      << "b projects 29 px off the 2 px image: never expected, never missed";
  for (int f = 1; f < 10; ++f) fusion.step(0.1 * f, {observation(a)}, X_WC_looking);
  EXPECT_EQ(fusion.hypotheses().size(), 1u) << "in the 640 px image b is missed and removed";
}

// Two actions 10 cm apart observed with 1 cm / 0.1 rad noise for 100 frames keep their first two
// hypotheses, each at its own action: the gate (3 sigma of P + R, about 3.2 cm once fused) never
// reaches the other one. (An observation beyond 3 sigma of its own hypothesis, ~3 % of them in
// 3D, starts a short-lived extra hypothesis that loses the next frames to the fused one and is
// removed; at most one such is alive at a time here.)
TEST(Fusion, TwoHypothesesTenCentimetresApartNeverMerge) {
  hf::Fusion fusion{hf::FusionParams{}};
  std::mt19937_64 rng(11);
  const Pose3 a(so3_exp(Vector3d(0.1, 0.2, 0.3)), Vector3d(1.0, 0.0, 0.7));
  const Pose3 b(a.rotation(), a.translation() + Vector3d(0.0, 0.1, 0.0));
  std::uint64_t id_a = 0, id_b = 0;
  for (int f = 0; f < 100; ++f) {
    fusion.step(f / 30.0, {observation(plus_r3so3(a, noise(rng, 0.1, 0.01))),
                           observation(plus_r3so3(b, noise(rng, 0.1, 0.01)))});
    if (f == 0) id_a = fusion.hypotheses()[0].id, id_b = fusion.hypotheses()[1].id;
    const hf::Hypothesis *ha = nullptr, *hb = nullptr;
    for (const auto& h : fusion.hypotheses()) {
      if (h.id == id_a) ha = &h;
      if (h.id == id_b) hb = &h;
    }
    ASSERT_TRUE(ha && hb) << "frame " << f << ": a first hypothesis was lost";
    EXPECT_LT((ha->X_WA().translation() - a.translation()).norm(), 0.015) << "frame " << f;
    EXPECT_LT((hb->X_WA().translation() - b.translation()).norm(), 0.015) << "frame " << f;
    EXPECT_LE(fusion.hypotheses().size(), 3u) << "frame " << f;
  }
  for (const auto& h : fusion.hypotheses()) {
    if (h.id == id_a) {
      EXPECT_LT((h.X_WA().translation() - a.translation()).norm(), 0.005);
    }
    if (h.id == id_b) {
      EXPECT_LT((h.X_WA().translation() - b.translation()).norm(), 0.005);
    }
  }
}

// A moving camera: the same world pose seen from two camera poses, published in the camera frame
// and transformed with each frame's X_WC, is one hypothesis.
TEST(Fusion, ObservationsFromAMovingCameraFuseInTheWorldFrame) {
  const Pose3 X_WA(so3_exp(Vector3d(0.0, 0.0, 0.5)), Vector3d(0.8, 0.1, 0.75));
  hf::Fusion fusion{hf::FusionParams{}};
  for (int f = 0; f < 5; ++f) {
    const Pose3 X_WC = afford::geometry::look_at(Vector3d(-1.0, -0.5 + 0.25 * f, 1.5), X_WA.translation());
    hf::AffordanceSample s{"G-Pr", 0, 0.9, {7}, {X_WC.inverse() * X_WA}, 0};
    std::vector<hf::ActionObservation> obs;
    hf::observations_from_samples({s}, X_WC, obs);
    const auto stats = fusion.step(0.1 * f, obs, X_WC);
    EXPECT_EQ(stats.created, f == 0 ? 1u : 0u);
  }
  ASSERT_EQ(fusion.hypotheses().size(), 1u);
  EXPECT_LT(minus_r3so3(fusion.hypotheses()[0].X_WA(), X_WA).norm(), 1e-9);
  EXPECT_EQ(fusion.hypotheses()[0].belief("G-Pr")->observation_count, 5u);
}

// A grid of support poses 3 cm apart, as the hierarchy samples a table top, all samples of
// action `action`: `turn` turns them about their z, `certainty` per sample.
static std::vector<hf::AffordanceSample> grid(const std::string& label, std::uint32_t action,
                                              const Vector3d& corner, int nx, int ny, double turn,
                                              double certainty = 0.8) {
  std::vector<hf::AffordanceSample> out;
  const Eigen::Quaterniond down(Eigen::AngleAxisd(M_PI, Vector3d::UnitX()));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      out.push_back({label,
                     0,
                     certainty,
                     {1},
                     {Pose3(down * Eigen::Quaterniond(Eigen::AngleAxisd(turn, Vector3d::UnitZ())),
                            corner + Vector3d(0.03 * i, 0.03 * j, 0.0))},
                     action});
  return out;
}

// The samples of one action number are one observation: framed at their centroid with their
// rotation, its spread and extent theirs, its certainty and X_AE the best sample's; a sample
// without a number is an observation of its own, its frame the pose itself.
TEST(Fusion, SamplesOfOneActionAreOneObservationFramedAtTheirCentroid) {
  const Vector3d corner(0.2, -0.3, 0.75);
  std::vector<hf::AffordanceSample> samples = grid("Sp", 7, corner, 10, 10, 0.0);
  samples[37].certainty = 0.95;
  const Eigen::Quaterniond r(Eigen::AngleAxisd(0.3, Vector3d::UnitY()));
  for (int k = 0; k < 6; ++k) {  // a bimanual family along a rail, its hands 40 cm apart
    const Vector3d along(0.09 * k, 0.0, 0.0);
    samples.push_back(
        {"Bi-G-Pr",
         0,
         0.8,
         {4, 4},
         {Pose3(r, Vector3d(0.3, 0.2, 1.0) + along), Pose3(r, Vector3d(0.3, -0.2, 1.0) + along)},
         3});
  }
  const Pose3 e(so3_exp(Vector3d(0.0, 0.3, 0.0)), Vector3d(0.5, 0.2, 0.9));
  samples.push_back({"G-Pr", 1, 0.7, {2}, {e}, 0});
  samples.push_back({"G-Pr", 1, 0.7, {2}, {e}, 0});
  std::vector<hf::ActionObservation> obs;
  hf::observations_from_samples(samples, Pose3(), obs);
  ASSERT_EQ(obs.size(), 4u);
  const hf::ActionObservation& table = obs[0];
  ASSERT_EQ(table.affordances.size(), 1u);
  EXPECT_EQ(table.affordances[0].label, "Sp");
  EXPECT_DOUBLE_EQ(table.affordances[0].certainty, 0.95);
  // The variance of ten points 3 cm apart is (0.03)^2 (10^2 - 1) / 12 along x and y; the extent
  // half of 27 cm.
  EXPECT_LT((table.X_WA.translation() - (corner + Vector3d(0.135, 0.135, 0.0))).norm(), 1e-12);
  EXPECT_LT(table.X_WA.rotation().angularDistance(samples[0].X_FE[0].rotation()), 1e-9);
  EXPECT_NEAR(table.spread(0, 0), 0.03 * 0.03 * 99.0 / 12.0, 1e-12);
  EXPECT_NEAR(table.spread(1, 1), 0.03 * 0.03 * 99.0 / 12.0, 1e-12);
  EXPECT_NEAR(table.spread(2, 2), 0.0, 1e-12);
  EXPECT_NEAR(table.extent.x(), 0.135, 1e-9);
  EXPECT_NEAR(table.extent.y(), 0.135, 1e-9);
  ASSERT_EQ(table.samples.size(), 100u);
  EXPECT_TRUE((table.X_WA * table.X_AE[0]).is_approx(samples[37].X_FE[0], 1e-12));
  EXPECT_TRUE((table.X_WA * table.samples[5].X_AE[0]).is_approx(samples[5].X_FE[0], 1e-12));  // in order
  // The rail: framed at the pairs' mean midpoint with their rotation, every pair's hands 40 cm apart.
  const hf::ActionObservation& rail = obs[1];
  EXPECT_LT((rail.X_WA.translation() - Vector3d(0.3 + 0.09 * 2.5, 0.0, 1.0)).norm(), 1e-12);
  EXPECT_LT(rail.X_WA.rotation().angularDistance(r), 1e-12);
  ASSERT_EQ(rail.samples.size(), 6u);
  for (const auto& sample : rail.samples) {
    ASSERT_EQ(sample.X_AE.size(), 2u);
    EXPECT_NEAR((sample.X_AE[0].translation() - sample.X_AE[1].translation()).norm(), 0.4, 1e-12);
  }
  // The unnumbered ones: each its own, at its pose.
  EXPECT_TRUE(obs[2].X_WA.is_approx(e, 1e-12));
  EXPECT_EQ(obs[2].samples.size(), 1u);
  EXPECT_EQ(obs[2].spread.norm(), 0.0);
  EXPECT_EQ(obs[2].affordances[0].source, 1);
  // An action is one label; a sample needs one or two hands.
  std::vector<hf::AffordanceSample> mixed = grid("Sp", 1, corner, 2, 1, 0.0);
  mixed[1].label = "Ln";
  EXPECT_THROW(hf::observations_from_samples(mixed, Pose3(), obs), afford::InvalidInput);
  EXPECT_THROW(hf::observations_from_samples({{"G-Pr", 0, 0.7, {1}, {}, 0}}, Pose3(), obs),
               afford::InvalidInput);
}

// A table top seen a little differently in each frame (the camera pans: a column fewer on one
// side, one more on the other) is one action, tracked by one hypothesis: its centroid moves by
// 3 cm a frame, which the region's own spread admits. Its samples are where the last frame saw
// them, whatever the filtered mean: a region's centroid is where it was seen from, not where the
// action is.
TEST(Fusion, TracksARegionWhoseVisiblePartChangesAsOneHypothesis) {
  hf::Fusion fusion{hf::FusionParams{}};
  for (int f = 0; f < 8; ++f) {
    std::vector<hf::ActionObservation> obs;
    hf::observations_from_samples(grid("Sp", 1, Vector3d(0.2 + 0.03 * f, -0.3, 0.75), 20, 20, 0.0), Pose3(),
                                  obs);
    ASSERT_EQ(obs.size(), 1u);
    const auto stats = fusion.step(f / 30.0, obs);
    EXPECT_EQ(stats.created, f == 0 ? 1u : 0u) << "frame " << f;
  }
  ASSERT_EQ(fusion.hypotheses().size(), 1u);
  const hf::Hypothesis& h = fusion.hypotheses()[0];
  EXPECT_EQ(h.belief("Sp")->observation_count, 8u);
  EXPECT_EQ(h.samples.size(), 400u);
  EXPECT_NEAR(h.extent.x(), 0.285, 1e-9);
  const auto last = grid("Sp", 1, Vector3d(0.2 + 0.21, -0.3, 0.75), 20, 20, 0.0);
  for (const auto& sample : h.samples) {
    const Pose3 X_WE = h.X_WA() * sample.X_AE[0];
    EXPECT_TRUE(
        std::any_of(last.begin(), last.end(), [&](const auto& l) { return l.X_FE[0].is_approx(X_WE, 1e-9); }))
        << "a sample at " << X_WE.translation().transpose() << " is not one of the last frame's";
  }
  // The mean lies within the region last seen.
  EXPECT_LT((h.X_WA().translation() - Vector3d(0.2 + 0.21 + 0.285, -0.3 + 0.285, 0.75)).norm(), h.extent.x());
  // Another label on the same region is another hypothesis.
  std::vector<hf::ActionObservation> obs;
  hf::observations_from_samples(grid("Ln", 1, Vector3d(0.41, -0.3, 0.75), 20, 20, 0.0), Pose3(), obs);
  EXPECT_EQ(fusion.step(8 / 30.0, obs).created, 1u);
}

// A region seen once and not again where it should be was a fragment: gone at its first miss. A
// region seen twice, and a single pose seen once, decay by the HMM and survive a miss.
TEST(Fusion, ARegionSeenOnceAndMissedIsAFragmentAndGoes) {
  hf::FusionParams params;
  const auto frame_with = [](std::vector<std::vector<hf::AffordanceSample>> parts) {
    std::vector<hf::AffordanceSample> all;
    for (auto& p : parts) all.insert(all.end(), p.begin(), p.end());
    std::vector<hf::ActionObservation> obs;
    hf::observations_from_samples(all, Pose3(), obs);
    return obs;
  };
  const auto fragment = grid("Sp", 1, Vector3d(0.0, 0.0, 0.75), 3, 3, 0.0);
  const auto steady = grid("Ln", 2, Vector3d(0.5, 0.0, 0.75), 3, 3, 0.0);
  const std::vector<hf::AffordanceSample> single = {
      {"G-Pr", 0, 0.9, {3}, {at_pose(Vector3d(0.0, 0.5, 0.75))}, 0}};
  // Something else is seen near each of them in the frame they miss, so each should have been seen.
  const auto nearby = grid("Ps", 4, Vector3d(0.1, 0.1, 0.75), 2, 2, 0.0);
  const auto near_single = grid("Ps", 5, Vector3d(0.1, 0.55, 0.75), 2, 2, 0.0);
  const auto near_steady = grid("Ps", 6, Vector3d(0.6, 0.1, 0.75), 2, 2, 0.0);
  hf::Fusion fusion(params);
  fusion.step(0.0, frame_with({fragment, steady, single}));
  fusion.step(0.1, frame_with({steady}));  // the fragment and the single pose are not seen
  const auto labels = [&] {
    std::set<std::string> out;
    for (const auto& h : fusion.hypotheses()) out.insert(h.beliefs[0].label);
    return out;
  };
  fusion.step(0.2, frame_with({nearby, near_single, near_steady}));  // now the steady region misses once
  const auto after = labels();
  EXPECT_EQ(after.count("Sp"), 0u) << "a region seen once survived its miss";
  EXPECT_EQ(after.count("Ln"), 1u) << "a region seen twice was removed at one miss";
  EXPECT_EQ(after.count("G-Pr"), 1u) << "a single pose seen once was removed at one miss";
  params.confirm_region_observations = 0;
  EXPECT_THROW(hf::Fusion{params}, afford::InvalidInput);
}

// Unimanual and bimanual observations never correspond, even at the same pose.
TEST(Fusion, KeepsUnimanualAndBimanualApart) {
  hf::Fusion fusion{hf::FusionParams{}};
  hf::ActionObservation uni = observation(Pose3()), bi = observation(Pose3(), "Bi-G-Pr");
  bi.X_AE.push_back(Pose3());
  fusion.step(0.0, {uni, bi});
  fusion.step(0.1, {uni, bi});
  EXPECT_EQ(fusion.hypotheses().size(), 2u);
  hf::ActionObservation three = uni;
  three.X_AE.resize(3);
  EXPECT_THROW(fusion.step(0.2, {three}), afford::InvalidInput);
  EXPECT_EQ(fusion.hypotheses().size(), 2u);  // nothing accepted is lost
}

TEST(Fusion, RejectsParametersOutOfRangeNamingThem) {
  hf::FusionParams p;
  p.existence.a11 = 1.5;
  try {
    hf::Fusion f(p);
    FAIL();
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("existence.a11"), std::string::npos) << e.what();
  }
  p = hf::FusionParams{};
  p.initial_sigma_position = -1.0;
  EXPECT_THROW(hf::Fusion{p}, afford::InvalidInput);
}

namespace {
std::string snapshot_path(const std::string& name) {
  return ::testing::TempDir() + "/afford_snapshot_" + std::to_string(::getpid()) + "_" + name;
}
std::string error_of(const std::function<void()>& f) { return afford::test::invalid_input_message(f); }
}  // namespace

// A restart restores exactly the state saved: ids, filters, beliefs and times; new hypotheses
// continue the ids, and the next step behaves as it would have without the restart.
TEST(Snapshot, RestoresTheFusedStateExactly) {
  std::mt19937_64 rng(3);
  const Pose3 a = random_pose(rng), b = random_pose(rng);
  hf::Fusion fusion{hf::FusionParams{}};
  for (int f = 0; f < 8; ++f) {
    auto oa = observation(plus_r3so3(a, noise(rng, 0.02, 0.003)), "Bi-Tn", 0.7);
    oa.X_AE.push_back(Pose3(Eigen::Quaterniond(0, 0, 0, 1), Vector3d(0, 0.3, 0)));
    oa.primitive_ids = {4, 9};
    fusion.step(0.1 * f, {oa, observation(plus_r3so3(b, noise(rng, 0.02, 0.003)))}, std::nullopt, f % 3);
  }
  ASSERT_GE(fusion.hypotheses().size(), 2u);
  const std::string path = snapshot_path("exact");
  hf::save_snapshot(fusion, path, 1700000000.5);
  const hf::Snapshot s = hf::load_snapshot(path, fusion.params().ukf_alpha);
  EXPECT_EQ(s.next_id, fusion.next_id());
  EXPECT_DOUBLE_EQ(s.saved_at, 1700000000.5);
  ASSERT_EQ(s.hypotheses.size(), fusion.hypotheses().size());
  for (std::size_t i = 0; i < s.hypotheses.size(); ++i) {
    const auto &x = fusion.hypotheses()[i], &y = s.hypotheses[i];
    EXPECT_EQ(y.id, x.id);
    // Doubles are stored as they are; the filter re-normalizes the quaternion and re-symmetrizes the
    // covariance when it is built, which moves them by rounding only (~1e-16).
    EXPECT_EQ(y.filter.mean().translation(), x.filter.mean().translation());
    EXPECT_TRUE(y.filter.mean().rotation().coeffs().isApprox(x.filter.mean().rotation().coeffs(), 1e-14));
    EXPECT_TRUE(y.filter.covariance().isApprox(x.filter.covariance(), 1e-12));
    ASSERT_EQ(y.X_AE.size(), x.X_AE.size());
    for (std::size_t k = 0; k < x.X_AE.size(); ++k)
      EXPECT_EQ(y.X_AE[k].translation(), x.X_AE[k].translation());
    EXPECT_EQ(y.primitive_ids, x.primitive_ids);
    ASSERT_EQ(y.beliefs.size(), x.beliefs.size());
    for (std::size_t k = 0; k < x.beliefs.size(); ++k) {
      EXPECT_EQ(y.beliefs[k].label, x.beliefs[k].label);
      EXPECT_EQ(y.beliefs[k].source, x.beliefs[k].source);
      EXPECT_EQ(y.beliefs[k].certainty, x.beliefs[k].certainty);
      EXPECT_EQ(y.beliefs[k].existence.probability(), x.beliefs[k].existence.probability());
      EXPECT_EQ(y.beliefs[k].observation_count, x.beliefs[k].observation_count);
      EXPECT_EQ(y.beliefs[k].streams, x.beliefs[k].streams);
    }
    EXPECT_EQ(y.first_seen, x.first_seen);
    EXPECT_EQ(y.last_seen, x.last_seen);
    EXPECT_EQ(y.last_update, x.last_update);
  }
  // The restarted fusion and the original take the same next step.
  hf::Fusion restarted{hf::FusionParams{}};
  restarted.restore(s.hypotheses, s.next_id);
  const auto next = {observation(plus_r3so3(a, noise(rng, 0.02, 0.003))), observation(random_pose(rng))};
  fusion.step(0.9, next);
  restarted.step(0.9, next);
  ASSERT_EQ(restarted.hypotheses().size(), fusion.hypotheses().size());
  for (std::size_t i = 0; i < fusion.hypotheses().size(); ++i) {
    EXPECT_EQ(restarted.hypotheses()[i].id, fusion.hypotheses()[i].id);
    EXPECT_LT(
        (restarted.hypotheses()[i].X_WA().translation() - fusion.hypotheses()[i].X_WA().translation()).norm(),
        1e-12);
    EXPECT_NEAR(restarted.hypotheses()[i].existence(), fusion.hypotheses()[i].existence(), 1e-12);
  }
  EXPECT_THROW(restarted.restore(s.hypotheses, 1), afford::InvalidInput);  // ids would repeat
  std::filesystem::remove(path);
}

TEST(Snapshot, CorruptTruncatedOrForeignFilesAreRefusedNamingWhy) {
  hf::Fusion fusion{hf::FusionParams{}};
  fusion.step(0.0,
              {observation(Pose3()), observation(Pose3(Eigen::Quaterniond::Identity(), Vector3d(1, 0, 0)))});
  const std::string path = snapshot_path("bad");
  hf::save_snapshot(fusion, path, 0.0);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto write = [&](const std::string& b) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
  };
  const auto load = [&] { hf::load_snapshot(path, 1e-3); };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  write(flipped);
  EXPECT_NE(error_of(load).find("checksum mismatch"), std::string::npos);
  write(bytes.substr(0, bytes.size() - 9));
  EXPECT_NE(error_of(load).find("truncated"), std::string::npos);
  std::string other = bytes;
  other[8] = 9;  // version 9
  write(other);
  EXPECT_NE(error_of(load).find("version 9"), std::string::npos);
  write("{\"hypotheses\": []}");
  EXPECT_NE(error_of(load).find("not a fusion snapshot"), std::string::npos);
  EXPECT_NE(error_of(load).find(path), std::string::npos);  // every message names the file
  std::filesystem::remove(path);
  EXPECT_NE(error_of(load).find("cannot open"), std::string::npos);
}

// The fusion paper's Table I on surface patches, with a closed-form case for each heuristic: the
// affordances at or above the threshold, the hand's pose on the patch, one observation per patch.
TEST(PatchHeuristics, FusionTableOneGraspablePushablePlacable) {
  auto patch = [](const Vector3d& n, double kmin, double kmax, double area, double radius) {
    afford::domain::SurfacePatch p;
    p.normal = n.normalized();
    p.kappa_min = kmin, p.kappa_max = kmax, p.area = area, p.radius = radius;
    Eigen::Matrix3d L;  // the LCF: z = n, y some tangent direction
    L.col(2) = p.normal;
    L.col(1) = p.normal.unitOrthogonal();
    L.col(0) = L.col(1).cross(L.col(2));
    p.local_curvature_frame = Pose3(L, Vector3d(0.1 * radius, 0, 0));
    return p;
  };
  const std::vector<afford::domain::SurfacePatch> patches = {
      patch({0, 0, 1}, -25, -20, 0.003, 0.03),           // 0 top of a ball: graspable
      patch({1, 0, 0}, -0.5, 0.5, 0.003, 0.03),          // 1 flat wall patch: pushable
      patch({0, 0, 1}, -0.5, 0.5, 0.003, 0.03),          // 2 flat up: placable
      patch(Vector3d(1, 0, 1), -0.5, 0.5, 0.003, 0.03),  // 3 flat 45 degrees: none
      patch({0, 0, 1}, -25, -20, 0.05, 0.2),             // 4 convex but too big for the hand
      patch({0, 0, -1}, -25, -20, 0.003, 0.03)};         // 5 convex facing down: not graspable
  const hf::PatchHeuristicParams params;                 // ARMAR-III's hand span, threshold 0.5
  const Vector3d up = Vector3d::UnitZ();
  EXPECT_GT(hf::patch_affordances(patches[0], up, params).grasp, 0.99);
  EXPECT_LT(hf::patch_affordances(patches[0], up, params).place, 0.5);
  EXPECT_GT(hf::patch_affordances(patches[1], up, params).push, 0.99);
  EXPECT_LT(hf::patch_affordances(patches[1], up, params).grasp, 0.5);
  EXPECT_GT(hf::patch_affordances(patches[2], up, params).place, 0.99);
  EXPECT_LT(hf::patch_affordances(patches[2], up, params).push, 0.5);
  const hf::PatchAffordances tilted = hf::patch_affordances(patches[3], up, params);
  EXPECT_LT(std::max({tilted.grasp, tilted.push, tilted.place}), 0.5);
  EXPECT_LT(hf::patch_affordances(patches[4], up, params).grasp, 0.5);
  EXPECT_LT(hf::patch_affordances(patches[5], up, params).grasp, 0.5);
  // A hand span under twice the ball's radius: no longer graspable.
  hf::PatchHeuristicParams small = params;
  small.hand_span = 0.05;
  EXPECT_LT(hf::patch_affordances(patches[0], up, small).grasp, 0.5);

  // The frame F is 1 m up the world's x axis, turned a quarter about z (up unchanged).
  const Pose3 X_WF(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ())), Vector3d(1, 0, 0));
  std::vector<hf::ActionObservation> out;
  hf::observations_from_patches(patches, up, params, 3, X_WF, out);
  ASSERT_EQ(out.size(), patches.size());  // a patch that affords nothing is still an observation
  // Patches 3-5 afford nothing: tilted by 45 degrees, too large, facing down (and vertical normals
  // are not horizontal, so they are not pushable either).
  const std::vector<std::vector<std::string>> expected = {{"G"}, {"Ps"}, {"Sp"}, {}, {}, {}};
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const auto& o = out[i];
    EXPECT_TRUE(o.X_WA.is_approx(X_WF * patches[i].local_curvature_frame, 1e-12)) << i;
    EXPECT_NEAR(o.extent.x(), patches[i].radius, 1e-12);
    std::vector<std::string> got;
    for (const auto& a : o.affordances) {
      got.push_back(a.label);
      EXPECT_EQ(a.source, 3u);
      EXPECT_GE(a.certainty, params.threshold);
    }
    EXPECT_EQ(got, expected[i]) << i;
    if (expected[i].empty()) continue;
    // The hand: z into the surface, y the LCF's y.
    const Eigen::Matrix3d R = (o.X_WA * o.X_AE[0]).rotation_matrix();
    const Vector3d n_W = X_WF.rotation() * patches[i].normal;
    EXPECT_NEAR(R.col(2).dot(-n_W), 1.0, 1e-9) << i;
    EXPECT_NEAR(R.col(1).dot(o.X_WA.rotation_matrix().col(1)), 1.0, 1e-9) << i;
  }
}
