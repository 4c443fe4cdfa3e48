// Pinhole intrinsics of a depth camera [px]: u = fx x / z + cx, v = fy y / z + cy in the optical
// frame (x right, y down, z forward). What a depth image needs to become points, and what an
// organized cloud says of the camera that took it (afford/common/cloud_intrinsics.hpp).
#pragma once

namespace afford::domain {

struct CameraIntrinsics {
  // A Kinect v1 at 640x480: the defaults, and what is taken when a cloud shows too little to
  // tell its own.
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  template <class Visitor>
  void visit(Visitor& v) {
    v("fx", fx, "focal length x [px]");
    v("fy", fy, "focal length y [px]");
    v("cx", cx, "principal point x [px]");
    v("cy", cy, "principal point y [px]");
  }
};

}  // namespace afford::domain
