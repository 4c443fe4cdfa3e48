#include "afford/demonstration_learning/segments.hpp"

#include <cmath>

#include "afford/common/error.hpp"

namespace afford::demonstration_learning {

Eigen::Matrix2d segment_blob(const ObjectSegment& s, const geometry::Pose3& X_WC, double focal,
                             double min_thickness) {
  const geometry::Pose3 X_CP = X_WC.inverse() * s.X_WP;
  const Eigen::Vector3d e = s.extents.cwiseMax(min_thickness);
  // Cell centres of a 10 x 10 x 10 grid over the box: their variance along an axis is
  // (L^2 / 12)(1 - 1/100), close to the uniform box's.
  constexpr int kCells = 10;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum2 = Eigen::Matrix2d::Zero();
  int n = 0;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j)
      for (int k = 0; k < kCells; ++k) {
        const Eigen::Vector3d p_P((i + 0.5) / kCells - 0.5, (j + 0.5) / kCells - 0.5,
                                  (k + 0.5) / kCells - 0.5);
        const Eigen::Vector3d p_C = X_CP * Eigen::Vector3d(p_P.cwiseProduct(e));
        require_input(p_C.z() > 0.05, "segment " + std::to_string(s.id) + " is behind the camera");
        const Eigen::Vector2d uv(focal * p_C.x() / p_C.z(), focal * p_C.y() / p_C.z());
        sum += uv;
        sum2 += uv * uv.transpose();
        ++n;
      }
  const Eigen::Vector2d mean = sum / n;
  return sum2 / n - mean * mean.transpose();
}

geometry::Pose3 object_frame(const ObjectSegment& s, const geometry::Pose3& X_WC) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d x = s.X_WP.translation() - X_WC.translation();
  x.z() = 0.0;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return geometry::Pose3(R, s.X_WP.translation());
}

bool is_object(const Eigen::Vector3d& extents, double area, double max_area, double max_extent) {
  return area <= max_area && extents.maxCoeff() <= max_extent && extents.allFinite();
}

}  // namespace afford::demonstration_learning
