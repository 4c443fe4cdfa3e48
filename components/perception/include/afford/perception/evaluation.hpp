// Scoring detected primitives against per-pixel ground-truth labels (the perception evaluation):
// purity of each detected primitive, coverage of each ground-truth region, the table plane's
// normal error against a plane fitted to the table's labelled points.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/point_cloud.hpp"

namespace afford::perception {

struct DetectedPrimitive {
  enum class Type { Plane, Cylinder, Sphere, Torus } type = Type::Plane;
  std::vector<std::uint32_t> pixels;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // planes
  double radius = 0.0;                               // cylinders and spheres; tori: major
};

struct FrameScore {
  std::vector<double> purities;  // per primitive with >= min_primitive_points
  // Over the same primitives: their pixels, and those of each one's majority region. Their ratio
  // weighs a primitive by its size, so splitting a wall into pure pieces does not raise it.
  std::size_t scored_pixels = 0, majority_pixels = 0;
  std::map<std::uint32_t, double> coverage;      // per ground-truth region with >= min_region_points
  std::optional<double> table_normal_error_deg;  // when the frame has a table region
  bool table_found = false;                      // a plane assigned to the table within 2 degrees
};

struct EvaluationParams {
  std::size_t min_primitive_points = 200;  // purity is scored on primitives of >= 200 points
  std::size_t min_region_points = 200;     // regions smaller than a primitive cannot be covered
  double table_found_deg = 2.0;
};

// `truth[i]` is the ground-truth region of pixel i (0 = none); `table` the region id of the
// supporting table (0: the frame has none).
FrameScore score_frame(const cloud::Cloud& cloud, const std::vector<std::uint32_t>& truth,
                       const std::vector<DetectedPrimitive>& detected, std::uint32_t table,
                       const EvaluationParams& params = {});

// mOSD labels to regions: 0 invalid -> 0; 1..9 (parts of the table) -> 1; 10 * k + part -> k.
std::vector<std::uint32_t> mosd_regions(const cloud::Cloud& cloud);

}  // namespace afford::perception
