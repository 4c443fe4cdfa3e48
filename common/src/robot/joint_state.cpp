#include "afford/robot/joint_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "afford/common/error.hpp"

namespace afford::robot {

JointPositions::JointPositions(const RobotModel& model)
    : model_(model), position_(model.num_joints(), 0.0), arrived_(model.num_joints()) {}

std::string JointPositions::update(const std::vector<std::string>& names,
                                   const std::vector<double>& positions, Clock::time_point now) {
  if (names.size() > 4096) return std::to_string(names.size()) + " joints (at most 4096)";
  if (names.size() != positions.size()) {
    return std::to_string(names.size()) + " names but " + std::to_string(positions.size()) + " positions";
  }
  std::unordered_map<std::string, std::size_t> seen;
  std::vector<std::pair<std::size_t, double>> update;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    if (!seen.emplace(name, k).second) return "joint '" + printable(name, 64) + "' named twice";
    std::size_t j = 0;
    while (j < model_.num_joints() && model_.joints()[j].name != name) ++j;
    if (j == model_.num_joints()) continue;
    const double v = positions[k];
    const auto& joint = model_.joints()[j];
    if (!std::isfinite(v)) return "joint '" + name + "' position is not finite";
    if (v < joint.lower - 0.01 || v > joint.upper + 0.01) {
      return "joint '" + name + "' position " + std::to_string(v) + " is outside its limits [" +
             std::to_string(joint.lower) + ", " + std::to_string(joint.upper) + "]";
    }
    update.emplace_back(j, std::clamp(v, joint.lower, joint.upper));
  }
  for (const auto& [j, v] : update) {
    position_[j] = v;
    arrived_[j] = now;
  }
  any_ = true;
  return "";
}

Eigen::VectorXd JointPositions::merged(const Eigen::VectorXd& fallback) const {
  Eigen::VectorXd q = fallback;
  for (std::size_t j = 0; j < position_.size(); ++j) {
    if (arrived_[j]) q(static_cast<Eigen::Index>(j)) = position_[j];
  }
  return q;
}

Eigen::VectorXd JointPositions::configuration(const Eigen::VectorXd& fallback, Clock::time_point now,
                                              double max_age, const std::string& topic) const {
  if (!any_) return fallback;
  Eigen::VectorXd q = fallback;
  std::string missing, stale;
  double oldest = 0.0;
  for (std::size_t j = 0; j < model_.num_joints(); ++j) {
    if (!arrived_[j]) {
      missing += (missing.empty() ? "" : ", ") + model_.joints()[j].name;
      continue;
    }
    const double age = std::chrono::duration<double>(now - *arrived_[j]).count();
    if (age > max_age) {
      stale += (stale.empty() ? "" : ", ") + model_.joints()[j].name;
      oldest = std::max(oldest, age);
    }
    q(static_cast<Eigen::Index>(j)) = position_[j];
  }
  require_input(missing.empty(), topic + " has given no position for " + missing);
  char age[96];
  std::snprintf(age, sizeof(age), " are stale (up to %.2f s old, joint_state_max_age %g s)", oldest, max_age);
  require_input(stale.empty(), topic + ": the positions of " + stale + age);
  return q;
}

NamedPositions ready_positions() {
  return {
      {"l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "r_shoulder_pitch", "r_shoulder_roll", "r_elbow"},
      {0.0, 0.2, -0.3, 0.0, -0.2, -0.3}};
}

Eigen::VectorXd with_positions(const RobotModel& model, Eigen::VectorXd q, const NamedPositions& named,
                               const std::string& what) {
  require_input(named.joints.size() == named.positions.size(),
                what + ": " + std::to_string(named.joints.size()) + " joint names but " +
                    std::to_string(named.positions.size()) + " positions");
  for (std::size_t k = 0; k < named.joints.size(); ++k) {
    q(model.joint_index(named.joints[k])) = named.positions[k];
  }
  return q;
}

}  // namespace afford::robot
