// A robot's joint positions by name, merged over sensor_msgs/JointState messages as a ROS 2
// robot publishes them (its arms and its hands may come in separate messages). A message is
// taken whole or not at all: at most 4096 names, as many positions, no name twice, every
// position finite and within its joint's limits (0.01 rad or m of encoder slack, then clamped).
// Names the robot model does not have (a gripper's fingers) are skipped. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "afford/robot/robot_model.hpp"

namespace afford::robot {

// Named joint positions over a configuration (the others as they are).
struct NamedPositions {
  std::vector<std::string> joints;
  std::vector<double> positions;
};
// The shipped humanoid's ready configuration: the arms lowered beside the body, clear of a table
// or a wall in front (its neutral configuration holds the forearms out at table height). Where
// plans start, and the simulated controller stands, until a joint state says otherwise.
NamedPositions ready_positions();
// `q` with `named`'s joints set. Throws InvalidInput naming `what`, for a joint the model does
// not have or as many positions as names.
Eigen::VectorXd with_positions(const RobotModel& model, Eigen::VectorXd q, const NamedPositions& named,
                               const std::string& what);

class JointPositions {
 public:
  using Clock = std::chrono::steady_clock;
  explicit JointPositions(const RobotModel& model);

  // Merges one message received at `now`; returns "" or why it was refused (nothing is taken).
  std::string update(const std::vector<std::string>& names, const std::vector<double>& positions,
                     Clock::time_point now);

  bool any() const { return any_; }
  bool known(std::size_t joint) const { return arrived_[joint].has_value(); }
  // The model's joint positions: the latest of each joint, `fallback`'s where none arrived.
  Eigen::VectorXd merged(const Eigen::VectorXd& fallback) const;
  // The configuration to act from: `fallback` while no message arrived, else every joint's
  // latest position. Throws InvalidInput naming the joints `topic` has given no position for,
  // or those older than `max_age` seconds and their age.
  Eigen::VectorXd configuration(const Eigen::VectorXd& fallback, Clock::time_point now, double max_age,
                                const std::string& topic) const;

 private:
  const RobotModel& model_;
  std::vector<double> position_;
  std::vector<std::optional<Clock::time_point>> arrived_;
  bool any_ = false;
};

}  // namespace afford::robot
