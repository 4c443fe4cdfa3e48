// FrameSource: turns scene_source's inputs (files, directories, a synthetic scene) into frames.
// No DDS here; the node publishes what this produces.
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "afford/scene_source/camera_pose.hpp"
#include "afford/scene_source/frame.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/synthetic.hpp"

namespace afford::scene_source {

struct SceneSourceParams {
  // Files (.pcd .ply, depth .png .tif .tiff .pgm) or directories of them, published in order.
  // Empty: the synthetic scene below.
  std::vector<std::string> inputs;
  std::string scene = "table";
  double rate_hz = 10.0;
  // Files: repeat the sequence forever. Synthetic: endless stream of new noise frames.
  bool loop = true;
  // Stop after this many frames (0 = no limit).
  std::uint64_t count = 0;
  std::string frame_id = "camera_optical";
  // Depth images: intrinsics and how raw values become metres.
  Intrinsics intrinsics;
  DepthEncoding depth;
  // Optional IMU text file (stair-perception format) whose gravity is published with every frame.
  std::string imu_file;
  // Synthetic scenes: camera pose (position and look-at target, world frame, z up; an empty
  // list keeps the scene's default), sensor model, noise seed, where to write ground truth.
  std::vector<double> camera_position;
  std::vector<double> camera_target;
  SensorModel sensor;
  std::uint64_t seed = 1;
  std::string ground_truth_file;
  // Also write every published frame as DIR/frame_NNNNNN.pcd (binary, VIEWPOINT = X_WC); empty: no.
  std::string save_directory;
  // Files: X_WC (x y z qx qy qz qw, world frame) for every file; empty: each file's PCD VIEWPOINT
  // when it is not the identity, else estimated from the file's support plane.
  std::vector<double> camera_pose;
  CameraPoseEstimation pose_estimation;

  template <class Visitor>
  void visit(Visitor& v) {
    v("inputs", inputs, "files or directories; empty = synthetic scene");
    v("scene", scene, "synthetic scene: table, staircase, ladder, valve, wall, clutter");
    v("rate_hz", rate_hz, "frames per second");
    v("loop", loop, "repeat file sequences / stream synthetic frames forever");
    v("count", count, "stop after this many frames; 0 = no limit");
    v("frame_id", frame_id, "frame_id of the published clouds");
    v("intrinsics", intrinsics, "depth image intrinsics [px]");
    v("depth", depth, "depth image encoding");
    v("imu_file", imu_file, "IMU text file whose gravity is published with every frame");
    v("camera_position", camera_position, "synthetic camera position [m], world frame; [] = scene default");
    v("camera_target", camera_target, "synthetic camera look-at target [m]; [] = scene default");
    v("sensor", sensor, "synthetic structured-light sensor model");
    v("seed", seed, "noise seed of synthetic frames");
    v("ground_truth_file", ground_truth_file, "write synthetic ground truth JSON here; empty = none");
    v("save_directory", save_directory, "write every published frame here as binary PCD; empty = none");
    v("camera_pose", camera_pose, "files: X_WC x y z qx qy qz qw; [] = VIEWPOINT, else estimated");
    v("pose_estimation", pose_estimation,
      "files without a camera pose: the estimate from their support plane");
  }
};

// The files a directory contributes: its .pcd/.ply files if it has any, else its depth images
// (files whose name contains "depth" when some do, so colour images beside them are skipped),
// sorted by name.
std::vector<std::string> list_directory_frames(const std::string& directory);

class FrameSource {
 public:
  // Throws InvalidInput when the parameters are inconsistent (no such scene, bad camera pose,
  // an input that does not exist, a bad IMU file).
  explicit FrameSource(const SceneSourceParams& params);
  ~FrameSource();

  bool synthetic() const { return items_.empty(); }
  // The files of one pass (empty for synthetic).
  const std::vector<std::string>& items() const { return items_; }
  // Frame `index` of the stream (files: items()[index % size]) with its camera pose when one is
  // known; throws InvalidInput when that file is missing, truncated or malformed — the caller
  // logs it and goes on with the next.
  Frame frame(std::uint64_t index);
  // The same into `out`, reusing its buffers (the node's per-frame path).
  void frame(std::uint64_t index, Frame& out);
  // Whether frame `index` exists under the loop/count settings.
  bool has_frame(std::uint64_t index) const;

  // Synthetic scenes: the camera pose and the ground truth of the exact render.
  const geometry::Pose3& X_WC() const { return X_WC_; }
  const nlohmann::json& ground_truth() const;

 private:
  SceneSourceParams params_;
  std::vector<std::string> items_;
  std::optional<Eigen::Vector3d> imu_acceleration_;
  geometry::Pose3 X_WC_;
  RayHits hits_;
  std::unique_ptr<cloud::Cloud> scratch_;  // reused by every synthetic frame
  std::unique_ptr<nlohmann::json> ground_truth_;
  // Files: each item's camera pose and its source, found when it is first read.
  struct ItemPose {
    std::optional<geometry::Pose3> X_WC;
    std::string source;
  };
  std::vector<std::optional<ItemPose>> item_poses_;
  ItemPose file_pose(const cloud::CloudMessage& cloud, const geometry::Pose3& viewpoint) const;
  std::string depth_image_warning(const cloud::CloudMessage& cloud) const;
  std::optional<geometry::Pose3> configured_X_WC_;
};

}  // namespace afford::scene_source
