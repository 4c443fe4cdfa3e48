// The sigmoid decision functions of the hierarchy paper (eqs. 5-8), which the fusion paper's patch
// heuristics use too. Lengths are in metres here, so lambda_t = 1 per millimetre becomes 1000 per
// metre; angles in radians with lambda_r = 20.
#pragma once

#include <cmath>

namespace afford::decision {

inline constexpr double kLambdaT = 1000.0;      // [1/m] (paper: 1 per mm)
inline constexpr double kLambdaR = 20.0;        // [1/rad]
inline constexpr double kEpsilon = M_PI / 8.0;  // interval half-width of Delta^r (Table II)

// sigm_{lambda,beta}(x) = 1 / (1 + exp(-lambda (x - beta))) (eq. 5), computed without overflow.
// Saturated without exp where |lambda (x - beta)| > 40: 1 is then exact in double (1 - 4e-18
// rounds to 1) and 0 is off by less than 4.3e-18. At lambda_t = 1000/m that is 4 cm from beta,
// where most of an extraction's terms lie.
inline double sigm(double lambda, double beta, double x) {
  const double a = -lambda * (x - beta);
  if (a < -40.0) return 1.0;
  if (a > 40.0) return 0.0;
  if (a > 0.0) {
    const double e = std::exp(-a);
    return e / (1.0 + e);
  }
  return 1.0 / (1.0 + std::exp(a));
}

// Gamma^t_beta and Gamma^r_beta (eq. 6): "x exceeds beta".
inline double gamma_t(double beta, double x) { return sigm(kLambdaT, beta, x); }
inline double gamma_r(double beta, double x) { return sigm(kLambdaR, beta, x); }
// Their complements (eq. 7): "x stays below beta".
inline double not_gamma_t(double beta, double x) { return sigm(-kLambdaT, beta, x); }
inline double not_gamma_r(double beta, double x) { return sigm(-kLambdaR, beta, x); }
// Delta_{beta,epsilon} (eq. 8): "x within beta +- epsilon".
inline double delta_t(double beta, double epsilon, double x) {
  return gamma_t(beta - epsilon, x) * not_gamma_t(beta + epsilon, x);
}
inline double delta_r(double beta, double epsilon, double x) {
  return gamma_r(beta - epsilon, x) * not_gamma_r(beta + epsilon, x);
}

}  // namespace afford::decision
