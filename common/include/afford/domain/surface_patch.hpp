// One surface patch (fusion paper III-A2, III-B2), the domain side of afford_msgs/SurfacePatch: a
// supervoxel's averaged features and its Local Curvature Frame. Perception makes them; hypothesis
// fusion reads them from /afford/patches (afford/dds/domain_messages.hpp). Pure C++.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "afford/common/geometry.hpp"

namespace afford::domain {

struct SurfacePatch {
  std::uint32_t id = 0;
  // z = mean normal, y = mean direction of minimal curvature, x = y cross z.
  geometry::Pose3 local_curvature_frame;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, towards the camera
  Eigen::Vector3d direction_min = Eigen::Vector3d::UnitY(), direction_max = Eigen::Vector3d::UnitX();
  double kappa_min = 0.0, kappa_max = 0.0;   // principal curvatures [1/m]; convex < 0
  double area = 0.0, radius = 0.0;           // [m^2], [m]
  std::uint32_t point_count = 0;             // surface samples in the patch
  std::uint32_t primitive_id = 0xFFFFFFFFu;  // the primitive it lies on, if any

  static constexpr std::uint32_t kNoPrimitive = 0xFFFFFFFFu;
};

}  // namespace afford::domain
