// What an organized cloud says of the camera that took it: its pinhole intrinsics
// (domain::CameraIntrinsics). Perception needs only the focal length, once per frame, and takes
// the fast estimate; drawing a view needs all four and fits them.
#pragma once

#include "afford/common/point_cloud.hpp"
#include "afford/domain/camera_intrinsics.hpp"

namespace afford::cloud {

// The four intrinsics fitted by least squares to every other pixel of every other row
// (u = fx x / z + cx, v = fy y / z + cy). Throws InvalidInput for an unorganized cloud or one
// with too few valid points spread over the image.
domain::CameraIntrinsics fit_intrinsics(const Cloud& cloud);

// The focal length [px] from the spacing of horizontally neighbouring points at equal depth
// (median of z / dx over at most 4096 pairs on rows spread over the image; allocates nothing).
// 0 when the cloud is unorganized or shows too little.
double estimate_focal_length(const Cloud& cloud);

// `configured` when positive, else the estimate, else the default intrinsics' fx [px].
double focal_length_of(const Cloud& cloud, double configured = 0.0);

}  // namespace afford::cloud
