// The unscented Kalman filter on R^3 x SO(3): see ukf.hpp for the equations (UKF-M, Sec. III).
#include "afford/hypothesis_fusion/ukf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "afford/common/error.hpp"

namespace afford::hypothesis_fusion {

void keep_spd(Matrix6d& p, double floor) {
  p = 0.5 * (p + p.transpose());
  Eigen::LLT<Matrix6d> llt(p);
  if (llt.info() == Eigen::Success) return;
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(p);
  const Vector6d values = eig.eigenvalues().cwiseMax(floor);
  p = eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
  p = 0.5 * (p + p.transpose());
}

PoseUkf::PoseUkf(const Pose3& mean, const Matrix6d& covariance, double alpha)
    : mean_(mean), covariance_(covariance) {
  require_input(alpha > 0.0 && alpha <= 1.0, "ukf alpha " + std::to_string(alpha) + " is not in (0, 1]");
  const double d = 6.0, lambda = (alpha * alpha - 1.0) * d;
  sqrt_d_lambda_ = std::sqrt(d + lambda);
  w_j_ = 1.0 / (2.0 * (d + lambda));
  w_m0_ = lambda / (d + lambda);
  w_c0_ = w_m0_ + 3.0 - alpha * alpha;
  keep_spd(covariance_);
}

void PoseUkf::propagate_static(const Matrix6d& process_noise) {
  covariance_ += process_noise;
  keep_spd(covariance_);
}

template <int M, class Measurement>
void PoseUkf::update(const Measurement& h, const Eigen::Matrix<double, M, 1>& y,
                     const Eigen::Matrix<double, M, M>& r) {
  using VectorM = Eigen::Matrix<double, M, 1>;
  Eigen::LLT<Matrix6d> llt(covariance_);
  AFFORD_DEMAND(llt.info() == Eigen::Success);  // keep_spd() holds this between steps
  const Matrix6d spread = sqrt_d_lambda_ * Matrix6d(llt.matrixL());
  const VectorM y0 = h(mean_);
  Eigen::Matrix<double, M, 12> ys;
  for (int j = 0; j < 6; ++j) {
    ys.col(j) = h(geometry::plus_r3so3(mean_, spread.col(j)));
    ys.col(6 + j) = h(geometry::plus_r3so3(mean_, -spread.col(j)));
  }
  const VectorM y_bar = w_m0_ * y0 + w_j_ * ys.rowwise().sum();
  const VectorM d0 = y0 - y_bar;
  ys.colwise() -= y_bar;
  const Eigen::Matrix<double, M, M> p_yy = w_c0_ * d0 * d0.transpose() + w_j_ * ys * ys.transpose() + r;
  Eigen::Matrix<double, 6, 12> xis;
  xis << spread, -spread;
  const Eigen::Matrix<double, 6, M> p_xy = w_j_ * xis * ys.transpose();
  const Eigen::Matrix<double, 6, M> gain = p_yy.ldlt().solve(p_xy.transpose()).transpose();
  mean_ = geometry::plus_r3so3(mean_, gain * (y - y_bar));
  covariance_ -= gain * p_yy * gain.transpose();
  keep_spd(covariance_);
}

void PoseUkf::update_pose(const Pose3& measured, const Matrix6d& r) {
  const Pose3 prior = mean_;
  update<6>([&prior](const Pose3& x) -> Vector6d { return geometry::minus_r3so3(x, prior); },
            geometry::minus_r3so3(measured, prior), r);
}

}  // namespace afford::hypothesis_fusion
