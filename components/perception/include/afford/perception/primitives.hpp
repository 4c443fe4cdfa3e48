// Environmental primitives as the affordance hierarchy consumes them (hierarchy paper II-A):
// a frame, extents, the boundary polygon, the shape functions of eq. 1, the up-vector of eq. 3,
// area, inliers and residual — built from the plane regions and curved fits of one frame and
// expressed in the world frame through the camera pose X_WC.
//
// Shape functions (eq. 1), each in [0, 1] and defined the same way for every primitive type:
//   planar      share of the inliers within 2 sigma(z) of the inliers' least-squares plane;
//   cylindrical share of the inliers within max(2 sigma(z), 3 mm) of the fitted cylinder (0 for
//               other types);
//   spherical   the same for a fitted sphere;
//   circular    planes: the isoperimetric quotient q = 4 pi A / P^2 of the boundary's convex hull,
//               rescaled so that a square (q = pi/4) scores 0 and a disc 1 — the hull ignores the
//               spokes of a valve, whose rim makes it round (hierarchy paper, Fig. 12);
//               cylinders: 1 for a disc-like one (length <= diameter), falling linearly to 0 at
//               twice the diameter (a knob turns, a handrail does not); spheres: 1.
// Sensor noise sigma(z) = sigma_1m z^2 (structured light, as in the plane segmentation).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/domain/primitive.hpp"
#include "afford/perception/curved_primitives.hpp"
#include "afford/perception/plane_segmentation.hpp"

namespace afford::perception {

// Perception makes the domain's primitives.
using domain::Primitive;
using domain::up_angle;

struct DescriptionParams {
  double sigma_1m = 0.0015;           // depth noise at 1 m [m]
  double boundary_tolerance = 0.005;  // boundary polygon simplification (Douglas-Peucker) [m]
  double focal_length = 0.0;          // [px]; 0: estimated from the cloud

  template <class Visitor>
  void visit(Visitor& v) {
    v("sigma_1m", sigma_1m, "depth noise at 1 m [m], for the shape scores");
    v("boundary_tolerance", boundary_tolerance, "boundary polygon simplification [m]");
    v("focal_length", focal_length, "focal length [px] for pixel footprints; 0 = estimated from the cloud");
  }
};

// Describes planes then cylinders and spheres, in the cloud's frame, ids 1, 2, ... in that order.
void describe_primitives(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                         const std::vector<CurvedPrimitive>& curved, const DescriptionParams& params,
                         std::vector<Primitive>& out);

// Where the up-vector came from (in order of precedence: IMU, configuration, support plane).
enum class UpSource { Imu, Configured, SupportPlane, None };
const char* to_string(UpSource source);

// u in the camera frame C. `accelerometer_C`: an IMU's specific force at rest (it points up);
// `configured_W`: a configured up-vector in the world frame, rotated into C with X_WC. Else the
// normal of the largest plane facing within 60 degrees of the camera's up (-y of the optical
// frame; assumes a camera rolled less than that). None: no way to tell.
UpSource choose_up(const std::optional<Eigen::Vector3d>& accelerometer_C,
                   const std::optional<Eigen::Vector3d>& configured_W, const geometry::Pose3& X_WC,
                   const std::vector<Primitive>& primitives_C, Eigen::Vector3d& up_C);

// Sets u (frame C), orients cylinder axes and sphere frames with it, then re-expresses everything
// in the world frame: primitives_W = X_WC * primitives_C.
void finalize_primitives(std::vector<Primitive>& primitives, const Eigen::Vector3d& up_C,
                         const geometry::Pose3& X_WC);

}  // namespace afford::perception
