// One serial chain of a RobotModel (base link -> tip link) with Orocos KDL's solvers: pose,
// Jacobian, Yoshikawa manipulability and numerical inverse kinematics (KDL's
// Levenberg-Marquardt solver). Solvers keep scratch, so a KinematicChain belongs to one thread;
// the model it reads is shared and immutable. Joint vectors are the model's full q: the chain
// reads and writes only its own joints.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "afford/robot/robot_model.hpp"

namespace afford::robot {

struct InverseKinematicsParams {
  double position_tolerance = 1e-4;     // m
  double orientation_tolerance = 1e-3;  // rad
  int max_iterations = 200;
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
  // The same, then — when the solution leaves the joint limits — damped least squares from it
  // clamped into the limits, every step projected back into them (KDL's solver knows no limits:
  // for a 9-joint arm and a grasp at the edge of its wrist's range most of its solutions fall
  // outside). True when it ends within the tolerances and the limits.
  bool inverse_kinematics_within_limits(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                                        const InverseKinematicsParams& params = {}, int refine_iterations = 150);

 private:
  struct Solvers;
  std::shared_ptr<const RobotModel> model_;
  std::string base_, tip_;
  std::vector<int> joint_indices_;
  std::unique_ptr<Solvers> solvers_;
};

}  // namespace afford::robot
