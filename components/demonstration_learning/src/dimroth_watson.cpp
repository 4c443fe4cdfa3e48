#include "afford/demonstration_learning/dimroth_watson.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "afford/common/error.hpp"

namespace afford::demonstration_learning {
namespace {

// Below this the power series (at most ~150 terms), above it the asymptotic expansion, whose
// smallest term, near n = kappa, is about e^-kappa: 1e-13 relative at 30.
constexpr double kSeriesLimit = 30.0;

double log_add(double a, double b) {
  if (a == -std::numeric_limits<double>::infinity()) return b;
  if (b == -std::numeric_limits<double>::infinity()) return a;
  const double hi = std::max(a, b);
  return hi + std::log1p(std::exp(std::min(a, b) - hi));
}

// log M(a, b, x), Kummer's function, for a > 0, b > 0, x >= 0.
double log_kummer(double a, double b, double x) {
  AFFORD_DEMAND(x >= 0.0 && a > 0.0 && b > 0.0);
  if (x == 0.0) return 0.0;
  if (x <= kSeriesLimit) {
    // t_n = t_(n-1) (a + n - 1) / (b + n - 1) x / n, summed in log space until the terms, past
    // their peak near n = x, no longer change the sum.
    double log_term = 0.0, log_sum = 0.0;
    const double log_x = std::log(x);
    for (int n = 1; n < 100000; ++n) {
      log_term += std::log((a + n - 1) / (b + n - 1)) + log_x - std::log(static_cast<double>(n));
      log_sum = log_add(log_sum, log_term);
      if (n > x && log_term < log_sum - 40.0) break;
    }
    return log_sum;
  }
  // M(a, b, x) ~ Gamma(b)/Gamma(a) e^x x^(a-b) sum_n (b-a)_n (1-a)_n / (n! x^n) (Abramowitz &
  // Stegun 13.5.1), summed while the terms shrink.
  double term = 1.0, sum = 1.0;
  for (int n = 1; n < 60; ++n) {
    const double next = term * (b - a + n - 1) * (1 - a + n - 1) / (n * x);
    if (std::abs(next) > std::abs(term)) break;
    term = next;
    sum += term;
    if (std::abs(term) < 1e-17 * std::abs(sum)) break;
  }
  return std::lgamma(b) - std::lgamma(a) + x + (a - b) * std::log(x) + std::log(sum);
}

}  // namespace

double log_kummer_half(double b, double kappa) { return log_kummer(0.5, b, kappa); }

double watson_mean_square(double b, double kappa) {
  // d/dx M(a, b, x) = (a / b) M(a + 1, b + 1, x).
  return 0.5 / b * std::exp(log_kummer(1.5, b + 1.0, kappa) - log_kummer(0.5, b, kappa));
}

double watson_concentration(double b, double r2) {
  if (!(r2 > 0.5 / b)) return 0.0;
  if (r2 >= 1.0) return std::numeric_limits<double>::infinity();
  // A is increasing from 1/(2b) at 0 towards 1; bisect on log kappa.
  double lo = -12.0, hi = std::log(1e7);
  if (watson_mean_square(b, std::exp(hi)) < r2) return std::exp(hi);
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (watson_mean_square(b, std::exp(mid)) < r2 ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

double DimrothWatson::log_density(const Eigen::Quaterniond& q) const {
  const double c = q.coeffs().dot(mode.coeffs());
  return kappa * c * c - log_kummer_half(2.0, kappa);
}

int OrientationMixture::feature(const Eigen::Quaterniond& q) const {
  int best = 0;
  double best_value = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < components.size(); ++k) {
    const double v = components[k].log_density(q);
    if (v > best_value) best_value = v, best = static_cast<int>(k);
  }
  return best;
}

double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double c = std::min(1.0, std::abs(a.normalized().coeffs().dot(b.normalized().coeffs())));
  return 2.0 * std::acos(c);
}

namespace {

// Seeding: spread the modes by the antipodal distance 1 - (q . c)^2, as k-means++ does.
std::vector<Eigen::Vector4d> seed_modes(const std::vector<Eigen::Vector4d>& q, int K, std::mt19937_64& rng) {
  const std::size_t N = q.size();
  std::vector<Eigen::Vector4d> modes;
  modes.push_back(q[std::uniform_int_distribution<std::size_t>(0, N - 1)(rng)]);
  std::vector<double> distance(N);
  while (static_cast<int>(modes.size()) < K) {
    double total = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      double d = 1.0;
      for (const auto& m : modes) d = std::min(d, 1.0 - std::pow(q[i].dot(m), 2));
      distance[i] = d;
      total += d;
    }
    std::size_t pick = 0;
    if (total > 0) {
      double u = std::uniform_real_distribution<double>(0.0, total)(rng);
      while (pick + 1 < N && (u -= distance[pick]) > 0) ++pick;
    } else {
      pick = std::uniform_int_distribution<std::size_t>(0, N - 1)(rng);
    }
    modes.push_back(q[pick]);
  }
  return modes;
}

// E-step: the responsibilities r (N x K), in log space; returns the log-likelihood.
double expectation(const std::vector<Eigen::Vector4d>& q, const OrientationMixture& m,
                   std::vector<double>& r) {
  const std::size_t N = q.size();
  const std::size_t K = m.components.size();
  double total = 0.0;
  std::vector<double> log_norm(K);
  for (std::size_t k = 0; k < K; ++k) log_norm[k] = log_kummer_half(2.0, m.components[k].kappa);
  for (std::size_t i = 0; i < N; ++i) {
    double log_sum = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < K; ++k) {
      const double c = q[i].dot(m.components[k].mode.coeffs());
      r[i * K + k] = std::log(std::max(m.weights[k], 1e-300)) + m.components[k].kappa * c * c - log_norm[k];
      log_sum = log_add(log_sum, r[i * K + k]);
    }
    for (std::size_t k = 0; k < K; ++k) r[i * K + k] = std::exp(r[i * K + k] - log_sum);
    total += log_sum;
  }
  return total;
}

// M-step: weights; mode = principal eigenvector of the weighted scatter (sign-free, so q and -q
// count alike); kappa from its eigenvalue, E[(q . mode)^2].
void maximization(const std::vector<Eigen::Vector4d>& q, const std::vector<double>& r, double max_kappa,
                  OrientationMixture& m) {
  const std::size_t N = q.size();
  const std::size_t K = m.components.size();
  for (std::size_t k = 0; k < K; ++k) {
    Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
    double w = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      S += r[i * K + k] * q[i] * q[i].transpose();
      w += r[i * K + k];
    }
    m.weights[k] = w / N;
    if (w < 1e-9) continue;  // an empty component keeps its parameters
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(S / w);
    m.components[k].mode = Eigen::Quaterniond(Eigen::Vector4d(eig.eigenvectors().col(3)));
    m.components[k].kappa = std::min(max_kappa, watson_concentration(2.0, eig.eigenvalues()[3]));
  }
}

}  // namespace

OrientationMixture fit_orientation_mixture(const std::vector<Eigen::Quaterniond>& input,
                                           const MixtureParams& p) {
  require_input(p.components >= 1, "orientation mixture: components must be at least 1");
  require_input(input.size() >= static_cast<std::size_t>(p.components),
                "orientation mixture: " + std::to_string(input.size()) + " orientations for " +
                    std::to_string(p.components) + " components");
  std::vector<Eigen::Vector4d> q;
  for (std::size_t i = 0; i < input.size(); ++i) {
    const double n = input[i].coeffs().norm();
    require_input(std::isfinite(n) && n > 1e-9,
                  "orientation mixture: quaternion " + std::to_string(i) + " is zero or not finite");
    q.push_back(input[i].coeffs() / n);
  }
  const std::size_t N = q.size();
  const int K = p.components;
  std::mt19937_64 rng(p.seed);
  const std::vector<Eigen::Vector4d> modes = seed_modes(q, K, rng);
  OrientationMixture out;
  out.components.resize(K);
  out.weights.assign(K, 1.0 / K);
  for (int k = 0; k < K; ++k) {
    out.components[k].mode = Eigen::Quaterniond(modes[k]);  // coeffs order x y z w
    out.components[k].kappa = 10.0;
  }
  std::vector<double> r(N * K);
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < p.max_iterations; ++it) {
    const double total = expectation(q, out, r);
    out.log_likelihood = total;
    out.iterations = it + 1;
    if (total / N - previous / N < p.tolerance && it > 0) break;
    previous = total;
    maximization(q, r, p.max_kappa, out);
  }
  // A canonical sign (w >= 0) for readable files; the density does not depend on it.
  for (auto& c : out.components)
    if (c.mode.w() < 0) c.mode.coeffs() = -c.mode.coeffs();
  return out;
}

}  // namespace afford::demonstration_learning
