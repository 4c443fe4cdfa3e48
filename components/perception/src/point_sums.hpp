// Running sums of 3D points: a point set's centroid, covariance and principal directions without
// revisiting the points. Shared by the plane cells, the curved-primitive normals and the
// narrow-plane test. Internal to afford_perception_core.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>

namespace afford::perception::detail {

struct PointSums {
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;

  void add(double x, double y, double z) {
    n += 1;
    sx += x;
    sy += y;
    sz += z;
    sxx += x * x;
    sxy += x * y;
    sxz += x * z;
    syy += y * y;
    syz += y * z;
    szz += z * z;
  }
  void add(const PointSums& o) {
    n += o.n;
    sx += o.sx;
    sy += o.sy;
    sz += o.sz;
    sxx += o.sxx;
    sxy += o.sxy;
    sxz += o.sxz;
    syy += o.syy;
    syz += o.syz;
    szz += o.szz;
  }
  Eigen::Vector3d centroid() const { return Eigen::Vector3d(sx, sy, sz) / n; }
  Eigen::Matrix3d covariance() const {
    const Eigen::Vector3d c = centroid();
    Eigen::Matrix3d cov;
    cov(0, 0) = sxx / n - c.x() * c.x();
    cov(0, 1) = cov(1, 0) = sxy / n - c.x() * c.y();
    cov(0, 2) = cov(2, 0) = sxz / n - c.x() * c.z();
    cov(1, 1) = syy / n - c.y() * c.y();
    cov(1, 2) = cov(2, 1) = syz / n - c.y() * c.z();
    cov(2, 2) = szz / n - c.z() * c.z();
    return cov;
  }
  // Eigenvalues ascending (variances along the principal directions) and their directions.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> principal() const {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(covariance());
    return eig;
  }
  // Plane through the centroid along the smallest principal direction, its normal towards the
  // camera at the origin; the smallest eigenvalue is the mean squared distance to the plane.
  // The variance of a fitted plane's normal direction [rad^2], from the points' principal
  // variances (ascending): a slope fitted to n points spread by lambda_1 along it and scattered by
  // lambda_0 across has variance lambda_0 / (n lambda_1).
  static double normal_variance(const Eigen::Vector3d& variances, double n) {
    return std::max(0.0, variances(0)) / (n * std::max(variances(1), 1e-12));
  }
  void fit_plane(Eigen::Vector3d& normal, double& d, double& mse) const {
    const auto eig = principal();
    const Eigen::Vector3d c = centroid();
    normal = eig.eigenvectors().col(0);
    if (normal.dot(c) > 0.0) normal = -normal;
    d = -normal.dot(c);
    mse = std::max(0.0, eig.eigenvalues()(0));
  }
};

}  // namespace afford::perception::detail
