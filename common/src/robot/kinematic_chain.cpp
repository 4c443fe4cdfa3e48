#include "afford/robot/kinematic_chain.hpp"

#include <algorithm>
#include <chrono>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

#include <Eigen/Cholesky>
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

  // The chain for our own kinematics: the links below the base down to the tip, and for each
  // the position of its joint among the chain's joints (-1: fixed).
  std::vector<int> path;
  std::vector<int> path_joint;
  Eigen::VectorXd lower, upper;  // the chain joints' limits
  std::vector<bool> prismatic;
  // Scratch of the bounded solver, sized once: chain joint values (current, trial), their joint
  // origins and axes in the base frame, the Jacobian, normal equations and step.
  Eigen::VectorXd qc, qt, g, delta;
  Eigen::Matrix3Xd origins, axes, origins_t, axes_t;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jb;
  Eigen::MatrixXd A, H;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  Eigen::VectorXd trial;  // the full q of one search attempt

  // X_base_tip at chain values qc, with every chain joint's origin and axis (base frame).
  Eigen::Isometry3d forward(const RobotModel& model, const Eigen::VectorXd& values, Eigen::Matrix3Xd& o,
                            Eigen::Matrix3Xd& a) const {
    const auto& in = model.internals();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (std::size_t i = 0; i < path.size(); ++i) {
      const int l = path[i];
      X = X * in.X_PJ[l];
      const int k = path_joint[i];
      if (k < 0) continue;
      o.col(k) = X.translation();
      a.col(k) = X.linear() * in.axis[l];
      if (prismatic[k]) {
        X.translate(values[k] * in.axis[l]);
      } else {
        X.rotate(Eigen::AngleAxisd(values[k], in.axis[l]));
      }
    }
    return X;
  }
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
  return KDL::Frame(
      KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
      KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z()));
}

std::unique_ptr<KDL::ChainIkSolverPos_LMA> make_ik(const KDL::Chain& chain,
                                                   const InverseKinematicsParams& p) {
  // Weights: metres and radians counted alike, so the tolerances below are KDL's eps on |e|^2.
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1.0, 1.0, 1.0, 1.0, 1.0, 1.0;
  const double eps = std::pow(std::min(p.position_tolerance, p.orientation_tolerance), 2);
  return std::make_unique<KDL::ChainIkSolverPos_LMA>(chain, weights, eps, p.max_iterations, 1e-12);
}

// [position error; rotation vector of the turn left], both in the base frame.
void pose_error(const Eigen::Isometry3d& target, const Eigen::Isometry3d& X, Eigen::Matrix<double, 6, 1>& e) {
  e.head<3>() = target.translation() - X.translation();
  const Eigen::AngleAxisd turn(Eigen::Matrix3d(target.linear() * X.linear().transpose()));
  e.tail<3>() = turn.angle() * turn.axis();
}

bool within(const Eigen::Matrix<double, 6, 1>& e, const InverseKinematicsParams& p) {
  return e.head<3>().norm() <= p.position_tolerance && e.tail<3>().norm() <= p.orientation_tolerance;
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
  require_input(link == base,
                "robot '" + model_->name() + "': link '" + tip_link + "' is not below '" + base_link + "'");
  AFFORD_DEMAND(joint_indices_.size() == solvers_->chain.getNrOfJoints());
  solvers_->fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(solvers_->chain);
  solvers_->jacobian = std::make_unique<KDL::ChainJntToJacSolver>(solvers_->chain);
  solvers_->ik = make_ik(solvers_->chain, solvers_->ik_params);
  solvers_->q.resize(joint_indices_.size());
  solvers_->q_out.resize(joint_indices_.size());
  solvers_->J.resize(joint_indices_.size());

  Solvers& sv = *solvers_;
  const std::size_t n = joint_indices_.size();
  for (int l = model_->link_index(tip_link); l != base; l = model_->links()[l].parent)
    sv.path.insert(sv.path.begin(), l);
  for (int l : sv.path) {
    const int j = model_->links()[l].joint;
    sv.path_joint.push_back(
        j < 0 ? -1
              : static_cast<int>(std::find(joint_indices_.begin(), joint_indices_.end(), j) -
                                 joint_indices_.begin()));
  }
  sv.lower.resize(n);
  sv.upper.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Joint& joint = model_->joints()[joint_indices_[k]];
    sv.lower[k] = joint.lower;
    sv.upper[k] = joint.upper;
    sv.prismatic.push_back(joint.prismatic);
  }
  sv.qc.resize(n);
  sv.qt.resize(n);
  sv.g.resize(n);
  sv.delta.resize(n);
  sv.origins.resize(3, n);
  sv.axes.resize(3, n);
  sv.origins_t.resize(3, n);
  sv.axes_t.resize(3, n);
  sv.Jb.resize(6, n);
  sv.A.resize(n, n);
  sv.H.resize(n, n);
  sv.ldlt = Eigen::LDLT<Eigen::MatrixXd>(static_cast<Eigen::Index>(n));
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

bool KinematicChain::bounded_inverse_kinematics(const Eigen::Isometry3d& X_base_tip, Eigen::VectorXd& q,
                                                const InverseKinematicsParams& params) {
  Solvers& s = *solvers_;
  const Eigen::Index n = static_cast<Eigen::Index>(joint_indices_.size());
  for (Eigen::Index k = 0; k < n; ++k) s.qc[k] = std::clamp(q[joint_indices_[k]], s.lower[k], s.upper[k]);
  if (!s.qc.allFinite()) return false;
  Eigen::Matrix<double, 6, 1> e, e_try;
  Eigen::Isometry3d X = s.forward(*model_, s.qc, s.origins, s.axes);
  pose_error(X_base_tip, X, e);
  double cost = e.squaredNorm();
  // Marquardt's scaling (lambda times the diagonal of J^T J, plus a floor for joints that do
  // not move the tip): large lambda is a short gradient step, small lambda Gauss-Newton.
  double lambda = 1e-3;
  constexpr double kLambdaMin = 1e-9, kLambdaMax = 1e6, kDiagonalFloor = 1e-6;
  bool converged = within(e, params);
  bool jacobian_current = false;
  for (int iteration = 0; iteration < params.max_iterations && !converged; ++iteration) {
    if (!jacobian_current) {
      for (Eigen::Index k = 0; k < n; ++k) {
        if (s.prismatic[k]) {
          s.Jb.col(k) << s.axes.col(k), Eigen::Vector3d::Zero();
        } else {
          s.Jb.col(k) << s.axes.col(k).cross(X.translation() - s.origins.col(k)), s.axes.col(k);
        }
      }
      s.g.noalias() = s.Jb.transpose() * e;  // descent direction of 1/2 |e|^2 (e = target - pose)
      s.A.noalias() = s.Jb.transpose() * s.Jb;
      // The active set: a joint on a bound whose descent points out of the box stays there.
      for (Eigen::Index k = 0; k < n; ++k) {
        const bool held = (s.qc[k] <= s.lower[k] && s.g[k] < 0.0) || (s.qc[k] >= s.upper[k] && s.g[k] > 0.0);
        if (!held) continue;
        s.A.row(k).setZero();
        s.A.col(k).setZero();
        s.A(k, k) = 1.0;
        s.g[k] = 0.0;
      }
      jacobian_current = true;
    }
    s.H = s.A;
    s.H.diagonal().array() += lambda * (s.A.diagonal().array() + kDiagonalFloor);
    s.ldlt.compute(s.H);
    s.delta.noalias() = s.ldlt.solve(s.g);
    s.qt = (s.qc + s.delta).cwiseMax(s.lower).cwiseMin(s.upper);
    const Eigen::Isometry3d X_try = s.forward(*model_, s.qt, s.origins_t, s.axes_t);
    pose_error(X_base_tip, X_try, e_try);
    const double cost_try = e_try.squaredNorm();
    if (cost_try < cost) {
      s.qc.swap(s.qt);
      s.origins.swap(s.origins_t);
      s.axes.swap(s.axes_t);
      X = X_try;
      e = e_try;
      cost = cost_try;
      lambda = std::max(lambda * 0.2, kLambdaMin);
      jacobian_current = false;
      converged = within(e, params);
    } else {
      lambda *= 8.0;
      if (lambda > kLambdaMax) break;  // a local minimum (or a bound) holds it: restart elsewhere
    }
  }
  for (Eigen::Index k = 0; k < n; ++k) q[joint_indices_[k]] = s.qc[k];
  return converged;
}

InverseKinematicsOutcome KinematicChain::solve_inverse_kinematics(const Eigen::Isometry3d& X_base_tip,
                                                                  Eigen::VectorXd& q, std::mt19937_64& rng,
                                                                  const InverseKinematicsParams& params,
                                                                  const InverseKinematicsSearch& search) {
  AFFORD_DEMAND(search.bounded || search.kdl);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  Solvers& s = *solvers_;
  const bool both = search.bounded && search.kdl;
  AFFORD_DEMAND(search.kdl_share > 0.0 && search.kdl_share < 1.0);
  InverseKinematicsOutcome out;
  double kdl_seconds = 0.0, bounded_seconds = 0.0;
  int kdl_attempts = 0, bounded_attempts = 0;
  for (;;) {
    // Each solver's first attempt starts from q, later ones from a configuration drawn inside
    // the limits.
    const bool kdl = both ? kdl_seconds < search.kdl_share * (kdl_seconds + bounded_seconds) : search.kdl;
    const bool from_q = (kdl ? kdl_attempts : bounded_attempts) == 0;
    const double attempt_start = elapsed();
    s.trial = q;
    if (!from_q) {
      for (std::size_t k = 0; k < joint_indices_.size(); ++k) {
        s.trial[joint_indices_[k]] = std::uniform_real_distribution<double>(s.lower[k], s.upper[k])(rng);
      }
    }
    const bool ok = kdl ? inverse_kinematics(X_base_tip, s.trial, params)
                        : bounded_inverse_kinematics(X_base_tip, s.trial, params);
    ++out.attempts;
    (kdl ? kdl_seconds : bounded_seconds) += elapsed() - attempt_start;
    ++(kdl ? kdl_attempts : bounded_attempts);
    if (ok) {
      q = s.trial;
      out.success = true;
      out.by_kdl = kdl;
      break;
    }
    if (search.max_attempts > 0 && out.attempts >= search.max_attempts) break;
    if (elapsed() >= search.timeout) break;
  }
  out.seconds = elapsed();
  return out;
}

}  // namespace afford::robot
