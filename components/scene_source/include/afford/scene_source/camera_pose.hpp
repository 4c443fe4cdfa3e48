// A world frame for a cloud that comes without one (a file, a user's scan): the camera pose X_WC
// estimated from the support surface the scene stands on, as the whole-body paper grounds its
// stability maps on the support plane. World z is up (the plane's normal, or the IMU's gravity
// when there is one), the plane is z = support_height, the world origin lies below the camera
// and world x is the camera's viewing direction on the plane: a robot at the world origin
// stands where the camera stands and faces what it sees.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "afford/common/cloud_message.hpp"
#include "afford/common/geometry.hpp"

namespace afford::scene_source {

struct CameraPoseEstimation {
  // Estimate X_WC for files that carry no camera pose (a PCD VIEWPOINT that is not the identity
  // is used as it is).
  bool enabled = true;
  // World height of the support plane found [m]: 0 when it is the floor; a table's height when
  // the scan shows a table top and no floor.
  double support_height = 0.0;
  // A camera less than table_camera_height above the only level surface in view (no floor below
  // it) looks at a table top from beside it, as a person or a humanoid's head camera does: that
  // plane is put at table_height (EN 527 office tables: 0.72-0.75 m) and the floor below. 0 turns
  // this off (the plane is then at support_height).
  double table_height = 0.72;
  double table_camera_height = 1.0;
  // Without an IMU the support's normal must lie within this angle of the camera's up (-y of the
  // optical frame: a camera rolled and pitched less than that) [deg]; with one, within
  // imu_max_angle of gravity's up. Of the surfaces facing up, the direction shared by the most
  // surface is up (a floor seen by a camera pitched less than 45 degrees is more level than a
  // wall facing it); the planes perpendicular to it are peaks of the camera's height above them.
  double max_tilt = 60.0;
  double imu_max_angle = 20.0;
  // Inlier distance a + b z^2 [m] at range z for the final least-squares fit: the quadratic depth
  // noise of structured-light and time-of-flight cameras (Khoshelham & Elberink 2012: sigma_z
  // about 1.5 mm z^2 for a Kinect), at about three sigma with a floor for calibration error.
  double inlier_distance = 0.015;
  double inlier_distance_z2 = 0.005;
  // The smallest support plane, as a share of the surface seen (each point weighted by its
  // pixel's footprint, which grows as z^2).
  double min_fraction = 0.02;
  // A plane at least this fraction of the largest's surface and farther below the camera is
  // preferred: the floor over a table top when both are in view.
  double lower_plane_fraction = 0.3;

  template <class Visitor>
  void visit(Visitor& v) {
    v("enabled", enabled, "estimate the camera pose of files without one from their support plane");
    v("support_height", support_height, "world height of the support plane found [m] (0: the floor)");
    v("table_height", table_height, "world height of a table top seen without a floor [m]");
    v("table_camera_height", table_camera_height,
      "a camera less than this above the only level surface sees a table top [m]; 0 = never");
    v("max_tilt", max_tilt, "largest angle between the support normal and the camera's up (-y) [deg]");
    v("imu_max_angle", imu_max_angle, "largest angle between the support normal and the IMU's up [deg]");
    v("inlier_distance", inlier_distance, "inlier distance of the final plane fit at the camera [m]");
    v("inlier_distance_z2", inlier_distance_z2, "inlier distance growth with depth squared [m per m^2]");
    v("min_fraction", min_fraction, "smallest support plane, as a share of the surface seen");
    v("lower_plane_fraction", lower_plane_fraction,
      "a lower plane with at least this fraction of the largest plane's points is taken instead");
  }
};

struct CameraPoseEstimate {
  geometry::Pose3 X_WC;
  Eigen::Vector3d up_C = Eigen::Vector3d::Zero();  // world up in the camera frame
  double height = 0.0;                             // camera above the support plane [m]
  double fraction = 0.0;                           // the plane's share of the surface seen
  std::string up_from;                             // "support plane" or "IMU"
  bool table = false;                              // the plane was taken for a table top
  double support_height = 0.0;                     // the plane's world height [m]
  // One line for a log: where up came from, the plane, the camera's height and pitch.
  std::string describe() const;
};

// Throws InvalidInput when a parameter is out of range (names it).
void validate(const CameraPoseEstimation& params);

// X_WC for `cloud` (camera optical frame, x right, y down, z forward). `accelerometer_C`: an
// IMU's specific force at rest (pointing up) when there is one. Empty when no plane qualifies
// (too few valid points, no surface facing up on 2 % of the view, an unorganized cloud, whose
// points have no neighbours to give normals): the caller must then be given a pose.
std::optional<CameraPoseEstimate> estimate_camera_pose(const cloud::CloudMessage& cloud,
                                                       const std::optional<Eigen::Vector3d>& accelerometer_C,
                                                       const CameraPoseEstimation& params);

// The world frame described above for a support plane n . p + d = 0 in the camera frame, n the
// world's up (unit, the camera on its positive side, d > 0).
geometry::Pose3 camera_pose_above_plane(const Eigen::Vector3d& n_C, double d, double support_height);

}  // namespace afford::scene_source
