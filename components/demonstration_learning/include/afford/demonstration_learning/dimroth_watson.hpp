// Canonical hand orientations (demonstration paper III-C): a mixture of Dimroth-Watson
// distributions on unit quaternions, fitted by EM, and the orientation feature w_p of eq. 3.
//
// DW(q | q^, kappa) = exp(kappa (q . q^)^2) / M(1/2, p/2, kappa) with respect to the uniform
// probability measure on the unit sphere S^(p-1). q and -q are the same rotation and get the same
// density (antipodal symmetry). Unit quaternions live on S^3 (p = 4), so the normalizer is
// 1F1(1/2; 2; kappa); the paper's eq. 22 writes 1F1(1/2; 3/2; kappa), which is S^2's (p = 3) and
// does not normalize a density over quaternions (the test integrates both by Monte Carlo).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace afford::demonstration_learning {

// log 1F1(1/2; b; kappa) for kappa >= 0: the power series summed in log space up to kappa = 30
// (no overflow: each term is formed from the previous one's logarithm), the large-kappa
// asymptotic expansion Gamma(b)/Gamma(1/2) e^kappa kappa^(1/2 - b) (1 + sum_n c_n / kappa^n)
// beyond, summed to its smallest term (relative error about e^-kappa, 1e-13 at the switch).
double log_kummer_half(double b, double kappa);

// A(kappa) = d/dkappa log 1F1(1/2; b; kappa) = E[(q . q^)^2] under the distribution.
double watson_mean_square(double b, double kappa);
// The kappa >= 0 with watson_mean_square(b, kappa) = r2 (the M-step); 0 for r2 <= 1/(2b).
double watson_concentration(double b, double r2);

struct DimrothWatson {
  Eigen::Quaterniond mode = Eigen::Quaterniond::Identity();
  double kappa = 0.0;
  // Log density with respect to the uniform probability measure on S^3.
  double log_density(const Eigen::Quaterniond& q) const;
};

struct OrientationMixture {
  std::vector<DimrothWatson> components;
  std::vector<double> weights;
  double log_likelihood = 0.0;  // of the data it was fitted to
  int iterations = 0;
  // Eq. 3: the index of the component with the highest likelihood (weights not used).
  int feature(const Eigen::Quaterniond& q) const;
};

struct MixtureParams {
  int components = 6;  // Q; the paper uses 6
  int max_iterations = 200;
  double tolerance = 1e-8;  // on the mean log-likelihood
  double max_kappa = 1e4;   // caps a component that collapses onto a few points
  std::uint64_t seed = 1;   // k-means++-style seeding on |q . q'|
};

// EM for the mixture. Throws InvalidInput for fewer quaternions than components or a
// non-finite or zero quaternion.
OrientationMixture fit_orientation_mixture(const std::vector<Eigen::Quaterniond>& quaternions,
                                           const MixtureParams& params);

// The angle between two rotations in radians, in [0, pi] (q and -q the same).
double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace afford::demonstration_learning
