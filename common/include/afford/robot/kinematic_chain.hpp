// One serial chain of a RobotModel (base link -> tip link): pose, Jacobian, Yoshikawa
// manipulability and numerical inverse kinematics — KDL's Levenberg-Marquardt solver, and our
// own bounded Levenberg-Marquardt solver that keeps the joint limits as bounds, raced against
// KDL restarts by solve_inverse_kinematics. Solvers keep scratch, so a KinematicChain belongs to one thread;
// the model it reads is shared and immutable. Joint vectors are the model's full q: the chain
// reads and writes only its own joints.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "afford/robot/robot_model.hpp"

namespace afford::robot {

struct InverseKinematicsParams {
  double position_tolerance = 1e-4;     // m
  double orientation_tolerance = 1e-3;  // rad
  int max_iterations = 200;
};

// The search solve_inverse_kinematics makes: attempts from the given q, then from
// configurations drawn uniformly inside the joint limits, until one ends within the tolerances
// and the limits or the time is up.
struct InverseKinematicsSearch {
  double timeout = 0.005;  // s over all attempts (an attempt started is finished)
  int max_attempts = 0;    // 0: as many as the timeout allows
  // Which solvers take turns: both, or one alone (for comparisons). With both, one thread
  // shares its time between them as two threads racing would share two cores: the next attempt
  // is KDL's while KDL has had less than kdl_share of the time spent (the bounded solver starts).
  bool bounded = true;
  bool kdl = true;
  double kdl_share = 0.25;
};

struct InverseKinematicsOutcome {
  bool success = false;
  int attempts = 0;
  bool by_kdl = false;   // the solution came from a KDL attempt
  double seconds = 0.0;  // wall time of the search
};

class KinematicChain {
 public:
  // Throws InvalidInput when either link is missing or tip is not below base.
  KinematicChain(std::shared_ptr<const RobotModel> model, const std::string& base_link,
                 const std::string& tip_link);
  ~KinematicChain();
  KinematicChain(KinematicChain&&) noexcept;
  KinematicChain& operator=(KinematicChain&&) noexcept;

  const std::string& base_link() const { return base_; }
  const std::string& tip_link() const { return tip_; }
  // Model joint index of every movable chain joint, base to tip.
  const std::vector<int>& joint_indices() const { return joint_indices_; }

  // X_base_tip at q.
  Eigen::Isometry3d pose(const Eigen::VectorXd& q);
  // Geometric Jacobian in the base frame, rows [linear; angular], one column per chain joint.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& q);
  // Yoshikawa's manipulability index sqrt(det(J J^T)) (0 at a singularity).
  double manipulability(const Eigen::VectorXd& q);
  // Moves q's chain joints, starting from their current values, so that the tip reaches
  // X_base_tip. True when it converged within the tolerances and the result is inside the joint
  // limits; q is changed either way.
  bool inverse_kinematics(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                          const InverseKinematicsParams& params = {});
  // Bounded Levenberg-Marquardt from q clamped into the limits: min 1/2 |e(q)|^2 with
  // lower <= q <= upper, e the position error and the rotation vector of the remaining turn
  // (metres and radians alike). A joint at a bound whose descent direction points out of the
  // box is held for that step (projected LM, active set); the step is clamped into the box. At
  // most params.max_iterations steps. True when it ends within the tolerances (and, by
  // construction, the limits); q is changed either way.
  bool bounded_inverse_kinematics(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                                  const InverseKinematicsParams& params = {});
  // The first solution within the tolerances and the limits from a search with restarts
  // (InverseKinematicsSearch): the bounded solver and KDL's take turns, each from its own start.
  // On success q holds the solution; otherwise q is unchanged.
  InverseKinematicsOutcome solve_inverse_kinematics(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                                                    std::mt19937_64& rng,
                                                    const InverseKinematicsParams& params = {},
                                                    const InverseKinematicsSearch& search = {});

 private:
  struct Solvers;
  std::shared_ptr<const RobotModel> model_;
  std::string base_, tip_;
  std::vector<int> joint_indices_;
  std::unique_ptr<Solvers> solvers_;
};

}  // namespace afford::robot
