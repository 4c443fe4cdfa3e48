// Unscented Kalman filter on manifolds (UKF-M) for one pose, after Brossard, Barrau and Bonnabel,
// "A Code for Unscented Kalman Filtering on Manifolds (UKF-M)", ICRA 2020 — the implementation the
// fusion paper uses (III-C.2, its ref. [29]).
//
// State: X = (R, t) in R^3 x SO(3) with the 6x6 covariance P of the tangent [rotation; translation]
// (geometry::plus_r3so3 / minus_r3so3). Why R^3 x SO(3) and not SE(3): the paper models
// p(t | C) and p(R | C) independently and searches correspondences in world-frame spheres of
// radius 3 sigma; with SE(3)'s right plus the translation uncertainty would live in the body frame
// and be coupled to the rotation through the SE(3) Jacobian, so every gate would need the
// covariance transported first. In R^3 x SO(3) the position block of P is the world-frame
// position covariance itself.
//
// Sigma points (UKF-M, eqs. of its Sec. III): with d = 6 and lambda = (alpha^2 - 1) d,
//   xi_j = +-sqrt(d + lambda) col_j(chol(P)),  chi_j = X (+) xi_j,
//   weights  w_m0 = lambda / (d + lambda),  w_c0 = w_m0 + 3 - alpha^2,  w_j = 1 / (2 (d + lambda)).
// The update retracts K (y - y_bar) with (+); the covariance is symmetrized and kept positive
// definite (eigenvalues floored) after every step.
#pragma once

#include "afford/common/error.hpp"
#include "afford/common/geometry.hpp"

namespace afford::hypothesis_fusion {

using geometry::Matrix6d;
using geometry::Pose3;
using geometry::Vector6d;

// Symmetrizes `p` and floors its eigenvalues at `floor` when it is not positive definite.
void keep_spd(Matrix6d& p, double floor = 1e-14);

// The filter's steps are compiled once, in ukf.cpp: their fixed-size Eigen decompositions and
// products cost about 20 s of template instantiation in every file that would include them.
class PoseUkf {
 public:
  // `alpha` spreads the sigma points (UKF-M's default 1e-3).
  PoseUkf(const Pose3& mean, const Matrix6d& covariance, double alpha = 1e-3);

  const Pose3& mean() const { return mean_; }
  const Matrix6d& covariance() const { return covariance_; }

  // Propagation for a static pose X_k = X_{k-1} (+) w, w ~ N(0, Q). UKF-M propagates the sigma
  // points through f = identity and reads them back with (-); in R^3 x SO(3)
  // (X (+) xi) (-) X = xi exactly, so the sigma points come back unchanged and P <- P + Q.
  void propagate_static(const Matrix6d& process_noise);

  // A full pose measurement Y = X (+) v, v ~ N(0, R): written in the chart at the prior mean,
  // y = Y (-) X_prior and h(X) = X (-) X_prior.
  void update_pose(const Pose3& measured, const Matrix6d& r);

 private:
  // The UKF-M update with a measurement y = h(X) + v, v ~ N(0, R) in R^M (defined in ukf.cpp).
  template <int M, class Measurement>
  void update(const Measurement& h, const Eigen::Matrix<double, M, 1>& y,
              const Eigen::Matrix<double, M, M>& r);

  Pose3 mean_;
  Matrix6d covariance_;
  double sqrt_d_lambda_ = 0.0, w_j_ = 0.0, w_m0_ = 0.0, w_c0_ = 0.0;
};

}  // namespace afford::hypothesis_fusion
