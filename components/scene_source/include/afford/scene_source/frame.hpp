// What scene_source publishes for one frame: the cloud (camera optical frame) and, when known,
// the accelerometer reading (gravity as the IMU measures it: +9.81 m/s^2 pointing up).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "afford/common/cloud_message.hpp"
#include "afford/common/geometry.hpp"
#include "afford/domain/camera_intrinsics.hpp"

namespace afford::scene_source {

struct Frame {
  // The cloud in sensor_msgs/PointCloud2 layout; extra fields (e.g. `label`) pass through.
  cloud::CloudMessage cloud;
  // Specific force in the camera frame [m/s^2] (at rest: -gravity, i.e. pointing up).
  std::optional<Eigen::Vector3d> linear_acceleration_C;
  // Where it came from, for logs: a file path or "synthetic:<scene>".
  std::string origin;
  // X_WC when known: the synthetic camera, a configured pose, a PCD VIEWPOINT or an estimate from
  // the support plane (camera_pose.hpp); `pose_source` says which, with the estimate's figures.
  std::optional<geometry::Pose3> X_WC;
  std::string pose_source;
  // True the first time a file is read: its pose (or why it has none) is then worth a log line.
  bool first_read = false;
  // What looks wrong with the file, for a warning when it is first read (default intrinsics on a
  // depth image, depths no indoor scene has).
  std::string warning;
  // How the file was read, for an info line when it is first read (an unorganized cloud organized).
  std::string note;
};

// Pinhole intrinsics of an organized depth image [px].
using Intrinsics = domain::CameraIntrinsics;

}  // namespace afford::scene_source
