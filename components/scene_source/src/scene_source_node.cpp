#include "afford/scene_source/scene_source_node.hpp"

#include <cstdio>
#include <filesystem>
#include <thread>

#include "afford/dds/conversions.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/scene_source/readers.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace afford::scene_source {

struct SceneSourceNode::Writers {
  dds::Writer<sensor_msgs::msg::PointCloud2PubSubType> points;
  dds::Writer<sensor_msgs::msg::ImuPubSubType> imu;
  dds::Writer<geometry_msgs::msg::PoseStampedPubSubType> pose;
  // Reused every frame: their buffers grow once and stay (DESIGN.md style rule 10).
  sensor_msgs::msg::PointCloud2 points_message;
  sensor_msgs::msg::Imu imu_message;
  geometry_msgs::msg::PoseStamped pose_message;
  Frame frame;

  explicit Writers(dds::Participant& p)
      : points(p, dds::ports::kCameraPoints),
        imu(p, dds::ports::kCameraImu),
        pose(p, dds::ports::kCameraPose) {}
};

SceneSourceNode::SceneSourceNode(const SceneSourceParams& params, const dds::NodeOptions& options)
    : params_(params) {
  node_ = std::make_unique<dds::Node>("scene_source", options);
  source_ = std::make_unique<FrameSource>(params);
  writers_ = std::make_unique<Writers>(node_->participant());
  if (source_->synthetic()) {
    node_->log().info("synthetic scene '{}', {}x{}, camera at ({:.2f}, {:.2f}, {:.2f}), seed {}",
                      params.scene, params.sensor.width, params.sensor.height,
                      source_->X_WC().translation().x(), source_->X_WC().translation().y(),
                      source_->X_WC().translation().z(), params.seed);
    if (!params.ground_truth_file.empty()) {
      node_->log().info("ground truth written to {}", params.ground_truth_file);
    }
    geometry_msgs::msg::PoseStamped pose;
    dds::set_stamp(pose.header().stamp(), std::chrono::system_clock::now());
    pose.header().frame_id("world");
    dds::to_msg(source_->X_WC(), pose.pose());
    writers_->pose.write(pose);
  } else {
    node_->log().info("{} input file(s), {}", source_->items().size(), params.loop ? "looping" : "once");
  }
}

SceneSourceNode::~SceneSourceNode() {
  writers_.reset();
  source_.reset();
  node_.reset();
}

// A file's camera pose goes out with every frame of it, stamped as the cloud, before the cloud:
// the components find X_WC at the cloud's stamp, and every one of them uses the same estimate.
void SceneSourceNode::publish_file_pose(const Frame& frame, std::chrono::system_clock::time_point stamp) {
  if (frame.first_read && !frame.note.empty()) node_->log().info("{}: {}", frame.origin, frame.note);
  if (frame.first_read && !frame.warning.empty()) node_->log().warn("{}: {}", frame.origin, frame.warning);
  if (frame.first_read) {
    if (frame.X_WC) {
      const auto& t = frame.X_WC->translation();
      node_->log().info("{}: camera pose from {}; X_WC at ({:.2f}, {:.2f}, {:.2f})", frame.origin,
                        frame.pose_source, t.x(), t.y(), t.z());
    } else {
      node_->log().warn(
          "{}: camera pose {}: its points stay in the camera frame, which the components do not take "
          "as the world (give --camera-pose x y z qx qy qz qw)",
          frame.origin, frame.pose_source);
    }
  }
  if (!frame.X_WC) {
    node_->count("frames_without_pose");
    return;
  }
  auto& pose = writers_->pose_message;
  dds::set_stamp(pose.header().stamp(), stamp);
  pose.header().frame_id("world");
  dds::to_msg(*frame.X_WC, pose.pose());
  writers_->pose.write(pose);
  node_->count("camera_poses_published");
}

void SceneSourceNode::save(std::uint64_t index, const Frame& frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "/frame_%06llu.pcd", static_cast<unsigned long long>(index));
  try {
    std::filesystem::create_directories(params_.save_directory);
    write_pcd_file(frame.cloud, frame.X_WC.value_or(geometry::Pose3::identity()),
                   params_.save_directory + name);
    node_->count("frames_saved");
  } catch (const std::exception& e) {
    node_->report_error(std::string("saving frame ") + std::to_string(index) + ": " + e.what());
  }
}

std::uint64_t SceneSourceNode::run() {
  node_->set_state(dds::NodeState::Running);
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / params_.rate_hz));
  auto next = std::chrono::steady_clock::now();
  std::uint64_t published = 0;
  for (std::uint64_t index = 0; source_->has_frame(index) && !dds::shutdown_requested(); ++index) {
    Frame& frame = writers_->frame;
    try {
      source_->frame(index, frame);
    } catch (const std::exception& e) {
      node_->count("bad_inputs");
      node_->report_error(e.what());
      if (!source_->synthetic() && node_->counter("bad_inputs") >= source_->items().size() &&
          published == 0) {
        node_->log().error("none of the inputs could be read; stopping");
        break;
      }
      continue;
    }
    if (!params_.save_directory.empty()) save(index, frame);
    const auto stamp = std::chrono::system_clock::now();
    if (!source_->synthetic()) publish_file_pose(frame, stamp);
    auto& m = writers_->points_message;
    dds::move_to_msg(frame.cloud, m);  // the points are not copied
    dds::set_stamp(m.header().stamp(), stamp);
    if (writers_->points.write(m)) {
      ++published;
      node_->count("frames_published");
    } else {
      node_->count("write_failures");
    }
    if (frame.linear_acceleration_C) {
      auto& imu = writers_->imu_message;
      imu.header() = m.header();
      imu.orientation_covariance()[0] = -1.0;  // orientation not provided
      imu.angular_velocity_covariance()[0] = -1.0;
      imu.linear_acceleration().x(frame.linear_acceleration_C->x());
      imu.linear_acceleration().y(frame.linear_acceleration_C->y());
      imu.linear_acceleration().z(frame.linear_acceleration_C->z());
      writers_->imu.write(imu);
    }
    node_->log().debug("frame {} from {}: {}x{} points", index, frame.origin, frame.cloud.width,
                       frame.cloud.height);
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next > now) {
      dds::wait_for_shutdown(next - now);
    } else {
      next = now;  // running late (e.g. a slow file): don't try to catch up in a burst
    }
  }
  node_->log().info("published {} frame(s)", published);
  return published;
}

}  // namespace afford::scene_source
