#include "afford/reach_planner/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "afford/common/error.hpp"

namespace afford::reach_planner {

TimedPath time_parameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double scale) {
  require_input(!path.empty(), "time parameterization: empty path");
  require_input(scale > 0.0 && scale <= 1.0,
                "time parameterization: the limits' scale must be in (0, 1], got " + std::to_string(scale));
  require_input((max_velocity.array() > 0.0).all() && max_velocity.allFinite(),
                "time parameterization: every joint needs a positive velocity limit");
  require_input(max_acceleration.size() == max_velocity.size() && (max_acceleration.array() > 0.0).all() &&
                    max_acceleration.allFinite(),
                "time parameterization: every joint needs a positive acceleration limit");
  TimedPath out;
  for (const auto& q : path) {
    require_input(q.size() == max_velocity.size() && q.allFinite(),
                  "time parameterization: waypoint of " + std::to_string(q.size()) + " joints (expected " +
                      std::to_string(max_velocity.size()) + ") or not finite");
    if (!out.positions.empty() && (q - out.positions.back()).cwiseAbs().maxCoeff() < 1e-12) continue;
    out.positions.push_back(q);
  }
  const std::size_t n = out.positions.size();
  const Eigen::ArrayXd limit = scale * max_velocity.array();
  const Eigen::ArrayXd acceleration_limit = scale * max_acceleration.array();
  out.times.assign(n, 0.0);
  std::vector<Eigen::ArrayXd> mean(n > 1 ? n - 1 : 0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Eigen::ArrayXd dq = out.positions[k + 1] - out.positions[k];
    const double T = std::max(1.5 * (dq.abs() / limit).maxCoeff(),
                              std::sqrt(6.0 * (dq.abs() / acceleration_limit).maxCoeff()));
    out.times[k + 1] = out.times[k] + T;
    mean[k] = dq / T;
  }
  out.velocities.assign(n, Eigen::VectorXd::Zero(max_velocity.size()));
  for (std::size_t k = 1; k + 1 < n; ++k) {
    for (Eigen::Index i = 0; i < max_velocity.size(); ++i) {
      const double a = mean[k - 1](i), b = mean[k](i);
      out.velocities[k](i) = a * b > 0.0 ? (a > 0.0 ? std::min(a, b) : std::max(a, b)) : 0.0;
    }
  }
  return out;
}

namespace {
// Segment k at s in [0, 1] of it: the cubic Hermite basis and its derivatives.
void hermite(const TimedPath& path, std::size_t k, double s, Eigen::VectorXd* position,
             Eigen::VectorXd* velocity, Eigen::VectorXd* acceleration) {
  const double T = path.times[k + 1] - path.times[k];
  const Eigen::VectorXd &p0 = path.positions[k], &p1 = path.positions[k + 1];
  const Eigen::VectorXd m0 = path.velocities[k] * T, m1 = path.velocities[k + 1] * T;
  const double s2 = s * s, s3 = s2 * s;
  if (position)
    *position =
        (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
  if (velocity)
    *velocity =
        ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1) /
        T;
  if (acceleration)
    *acceleration = ((12 * s - 6) * p0 + (6 * s - 4) * m0 + (6 - 12 * s) * p1 + (6 * s - 2) * m1) / (T * T);
}

// The segment holding t (clamped), and where in it; k + 1 == size at the end.
std::size_t segment_at(const TimedPath& path, double& t) {
  require_input(!path.times.empty(), "evaluate: empty trajectory");
  t = std::clamp(t, 0.0, path.duration());
  const auto it = std::upper_bound(path.times.begin(), path.times.end(), t);
  return it == path.times.begin() ? 0 : static_cast<std::size_t>(it - path.times.begin()) - 1;
}
}  // namespace

void evaluate(const TimedPath& path, double t, Eigen::VectorXd& position, Eigen::VectorXd& velocity) {
  const std::size_t k = segment_at(path, t);
  if (k + 1 >= path.times.size()) {
    position = path.positions.back();
    velocity = path.velocities.back();
    return;
  }
  hermite(path, k, (t - path.times[k]) / (path.times[k + 1] - path.times[k]), &position, &velocity, nullptr);
}

void evaluate(const TimedPath& path, double t, Eigen::VectorXd& position, Eigen::VectorXd& velocity,
              Eigen::VectorXd& acceleration) {
  const std::size_t k = segment_at(path, t);
  if (k + 1 >= path.times.size()) {
    position = path.positions.back();
    velocity = path.velocities.back();
    if (path.times.size() < 2) {
      acceleration = Eigen::VectorXd::Zero(position.size());
    } else {
      hermite(path, path.times.size() - 2, 1.0, nullptr, nullptr, &acceleration);
    }
    return;
  }
  hermite(path, k, (t - path.times[k]) / (path.times[k + 1] - path.times[k]), &position, &velocity,
          &acceleration);
}

std::vector<Eigen::VectorXd> waypoint_accelerations(const TimedPath& path) {
  std::vector<Eigen::VectorXd> out(path.positions.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (out.size() < 2) {
      out[k] = Eigen::VectorXd::Zero(path.positions[k].size());
    } else if (k + 1 < out.size()) {
      hermite(path, k, 0.0, nullptr, nullptr, &out[k]);
    } else {
      hermite(path, k - 1, 1.0, nullptr, nullptr, &out[k]);
    }
  }
  return out;
}

}  // namespace afford::reach_planner
