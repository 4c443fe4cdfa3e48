#include "afford/sim_controller/trajectory_follower.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "afford/common/error.hpp"

namespace afford::sim_controller {

namespace {

constexpr double kLimitSlack = 0.01;  // rad or m: the encoder slack robot::JointPositions allows

std::string joint_list(const std::vector<std::string>& joints) {
  std::string out;
  for (std::size_t k = 0; k < joints.size() && k < 8; ++k) out += (k ? ", " : "") + printable(joints[k], 64);
  if (joints.size() > 8) out += ", ... (" + std::to_string(joints.size()) + " in all)";
  return out;
}

bool finite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

std::string check_goal(const JointTrajectoryGoal& goal, const ControllerState& state,
                       double start_tolerance) {
  if (goal.joints.empty()) return "the trajectory names no joints";
  if (goal.positions.empty()) return "the trajectory has no points";
  std::set<std::string> seen;
  std::vector<std::string> foreign;
  std::vector<int> index;
  for (const auto& j : goal.joints) {
    if (!seen.insert(j).second) return "joint '" + printable(j, 64) + "' is named twice";
    const auto it = std::find(state.joints.begin(), state.joints.end(), j);
    if (it == state.joints.end()) foreign.push_back(j);
    index.push_back(static_cast<int>(it - state.joints.begin()));
  }
  if (!foreign.empty()) return "joints this controller does not own: " + joint_list(foreign);
  const std::size_t n = goal.joints.size();
  if (goal.times.size() != goal.positions.size()) return "the trajectory's points and times differ in number";
  if (!goal.velocities.empty() && goal.velocities.size() != goal.positions.size()) {
    return "velocities are given for some points but not all";
  }
  for (std::size_t p = 0; p < goal.positions.size(); ++p) {
    const std::string at = "point " + std::to_string(p) + ": ";
    if (static_cast<std::size_t>(goal.positions[p].size()) != n) {
      return at + std::to_string(goal.positions[p].size()) + " positions for " + std::to_string(n) +
             " joints";
    }
    if (!goal.velocities.empty() && static_cast<std::size_t>(goal.velocities[p].size()) != n) {
      return at + std::to_string(goal.velocities[p].size()) + " velocities for " + std::to_string(n) +
             " joints";
    }
    if (!finite(goal.positions[p]) || (!goal.velocities.empty() && !finite(goal.velocities[p])) ||
        !std::isfinite(goal.times[p]) || goal.times[p] < 0.0) {
      return at + "a value or time_from_start is not finite (or the time is negative)";
    }
    if (p > 0 && !(goal.times[p] > goal.times[p - 1])) {
      return at + "time_from_start " + std::to_string(goal.times[p]) +
             " s does not come after the previous point's " + std::to_string(goal.times[p - 1]) + " s";
    }
    for (std::size_t k = 0; k < n; ++k) {
      const auto j = static_cast<Eigen::Index>(index[k]);
      const double v = goal.positions[p](static_cast<Eigen::Index>(k));
      if (v < state.lower(j) - kLimitSlack || v > state.upper(j) + kLimitSlack) {
        return at + "joint '" + goal.joints[k] + "' at " + std::to_string(v) + " is outside its limits [" +
               std::to_string(state.lower(j)) + ", " + std::to_string(state.upper(j)) + "]";
      }
    }
  }
  // The first point is where the trajectory starts: the robot must be there already.
  double worst = 0.0;
  std::string worst_joint;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = std::abs(goal.positions[0](static_cast<Eigen::Index>(k)) - state.positions(index[k]));
    if (d > worst) worst = d, worst_joint = goal.joints[k];
  }
  if (worst > start_tolerance) {
    return "the first point is " + std::to_string(worst) + " from the current state at joint '" +
           worst_joint + "' (start_tolerance " + std::to_string(start_tolerance) + ")";
  }
  return "";
}

void sample(const JointTrajectoryGoal& goal, const Eigen::VectorXd& start, double t, Eigen::VectorXd& q,
            Eigen::VectorXd& qd) {
  const std::size_t n = goal.joints.size();
  q.resize(static_cast<Eigen::Index>(n));
  qd.setZero(static_cast<Eigen::Index>(n));
  if (t >= goal.duration()) {
    q = goal.positions.back();
    if (!goal.velocities.empty()) qd = goal.velocities.back();
    return;
  }
  // Before the first point (a first point with time_from_start > 0): from the start state.
  if (t < goal.times.front()) {
    const double s = goal.times.front() > 0.0 ? std::max(0.0, t) / goal.times.front() : 1.0;
    q = start + s * (goal.positions.front() - start);
    qd = (goal.positions.front() - start) / goal.times.front();
    return;
  }
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(goal.times.begin(), goal.times.end(), t) -
                                                 goal.times.begin()) -
                        1;
  const double h = goal.times[i + 1] - goal.times[i];
  const double s = (t - goal.times[i]) / h;
  const Eigen::VectorXd& p0 = goal.positions[i];
  const Eigen::VectorXd& p1 = goal.positions[i + 1];
  if (goal.velocities.empty()) {
    q = p0 + s * (p1 - p0);
    qd = (p1 - p0) / h;
    return;
  }
  const Eigen::VectorXd& v0 = goal.velocities[i];
  const Eigen::VectorXd& v1 = goal.velocities[i + 1];
  // Cubic Hermite basis on s in [0, 1], the tangents scaled by the segment's length h.
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  q = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  qd = (d00 * p0 + d01 * p1) / h + d10 * v0 + d11 * v1;
}

ControllerState controller_state(const robot::RobotModel& model, const std::vector<std::string>& joints,
                                 const Eigen::VectorXd& q) {
  ControllerState s;
  if (joints.empty()) {
    for (const auto& j : model.joints()) s.joints.push_back(j.name);
  } else {
    s.joints = joints;
  }
  const auto n = static_cast<Eigen::Index>(s.joints.size());
  s.positions.resize(n), s.lower.resize(n), s.upper.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const int j = model.joint_index(s.joints[static_cast<std::size_t>(k)]);
    s.positions(k) = q(j);
    s.lower(k) = model.joints()[static_cast<std::size_t>(j)].lower;
    s.upper(k) = model.joints()[static_cast<std::size_t>(j)].upper;
  }
  return s;
}

}  // namespace afford::sim_controller
