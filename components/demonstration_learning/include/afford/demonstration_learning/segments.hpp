// From perception's primitives to the model's inputs for a novel object (demonstration paper
// III-A, V-A): the blob feature b of its image segment and the object frame its grasps are
// expressed in.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "afford/common/geometry.hpp"

namespace afford::demonstration_learning {

// An object as perception sees it: a primitive's frame X_WP and its extents along the frame's
// axes [m] (a plane's thickness is 0).
struct ObjectSegment {
  std::uint32_t id = 0;
  geometry::Pose3 X_WP;
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();
};

// The 2x2 second moments [px^2] of the segment's image: points filling its box (thin sides get
// `min_thickness`), projected by a pinhole camera with focal length `focal` [px] at X_WC (optical
// frame: x right, y down, z forward). A uniform box seen face-on gives diag(w^2, h^2) / 12 (f/Z)^2,
// the blob of the synthetic training world. Throws InvalidInput when the segment is behind the
// camera.
Eigen::Matrix2d segment_blob(const ObjectSegment& segment, const geometry::Pose3& X_WC, double focal,
                             double min_thickness = 0.01);

// The object frame X_WO of the model (and of the demonstrations): at the segment's centre, z up
// (world), x horizontal from the camera towards the object, y = z x x.
geometry::Pose3 object_frame(const ObjectSegment& segment, const geometry::Pose3& X_WC);

// Perception's primitives that can be objects: not larger than `max_area` [m^2] (tables, walls and
// floors are not) and with no extent above `max_extent` [m].
bool is_object(const Eigen::Vector3d& extents, double area, double max_area, double max_extent);

}  // namespace afford::demonstration_learning
