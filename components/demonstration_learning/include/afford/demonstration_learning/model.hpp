// The shared grasp affordance model (demonstration paper IV-V): objects are documents, grasps
// their words, affordances the topics shared by all objects (eq. 5):
//   theta_m ~ Dirichlet(alpha),  z ~ Mult(theta_m),
//   b | z = j ~ Inv-Wishart(psi_j, u_j),  w | z = j ~ Mult(phi_j),  x | z = j ~ N(mu_j, Sigma_j),
// trained by the collapsed Gibbs sampler of eqs. 10-15, and used to propose grasps for a novel
// object from its blob feature alone (eqs. 16-18).
//
// Two readings where the paper's text cannot be taken literally, both documented in the README:
//  - Eq. 12's denominator sums over the orientations k of affordance j: (n_kj + beta) /
//    (n_j + Q beta); as printed it sums over affordances, which is not a distribution over k.
//  - Eq. 15's psi_hat = (Psi0 + sum b) / n is used as the mean of the blob's inverse-Wishart
//    (its scale is psi_hat (u_hat - 3)), with the prior counted as one pseudo-observation:
//    psi_hat = (Psi0 + sum b) / (n + 1). Taken as the scale itself, the distribution's mean would
//    shrink as 1 / (u0 + n) away from every blob of the affordance; and 1 / n is undefined for
//    an empty affordance.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "afford/demonstration_learning/demonstrations.hpp"
#include "afford/demonstration_learning/dimroth_watson.hpp"

namespace afford::demonstration_learning {

struct ModelParams {
  int affordances = 10;  // A; the paper uses 10
  int orientations = 6;  // Q canonical orientations; the paper uses 6
  // The paper gives no values for alpha, beta, u0, Psi0, nu, Xi; these recover planted affordances
  // in the synthetic evaluation (afford_eval demonstration --synthetic).
  double alpha = 5.0;             // symmetric Dirichlet over affordances per object (eq. 11)
  double beta = 0.5;              // symmetric Dirichlet over orientations per affordance (eq. 12)
  double blob_dof = 5.0;          // u0 (> 3 for a 2x2 inverse-Wishart with a mean)
  double blob_prior = 0.0;        // Psi0 = blob_prior * I [px^2]; 0: the mean training blob
  double position_dof = 5.0;      // nu (> 4, eq. 13's delta)
  double position_prior = 0.015;  // Xi = position_prior^2 I [m^2]: a lone grasp's spread
  int burn_in = 200;              // the paper's 200
  int lag = 10;                   // the paper's 10
  int samples = 10;               // the paper's 10
  std::uint64_t seed = 1;
  int chains = 4;  // independent chains; the best explained is kept (not in the paper)
  template <class V>
  void visit(V& v) {
    v("affordances", affordances, "A, shared affordances (paper: 10)");
    v("orientations", orientations, "Q, canonical hand orientations (paper: 6)");
    v("alpha", alpha, "Dirichlet over affordances per object (eq. 11)");
    v("beta", beta, "Dirichlet over orientations per affordance (eq. 12)");
    v("blob_dof", blob_dof, "u0, inverse-Wishart degrees of freedom of the blob prior (> 3)");
    v("blob_prior", blob_prior, "Psi0 = blob_prior * I [px^2]; 0 = the mean training blob");
    v("position_dof", position_dof, "nu, inverse-Wishart degrees of freedom of the position prior (> 4)");
    v("position_prior", position_prior, "Xi = position_prior^2 I [m]: the spread of a lone grasp");
    v("burn_in", burn_in, "Gibbs sweeps before the first stored sample (paper: 200)");
    v("lag", lag, "sweeps between stored samples (paper: 10)");
    v("samples", samples, "stored samples (paper: 10)");
    v("seed", seed, "random seed; training is reproducible for a seed");
    v("chains", chains, "independent Gibbs chains; the one that explains the data best is kept");
  }
  void validate() const;
};

// One affordance as estimated from one posterior sample.
struct AffordanceEstimate {
  int count = 0;                                             // n_j
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();            // mu_hat (eq. 13) [m, object frame]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // Sigma_hat (eq. 13)
  Eigen::Matrix2d blob_mean = Eigen::Matrix2d::Identity();   // psi_hat (eq. 15)
  double blob_dof = 0.0;                                     // u_hat (eq. 15)
  std::vector<double> orientation;  // phi_j over the Q canonical orientations (eq. 12)
};

struct PosteriorSample {
  std::vector<AffordanceEstimate> affordances;  // A of them
  std::vector<std::vector<double>> theta;       // per training object (eq. 11)
  std::vector<int> assignment;                  // z per training demonstration
};

struct GraspCandidate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in the frame of the centroid given
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  int affordance = -1;  // index in its sample (-1: baseline)
  int sample = -1;
};

struct TrainingProgress {
  int chain = 0, chains = 0, sweep = 0, sweeps = 0, used_affordances = 0;
  double log_likelihood = 0.0;  // of z given the data, up to a constant (for watching convergence)
};

class Model {
 public:
  Model() = default;

  // Fits the canonical orientations (EM, Q components) and runs the Gibbs sampler. Throws
  // InvalidInput for bad parameters, fewer than two demonstrations or fewer than Q.
  // `canonical`, when given, are the canonical orientations to use instead of fitting them (they
  // must have Q components).
  static Model train(const std::vector<Demonstration>& data, const ModelParams& params,
                     const std::function<void(const TrainingProgress&)>& progress = {},
                     const OrientationMixture* canonical = nullptr);

  const ModelParams& params() const { return params_; }
  const OrientationMixture& orientations() const { return orientations_; }
  const std::vector<PosteriorSample>& samples() const { return samples_; }
  const std::vector<std::string>& objects() const { return objects_; }
  int chain() const { return chain_; }
  double chain_score() const { return chain_score_; }

  // Eq. 17 (uniform prior) or, with `average_prior`, eq. 18: p(z = i | b) for sample s, over the
  // affordances with data.
  std::vector<double> affordance_posterior(const Eigen::Matrix2d& blob, std::size_t s,
                                           bool average_prior = false) const;
  // Eq. 16: `n` candidate grasps for a novel object with blob `blob`; candidate k uses sample
  // k mod samples. Positions are relative to the object's centroid; orientations are the modes
  // of the canonical orientations drawn.
  std::vector<GraspCandidate> propose(const Eigen::Matrix2d& blob, int n, std::mt19937_64& rng,
                                      bool average_prior = false) const;
  // log p(x, w | b) of a held-out demonstration, averaged over the samples (the affordance
  // integrated out with eq. 17's posterior; w is the demonstration's orientation feature).
  double predictive_log_likelihood(const Demonstration& d) const;

  // JSON (versioned); load throws InvalidInput naming the file and field.
  void save(const std::string& path) const;
  static Model load(const std::string& path);

 private:
  ModelParams params_;
  OrientationMixture orientations_;
  std::vector<PosteriorSample> samples_;
  std::vector<std::string> objects_;
  int chain_ = 0;
  double chain_score_ = 0.0;
};

// log Inv-Wishart(b | mean M, dof u) for 2x2 b, with scale M (u - 3) (mean M).
double log_inverse_wishart_2(const Eigen::Matrix2d& b, const Eigen::Matrix2d& mean, double dof);
// log N(x | mu, Sigma) in 3D.
double log_normal_3(const Eigen::Vector3d& x, const Eigen::Vector3d& mean, const Eigen::Matrix3d& covariance);

// Adjusted Rand index of two labelings of the same items (Hubert & Arabie 1985).
double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b);

}  // namespace afford::demonstration_learning
