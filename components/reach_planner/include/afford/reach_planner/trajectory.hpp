// Time parameterization of a joint-space path under joint velocity and acceleration limits.
//
// Between waypoints the motion is a cubic Hermite segment. Interior waypoint velocities follow
// Fritsch and Carlson's monotone rule per joint: zero where the joint turns back, else the smaller
// of the two neighbouring segments' mean velocities (same sign); the ends are at rest. A cubic
// Hermite segment with mean velocity m and end velocities in [0, m] (same sign) peaks at most at
// 1.5 m (both ends at rest). Its acceleration is linear in time, so largest at an end: there
// a(0) = (6 dq - (4 v0 + 2 v1) T) / T^2 and a(1) = (-6 dq + (2 v0 + 4 v1) T) / T^2, which for end
// velocities in [0, m] stay within 6 |dq| / T^2 (both ends at rest again). So each segment lasts
// T = max_i max(1.5 |dq_i| / (s v_max_i), sqrt(6 |dq_i| / (s a_max_i))): no joint exceeds
// s v_max_i or s a_max_i anywhere on it, whatever its neighbours do (also when every waypoint
// velocity is set to zero afterwards).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace afford::reach_planner {

struct TimedPath {
  std::vector<Eigen::VectorXd> positions, velocities;
  std::vector<double> times;  // from the start [s], increasing
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

// `scale` s in (0, 1] of `max_velocity` and `max_acceleration` (per joint, > 0). Throws
// InvalidInput for an empty path, mismatched sizes or non-positive limits. Repeated waypoints
// are dropped.
TimedPath time_parameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double scale);

// Position and velocity (and acceleration) at time t (clamped to [0, duration]).
void evaluate(const TimedPath& path, double t, Eigen::VectorXd& position, Eigen::VectorXd& velocity);
void evaluate(const TimedPath& path, double t, Eigen::VectorXd& position, Eigen::VectorXd& velocity,
              Eigen::VectorXd& acceleration);

// The acceleration at each waypoint as a trajectory message carries it: that of the segment
// leaving it (the last waypoint: of the segment arriving), since cubic Hermite segments meet
// with equal velocities but not accelerations.
std::vector<Eigen::VectorXd> waypoint_accelerations(const TimedPath& path);

}  // namespace afford::reach_planner
