// Looking at a stability map: eq. 11's projection to 3D, as voxels (for MarkerArray) and as a
// PNG cut through the map like the whole-body paper's Fig. 8.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "afford/reachability/stability_map.hpp"
#include "afford/reachability/support.hpp"

namespace afford::reachability {

struct ProjectedVoxel {
  Eigen::Vector3d center;  // in B
  double value = 0.0;      // eq. 11
};

// Every voxel with value(x) > min_value.
std::vector<ProjectedVoxel> projected_voxels(const StabilityMap& map, double min_value = 0.0);

struct SliceParams {
  char axis = 'y';          // the cut's normal: 'x', 'y' or 'z'
  double coordinate = 0.0;  // m, in B
  int pixels_per_voxel = 12;
};

// Eq. 11 on the cut, one row per voxel (rows top-down), -1 where unreached. `columns` and
// `rows` receive the size.
std::vector<double> slice_values(const StabilityMap& map, const SliceParams& slice, int& columns, int& rows);

// The cut as a PNG: value by colour (blue 0 -> red 1), unreached cells dark grey, the support
// polygon and the centre of the polygon drawn when the cut is horizontal or they are given, with
// a colour bar and the axes' extents in the caption. Throws InvalidInput when it cannot write.
void write_slice_png(const StabilityMap& map, const SliceParams& slice, const SupportPolygon* polygon,
                     const std::string& path);

}  // namespace afford::reachability
