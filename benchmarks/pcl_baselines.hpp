// PCL's own ways to the same primitives, as baselines for bench_perception:
// OrganizedMultiPlaneSegmentation on integral-image normals, and plain RegionGrowing followed by
// SAC model fits per segment. PCL stays inside pcl_baselines.cpp.
#pragma once

#include <cstddef>

#include "afford/common/point_cloud.hpp"

namespace afford::bench {

struct BaselineResult {
  std::size_t planes = 0, cylinders = 0, segments = 0;
};

// Integral-image normals (average 3D gradient) + OrganizedMultiPlaneSegmentation::segmentAndRefine.
BaselineResult pcl_organized_multi_plane(const cloud::Cloud& cloud);
// Integral-image normals + RegionGrowing (kd-tree, 30 neighbours, 3 degrees, curvature 1.0),
// then a SAC plane fit per segment and, where the plane explains less than 80 %, a SAC cylinder.
BaselineResult pcl_region_growing_sac(const cloud::Cloud& cloud);

}  // namespace afford::bench
