#include "afford/robot/kinematic_chain.hpp"

#include <algorithm>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

#include <Eigen/LU>
#include <cmath>

#include "afford/common/error.hpp"
#include "internals.hpp"

namespace afford::robot {

struct KinematicChain::Solvers {
  KDL::Chain chain;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> jacobian;
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> ik;
  KDL::JntArray q, q_out;
  KDL::Jacobian J;
  InverseKinematicsParams ik_params;
};

namespace {
Eigen::Isometry3d to_eigen(const KDL::Frame& frame) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = frame.M(r, c);
    X.translation()(r) = frame.p(r);
  }
  return X;
}

KDL::Frame to_kdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z()));
}

std::unique_ptr<KDL::ChainIkSolverPos_LMA> make_ik(const KDL::Chain& chain, const InverseKinematicsParams& p) {
  // Weights: metres and radians counted alike, so the tolerances below are KDL's eps on |e|^2.
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1.0, 1.0, 1.0, 1.0, 1.0, 1.0;
  const double eps = std::pow(std::min(p.position_tolerance, p.orientation_tolerance), 2);
  return std::make_unique<KDL::ChainIkSolverPos_LMA>(chain, weights, eps, p.max_iterations, 1e-12);
}
}  // namespace

KinematicChain::KinematicChain(std::shared_ptr<const RobotModel> model, const std::string& base_link,
                               const std::string& tip_link)
    : model_(std::move(model)), base_(base_link), tip_(tip_link), solvers_(std::make_unique<Solvers>()) {
  AFFORD_DEMAND(model_ != nullptr);
  model_->link_index(base_link, "the base of a kinematic chain");
  model_->link_index(tip_link, "the tip of a kinematic chain");
  require_input(model_->internals().tree.getChain(base_link, tip_link, solvers_->chain),
                "robot '" + model_->name() + "': no chain from '" + base_link + "' to '" + tip_link + "'");
  // getChain also walks up the tree; we only want tip below base, so check the ancestry.
  int link = model_->link_index(tip_link);
  const int base = model_->link_index(base_link);
  while (link >= 0 && link != base) {
    const Link& l = model_->links()[link];
    if (l.joint >= 0) joint_indices_.insert(joint_indices_.begin(), l.joint);
    link = l.parent;
  }
  require_input(link == base, "robot '" + model_->name() + "': link '" + tip_link + "' is not below '" +
                                  base_link + "'");
  AFFORD_DEMAND(joint_indices_.size() == solvers_->chain.getNrOfJoints());
  solvers_->fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(solvers_->chain);
  solvers_->jacobian = std::make_unique<KDL::ChainJntToJacSolver>(solvers_->chain);
  solvers_->ik = make_ik(solvers_->chain, solvers_->ik_params);
  solvers_->q.resize(joint_indices_.size());
  solvers_->q_out.resize(joint_indices_.size());
  solvers_->J.resize(joint_indices_.size());
}

KinematicChain::~KinematicChain() = default;
KinematicChain::KinematicChain(KinematicChain&&) noexcept = default;
KinematicChain& KinematicChain::operator=(KinematicChain&&) noexcept = default;

Eigen::Isometry3d KinematicChain::pose(const Eigen::VectorXd& q) {
  for (std::size_t i = 0; i < joint_indices_.size(); ++i) solvers_->q(i) = q[joint_indices_[i]];
  KDL::Frame frame;
  solvers_->fk->JntToCart(solvers_->q, frame);
  return to_eigen(frame);
}

Eigen::MatrixXd KinematicChain::jacobian(const Eigen::VectorXd& q) {
  for (std::size_t i = 0; i < joint_indices_.size(); ++i) solvers_->q(i) = q[joint_indices_[i]];
  solvers_->jacobian->JntToJac(solvers_->q, solvers_->J);
  return solvers_->J.data;  // KDL's rows: linear velocity, then angular, in the base frame
}

double KinematicChain::manipulability(const Eigen::VectorXd& q) {
  const Eigen::MatrixXd J = jacobian(q);
  const double det = (J * J.transpose()).determinant();
  return det > 0.0 ? std::sqrt(det) : 0.0;
}

bool KinematicChain::inverse_kinematics(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                                        const InverseKinematicsParams& params) {
  if (params.position_tolerance != solvers_->ik_params.position_tolerance ||
      params.orientation_tolerance != solvers_->ik_params.orientation_tolerance ||
      params.max_iterations != solvers_->ik_params.max_iterations) {
    solvers_->ik_params = params;
    solvers_->ik = make_ik(solvers_->chain, params);
  }
  for (std::size_t i = 0; i < joint_indices_.size(); ++i) solvers_->q(i) = q[joint_indices_[i]];
  const int status = solvers_->ik->CartToJnt(solvers_->q, to_kdl(X_base_tip), solvers_->q_out);
  for (std::size_t i = 0; i < joint_indices_.size(); ++i) q[joint_indices_[i]] = solvers_->q_out(i);
  const bool converged = solvers_->ik->lastTransDiff <= params.position_tolerance &&
                         solvers_->ik->lastRotDiff <= params.orientation_tolerance;
  (void)status;  // E_INCREMENT_JOINTS_TOO_SMALL can still end on the goal; check the residual.
  if (!converged) return false;
  for (int index : joint_indices_) {
    const Joint& joint = model_->joints()[index];
    // The solver does not know about limits; a revolute angle may come back a turn away.
    if (!joint.prismatic) {
      while (q[index] > joint.upper && q[index] - 2.0 * M_PI >= joint.lower) q[index] -= 2.0 * M_PI;
      while (q[index] < joint.lower && q[index] + 2.0 * M_PI <= joint.upper) q[index] += 2.0 * M_PI;
    }
    if (q[index] < joint.lower || q[index] > joint.upper) return false;
  }
  return true;
}

bool KinematicChain::inverse_kinematics_within_limits(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                                                      const InverseKinematicsParams& params, int refine_iterations) {
  if (inverse_kinematics(X_base_tip, q, params)) return true;
  if (!q.allFinite()) return false;
  const auto& joints = model_->joints();
  for (int j : joint_indices_) q[j] = std::clamp(q[j], joints[j].lower, joints[j].upper);
  // Damping 0.1 (lambda^2 = 0.01): steps stay bounded near singularities, at a few more
  // iterations where the arm is well conditioned.
  constexpr double damping = 0.01;
  Eigen::Matrix<double, 6, 1> error;
  for (int iteration = 0; iteration < refine_iterations; ++iteration) {
    const Eigen::Isometry3d X = pose(q);
    error.head<3>() = X_base_tip.translation() - X.translation();
    const Eigen::AngleAxisd turn(X_base_tip.linear() * X.linear().transpose());
    error.tail<3>() = turn.angle() * turn.axis();
    if (error.head<3>().norm() <= params.position_tolerance && error.tail<3>().norm() <= params.orientation_tolerance) {
      return true;
    }
    const Eigen::MatrixXd J = jacobian(q);
    const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose() + damping * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::VectorXd step = J.transpose() * JJt.ldlt().solve(error);
    for (std::size_t k = 0; k < joint_indices_.size(); ++k) {
      const int j = joint_indices_[k];
      q[j] = std::clamp(q[j] + step(k), joints[j].lower, joints[j].upper);
    }
  }
  return false;
}

}  // namespace afford::robot
