#include "afford/scene_source/options.hpp"

#include "afford/scene_source/readers.hpp"

namespace afford::scene_source {

void add_file_options(afford::cli::App& app, SceneSourceParams& params, FileOptions& options) {
  app.add_option("--fx", params.intrinsics.fx, "depth images: focal length x [px] (525)");
  app.add_option("--fy", params.intrinsics.fy, "depth images: focal length y [px] (525)");
  app.add_option("--cx", params.intrinsics.cx, "depth images: principal point x [px] (319.5)");
  app.add_option("--cy", params.intrinsics.cy, "depth images: principal point y [px] (239.5)");
  app.add_option("--intrinsics-xml", options.intrinsics_xml,
                 "depth images: PCL grabber intrinsics XML (sets fx fy cx cy and the depth scale)");
  app.add_option("--depth-scale", params.depth.scale,
                 "depth images: metres per raw unit (0.001: mm; TUM 0.0002)");
  app.add_option("--depth-encoding", params.depth.kind,
                 "depth images: scale, or kinect_disparity (NYU: z = 351.3 / (1092.5 - raw))");
  app.add_option("--depth-swap-bytes", params.depth.swap_bytes,
                 "depth images: 16-bit byte order: auto, true, false");
  app.add_option("--imu-file", params.imu_file, "stair-perception IMU text file: gravity for every frame");
  app.add_option("--camera-pose", options.camera_pose,
                 "files: X_WC x y z qx qy qz qw of the camera in the world (default: a PCD's VIEWPOINT, else "
                 "estimated from the support plane)")
      ->expected(7);
  app.add_option(
      "--support-height", options.support_height,
      "files: world height of the support plane the estimate finds [m] (default: 0 for a floor, 0.72 for "
      "a table top, which is what a camera less than 1 m above the only level surface sees)");
  app.add_flag("--no-pose-estimate", options.no_pose_estimate,
               "files: do not estimate a camera pose (the clouds then stay in the camera frame)");
}

void apply_file_options(const FileOptions& options, SceneSourceParams& params) {
  if (!options.intrinsics_xml.empty()) {
    params.intrinsics = read_grabber_intrinsics(options.intrinsics_xml);
    params.depth.scale = read_grabber_depth_scale(options.intrinsics_xml);
  }
  if (!options.camera_pose.empty()) params.camera_pose = options.camera_pose;
  if (options.no_pose_estimate) params.pose_estimation.enabled = false;
  if (options.support_height) {
    params.pose_estimation.support_height = *options.support_height;
    params.pose_estimation.table_camera_height = 0.0;  // the user said where the plane is
  }
}

}  // namespace afford::scene_source
