// Demonstration learning: the Dimroth-Watson normalizer against Monte Carlo integration on S^3
// (and the paper's eq. 22 against it), EM recovering planted modes, the demonstration file
// format and its error reports, the synthetic oracle on hand-built grasps, planted shared
// affordances recovered by the Gibbs sampler, held-out likelihood against the baseline, model
// files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <set>

#include "afford/common/error.hpp"
#include "afford/demonstration_learning/model_tools.hpp"
#include "afford/demonstration_learning/synthetic.hpp"
#include "test_support.hpp"

namespace dl = afford::demonstration_learning;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

Quaterniond random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
}

// Samples DW(mode, kappa) by rejection from the uniform distribution on S^3 (fine for moderate kappa).
Quaterniond sample_watson(const Quaterniond& mode, double kappa, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    const Quaterniond q = random_unit(rng);
    const double c = q.coeffs().dot(mode.coeffs());
    if (u(rng) < std::exp(kappa * (c * c - 1.0))) return u(rng) < 0.5 ? q : Quaterniond(-q.coeffs());
  }
}

// The synthetic study of the evaluation: 18 training objects of three families, 12 novel ones.
dl::SyntheticWorld world_of(std::uint64_t seed) { return dl::make_world({}, seed); }

}  // namespace

TEST(DimrothWatson, NormalizerMatchesMonteCarloOnS3AndThePapersEq22DoesNot) {
  // E_uniform[exp(kappa (q . m)^2)] over S^3 is 1F1(1/2; 2; kappa) (p = 4); the paper's eq. 22
  // writes 1F1(1/2; 3/2; kappa), the normalizer on S^2.
  std::mt19937_64 rng(3);
  const Quaterniond m = random_unit(rng);
  for (double kappa : {0.5, 2.0, 8.0}) {
    double sum = 0.0, sum2 = 0.0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
      const double c = random_unit(rng).coeffs().dot(m.coeffs());
      const double v = std::exp(kappa * c * c);
      sum += v;
      sum2 += v * v;
    }
    const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(std::exp(dl::log_kummer_half(2.0, kappa)), mean, 4 * se) << kappa;
    EXPECT_GT(std::abs(std::exp(dl::log_kummer_half(1.5, kappa)) - mean), 10 * se) << kappa;
  }
}

TEST(DimrothWatson, NormalizerIsStableForLargeConcentrations) {
  // Series and asymptotic expansion agree where they meet (kappa = 30): the function's slope
  // there is about 1 - 1.5 / 30, so 2e-6 apart in kappa they differ by about 1.9e-6.
  EXPECT_NEAR(dl::log_kummer_half(2.0, 30.000001) - dl::log_kummer_half(2.0, 29.999999), 1.9e-6, 1e-8);
  EXPECT_NEAR(dl::watson_mean_square(2.0, 30.000001), dl::watson_mean_square(2.0, 29.999999), 1e-8);
  for (double kappa : {1e3, 1e4, 1e6}) EXPECT_TRUE(std::isfinite(dl::log_kummer_half(2.0, kappa)));
  // Large kappa: log M ~ kappa - 1.5 log kappa + log(Gamma(2) / Gamma(1/2)).
  EXPECT_NEAR(dl::log_kummer_half(2.0, 1e6), 1e6 - 1.5 * std::log(1e6) - std::lgamma(0.5), 1e-5);
  // Small kappa: 1 + kappa / 4 + ...
  EXPECT_NEAR(dl::log_kummer_half(2.0, 1e-6), std::log1p(1e-6 / 4), 1e-12);
  // The M-step's inverse: A(kappa) = r2 round-trips.
  for (double kappa : {0.3, 5.0, 80.0, 2000.0})
    EXPECT_NEAR(dl::watson_concentration(2.0, dl::watson_mean_square(2.0, kappa)), kappa, 1e-6 * kappa);
  EXPECT_EQ(dl::watson_concentration(2.0, 0.2), 0.0);  // below 1/4: no bipolar concentration
}

TEST(DimrothWatson, EmRecoversPlantedModesWithin5Degrees) {
  std::mt19937_64 rng(11);
  std::vector<Quaterniond> modes = {Quaterniond::Identity(),
                                    Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX())),
                                    Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitY())),
                                    Quaterniond(Eigen::AngleAxisd(2.0, Vector3d(1, 1, 0).normalized()))};
  std::vector<Quaterniond> data;
  for (const auto& m : modes)
    for (int i = 0; i < 150; ++i) data.push_back(sample_watson(m, 200.0, rng));  // ~4 deg spread, signs mixed
  dl::MixtureParams p;
  p.components = 4;
  p.seed = 5;
  const auto mixture = dl::fit_orientation_mixture(data, p);
  for (const auto& m : modes) {
    double best = M_PI;
    int which = -1;
    for (std::size_t k = 0; k < mixture.components.size(); ++k) {
      const double a = dl::rotation_angle(m, mixture.components[k].mode);
      if (a < best) best = a, which = static_cast<int>(k);
    }
    EXPECT_LT(best, 5.0 * M_PI / 180) << "mode " << m.coeffs().transpose();
    EXPECT_NEAR(mixture.weights[which], 0.25, 0.05);
    EXPECT_GT(mixture.components[which].kappa, 100.0);
    // Eq. 3: a sample near the mode, and its antipode, get that component.
    EXPECT_EQ(mixture.feature(m), which);
    EXPECT_EQ(mixture.feature(Quaterniond(-m.coeffs())), which);
  }
  EXPECT_THROW(dl::fit_orientation_mixture({Quaterniond::Identity()}, p), afford::InvalidInput);
}

TEST(Demonstrations, FileRoundTripAndMalformedLinesNamedAndSkipped) {
  dl::Demonstration d;
  d.object_id = "mug";
  d.blob << 120.5, 3.25, 3.25, 300.0;
  d.centroid = Vector3d(0.6, -0.1, 0.8);
  d.hand_position = Vector3d(0.01, -0.02, 0.09);
  d.hand_orientation = Quaterniond(Eigen::AngleAxisd(0.7, Vector3d(0, 1, 1).normalized()));
  const std::string path = ::testing::TempDir() + "/afford_demonstrations.txt";
  {
    std::ofstream out(path);
    out << "# object_id b00 b01 b10 b11 cx cy cz px py pz qx qy qz qw\n";
    out << dl::format_demonstration(d) << "\n";
    out << "mug 1 0 0 1 0 0 0 0 0 0 0 0 0\n";       // 3: too few fields
    out << "mug 1 0 0 1 0 0 0 0 0 zero 0 0 0 1\n";  // 4: not a number
    out << "mug 1 2 0 1 0 0 0 0 0 0 0 0 0 1\n";     // 5: blob not symmetric
    out << "mug -1 0 0 1 0 0 0 0 0 0 0 0 0 1\n";    // 6: blob not positive
    out << "mug 1 0 0 1 0 0 0 0 0 0 0 0 0 2\n";     // 7: quaternion not unit
    out << "\n";
    out << dl::format_demonstration(d) << "  # a comment\n";  // 9: fine
    out << "mug 1 0 0 1 0 0 0 0 0 0 0 0 0 1 7\n";             // 10: too many fields
  }
  std::vector<dl::LineError> errors;
  const auto read = dl::read_demonstrations(path, errors);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].object_id, "mug");
  EXPECT_TRUE(read[0].blob.isApprox(d.blob, 1e-15));
  EXPECT_TRUE(read[0].hand_position.isApprox(d.hand_position, 1e-15));
  EXPECT_TRUE(read[0].hand_orientation.isApprox(d.hand_orientation, 1e-15));
  ASSERT_EQ(errors.size(), 6u);
  const int lines[] = {3, 4, 5, 6, 7, 10};
  const char* words[] = {"ends before",       "not a number", "not symmetric",
                         "positive definite", "norm",         "more than 15"};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(errors[i].line, lines[i]);
    EXPECT_NE(errors[i].message.find(words[i]), std::string::npos) << errors[i].message;
    EXPECT_NE(errors[i].message.find(":" + std::to_string(lines[i]) + ":"), std::string::npos)
        << errors[i].message;
  }
  EXPECT_THROW(dl::read_demonstrations("/nonexistent/demos.txt", errors), afford::InvalidInput);
}

TEST(SyntheticWorld, OracleOnHandBuiltGrasps) {
  dl::SyntheticObject can{"can", true, Vector3d(0.07, 0.07, 0.12)};
  dl::HandModel hand;
  const auto grasps = dl::planted_grasps(can, hand);
  EXPECT_EQ(grasps.size(), 4u);  // top (closing either way), front, side
  for (const auto& g : grasps) EXPECT_TRUE(dl::grasp_succeeds(can, g.position, g.orientation, hand));
  const Quaterniond top = grasps[0].orientation;
  // Too far above (the fingers close 8 cm in front of the palm), inside, below the table.
  EXPECT_FALSE(dl::grasp_succeeds(can, Vector3d(0, 0, 0.06 + 0.1), top, hand));
  EXPECT_FALSE(dl::grasp_succeeds(can, Vector3d(0, 0, 0.0), top, hand));
  // Palm turned 60 degrees away from the top face.
  const Quaterniond tilted = top * Quaterniond(Eigen::AngleAxisd(1.05, Vector3d::UnitX()));
  EXPECT_FALSE(dl::grasp_succeeds(can, Vector3d(0, 0, 0.09), tilted, hand));
  // A can wider than the hand's 13 cm span cannot be closed around.
  dl::SyntheticObject drum{"drum", true, Vector3d(0.2, 0.2, 0.3)};
  EXPECT_TRUE(dl::planted_grasps(drum, hand).empty());
  // The flat box: its 22 cm depth is too long to close across from the side.
  const auto flat = dl::planted_grasps(dl::SyntheticObject{"flat", false, Vector3d(0.22, 0.10, 0.05)}, hand);
  for (const auto& g : flat) EXPECT_NE(g.type, 2);
}

TEST(GraspModel, RecoversPlantedSharedAffordancesAndBeatsTheBaseline) {
  AFFORD_SKIP_UNDER_SANITIZERS("trains the topic model on synthetic demonstrations; reads no outside input");
  const dl::SyntheticWorld world = world_of(1);
  dl::ModelParams p;
  const dl::Model model = dl::Model::train(world.train, p);
  ASSERT_EQ(model.samples().size(), 10u);  // the paper's 10 stored samples
  double ari = 0.0;
  for (const auto& s : model.samples()) ari += dl::adjusted_rand_index(s.assignment, world.planted);
  ari /= model.samples().size();
  EXPECT_GE(ari, 0.9);
  // Affordances are shared: every used affordance holds grasps of several objects of its family.
  const auto& last = model.samples().back();
  for (std::size_t j = 0; j < last.affordances.size(); ++j) {
    if (last.affordances[j].count == 0) continue;
    std::set<std::string> objects;
    for (std::size_t i = 0; i < last.assignment.size(); ++i)
      if (last.assignment[i] == static_cast<int>(j)) objects.insert(world.train[i].object_id);
    EXPECT_GE(objects.size(), 5u) << "affordance " << j;
  }
  // Held-out demonstrations of novel objects: the model's predictive density beats the baseline's.
  double learned = 0.0, baseline = 0.0;
  for (const auto& d : world.test) {
    learned += model.predictive_log_likelihood(d);
    baseline += dl::naive_log_likelihood(d, 580, 1.0, p.orientations);
  }
  EXPECT_GT(learned / world.test.size(), baseline / world.test.size() + 1.0);
  // And its candidates grasp the novel objects more often than the naive ones (6 each, eq. 16).
  std::mt19937_64 rng(2);
  int model_hits = 0, naive_hits = 0;
  for (const auto& o : world.test_objects) {
    const auto blob = dl::blob_feature(o, 580, 1.0, 0.05, rng);
    for (const auto& c : model.propose(blob, 6, rng))
      model_hits += dl::grasp_succeeds(o, c.position, c.orientation, {});
    for (const auto& c : dl::naive_candidates(blob, 580, 1.0, 6, rng))
      naive_hits += dl::grasp_succeeds(o, c.position, c.orientation, {});
  }
  EXPECT_GE(model_hits, naive_hits + 10) << model_hits << " vs " << naive_hits << " of 72";
}

TEST(GraspModel, TrainingIsReproducibleAndModelFilesRoundTrip) {
  const dl::SyntheticWorld world = world_of(2);
  dl::ModelParams p;
  p.burn_in = 20;
  p.chains = 1;
  const dl::Model a = dl::Model::train(world.train, p);
  const dl::Model b = dl::Model::train(world.train, p);
  EXPECT_EQ(a.samples().back().assignment, b.samples().back().assignment);
  const std::string path = ::testing::TempDir() + "/afford_grasp_model.json";
  a.save(path);
  const dl::Model c = dl::Model::load(path);
  for (const auto& d : world.test)
    EXPECT_NEAR(c.predictive_log_likelihood(d), a.predictive_log_likelihood(d), 1e-9);
  EXPECT_EQ(c.objects(), a.objects());
  // Bad files name what is wrong.
  std::ofstream(path) << "{\"format\": \"something else\"}";
  EXPECT_THROW(dl::Model::load(path), afford::InvalidInput);
  std::ofstream(path) << "{ not json";
  EXPECT_THROW(dl::Model::load(path), afford::InvalidInput);
  std::ofstream(path) << "{\"format\": \"afford_grasp_affordance_model\", \"version\": 1}";
  try {
    dl::Model::load(path);
    FAIL();
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("missing or mistyped"), std::string::npos) << e.what();
  }
  // Bad parameters and too little data.
  p.blob_dof = 2.0;
  EXPECT_THROW(dl::Model::train(world.train, p), afford::InvalidInput);
  EXPECT_THROW(dl::Model::train({world.train[0]}, dl::ModelParams{}), afford::InvalidInput);
}

// The executable's `synthesize` then `train`: the file written holds the synthetic world's
// training demonstrations exactly, and the model trained from it is the one trained in memory.
TEST(ModelTools, SynthesizedDemonstrationsTrainTheSameModelAsInMemory) {
  const std::string demos = ::testing::TempDir() + "/afford_synthetic_demos.txt";
  const std::string model_path = ::testing::TempDir() + "/afford_tools_model.json";
  const dl::SyntheticWorld world = dl::make_world({}, 3);
  EXPECT_EQ(dl::write_synthetic_demonstrations(demos, 3), world.train.size());
  std::vector<dl::LineError> errors;
  const auto read = dl::read_demonstrations(demos, errors);
  EXPECT_TRUE(errors.empty());
  ASSERT_EQ(read.size(), world.train.size());
  // 17 significant digits read back exactly; the reader renormalizes the hand's quaternion (a
  // few ulp).
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].object_id, world.train[i].object_id) << "line " << i + 2;
    EXPECT_EQ(read[i].blob, world.train[i].blob) << "line " << i + 2;
    EXPECT_EQ(read[i].hand_position, world.train[i].hand_position) << "line " << i + 2;
    EXPECT_LT(read[i].hand_orientation.angularDistance(world.train[i].hand_orientation), 1e-12)
        << "line " << i + 2;
  }
  dl::ModelParams p;
  p.burn_in = 20;
  p.chains = 1;
  const dl::Model trained = dl::train_model_files({demos}, p, model_path);
  const dl::Model loaded = dl::Model::load(model_path);
  EXPECT_EQ(loaded.objects(), trained.objects());
  EXPECT_EQ(trained.samples().back().assignment,
            dl::Model::train(world.train, p).samples().back().assignment);
  EXPECT_THROW(dl::train_model_files({demos + ".missing"}, p, model_path), afford::InvalidInput);
  EXPECT_THROW(dl::write_synthetic_demonstrations("/nonexistent/dir/demos.txt", 1), afford::InvalidInput);
}

TEST(GraspModel, AdjustedRandIndex) {
  EXPECT_NEAR(dl::adjusted_rand_index({0, 0, 1, 1}, {5, 5, 3, 3}), 1.0, 1e-12);  // same partition
  EXPECT_NEAR(dl::adjusted_rand_index({0, 0, 1, 1, 2, 2}, {0, 1, 0, 1, 0, 1}), -4.0 / 11.0,
              1e-12);  // by hand: (0 - 1.2) / (4.5 - 1.2)
}
