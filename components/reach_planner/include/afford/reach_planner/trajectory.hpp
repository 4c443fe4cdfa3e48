// Time parameterization of a joint-space path under joint velocity limits.
//
// Between waypoints the motion is a cubic Hermite segment. Interior waypoint velocities follow
// Fritsch and Carlson's monotone rule per joint: zero where the joint turns back, else the smaller
// of the two neighbouring segments' mean velocities (same sign); the ends are at rest. A cubic
// Hermite segment with mean velocity m and end velocities in [0, m] (same sign) peaks at most at
// 1.5 m (both ends at rest), so each segment lasts T = 1.5 max_i |dq_i| / (s v_max_i): no joint
// exceeds s v_max_i anywhere on it.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace afford::reach_planner {

struct TimedPath {
  std::vector<Eigen::VectorXd> positions, velocities;
  std::vector<double> times;  // from the start [s], increasing
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

// `velocity_scale` s in (0, 1] of `max_velocity` (per joint, > 0). Throws InvalidInput for an empty
// path, mismatched sizes or non-positive limits. Repeated waypoints are dropped.
TimedPath time_parameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            double velocity_scale);

// Position and velocity at time t (clamped to [0, duration]).
void evaluate(const TimedPath& path, double t, Eigen::VectorXd& position, Eigen::VectorXd& velocity);

}  // namespace afford::reach_planner
