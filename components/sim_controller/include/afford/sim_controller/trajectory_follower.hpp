// A joint trajectory as a controller follows it: checked against the joints the controller owns
// and the state it is in, then sampled in time, as ros2_control's joint_trajectory_controller
// does with a perfect plant (the state is the sample).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "afford/robot/robot_model.hpp"

namespace afford::sim_controller {

// One trajectory goal: points at times since its start.
struct JointTrajectoryGoal {
  std::vector<std::string> joints;
  std::vector<double> times;                // time_from_start of each point [s]
  std::vector<Eigen::VectorXd> positions;   // per point, one per joint
  std::vector<Eigen::VectorXd> velocities;  // per point (empty: none given)
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

// What the controller owns and where it is, for checking goals.
struct ControllerState {
  std::vector<std::string> joints;  // owned joints, in this order
  Eigen::VectorXd positions;        // their current positions
  Eigen::VectorXd lower, upper;     // their limits
};

// Why `goal` cannot be followed from `state`, or "": no joints, a name twice or not owned, a
// point whose sizes differ from the joints', a non-finite value, times that do not increase, a
// position outside the limits (by more than 0.01 rad or m), or a first point farther than
// `start_tolerance` from the current state (a jump the controller would have to make). Joints
// the goal does not name hold their positions.
std::string check_goal(const JointTrajectoryGoal& goal, const ControllerState& state, double start_tolerance);

// The goal's positions and velocities at time `t` since its start (clamped to its duration):
// cubic Hermite between points where both give velocities, else linear; before the first point's
// time, from `start` (the state when the goal began) to the first point.
void sample(const JointTrajectoryGoal& goal, const Eigen::VectorXd& start, double t, Eigen::VectorXd& q,
            Eigen::VectorXd& qd);

// The controller's state over every movable joint of `model` named in `joints` (all of them
// when empty), at `q` (a full configuration of the model). Throws InvalidInput naming a joint
// the model does not have.
ControllerState controller_state(const robot::RobotModel& model, const std::vector<std::string>& joints,
                                 const Eigen::VectorXd& q);

}  // namespace afford::sim_controller
