#include "afford/perception/perception_node.hpp"

#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/common/memory.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/newest_first.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
#include "afford/dds/worker.hpp"
#include "afford/perception/perception_messages.hpp"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace afford::perception {
namespace {

// An IMU sample older than this (wall clock, at the cloud's arrival) is not used for up.
constexpr auto kImuMaxAge = std::chrono::seconds(1);

}  // namespace

struct PerceptionNodeState {
  explicit PerceptionNodeState(dds::Node& node, const PerceptionParams& params)
      : node(node),
        pipeline(params),
        occupancy(params.occupancy),
        configured_X_WC(pipeline.configured_camera_pose()),
        tf(node, params.tf),
        primitives_writer(node.participant(), dds::ports::kPrimitives),
        patches_writer(node.participant(), dds::ports::kPatches),
        occupancy_writer(node.participant(), dds::ports::kOccupancy),
        points_reader(
            node.participant(), dds::ports::kCameraPoints,
            [this](sensor_msgs::msg::PointCloud2& m, const auto&) { on_points(m); }, node.error_handler()),
        imu_reader(
            node.participant(), dds::ports::kCameraImu,
            [this](sensor_msgs::msg::Imu& m, const auto&) { on_imu(m); }, node.error_handler()),
        pose_reader(
            node.participant(), dds::ports::kCameraPose,
            [this](geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
              on_pose(m, info);
            },
            node.error_handler()) {
    occupancy_thread = std::thread([this] { occupancy_loop(); });
  }
  ~PerceptionNodeState() { stop_occupancy(); }

  void on_points(sensor_msgs::msg::PointCloud2& m) { clouds.offer(m, node); }
  void on_imu(sensor_msgs::msg::Imu& m) {
    const Eigen::Vector3d a(m.linear_acceleration().x(), m.linear_acceleration().y(),
                            m.linear_acceleration().z());
    if (!a.allFinite() || a.norm() < 1e-6) {
      dds::reject_input(node, dds::ports::kCameraImu.topic,
                        "linear_acceleration is not a finite non-zero vector", "sample ignored");
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    accelerometer_C = a;
    imu_time = std::chrono::steady_clock::now();
  }
  void on_pose(geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
    const auto X_WC =
        dds::decode_pose(node, m.pose(), dds::ports::kCameraPose.topic, "keeping the previous pose");
    if (!X_WC) return;
    if (!pose_owner.admit(node, dds::ports::kCameraPose.topic, info, pose_reader)) return;
    std::lock_guard<std::mutex> lock(mutex);
    topic_X_WC = *X_WC;
    topic_world_frame = m.header().frame_id().empty() ? pipeline.params().world_frame : m.header().frame_id();
  }

  // Publishes `frame` (empty when the cloud was rejected) with the cloud's stamp.
  // Only what a reader would accept goes out: a primitive or patch with a non-finite or absurd
  // value (what extreme finite input such as rows of +-3e38 leaves) is dropped and counted as
  // `invalid_primitives_dropped`, and the frame's other results are published.
  void publish(const std_msgs::msg::Header& header, const PerceptionFrame& frame) {
    primitives_message.header(header);
    auto& primitives = primitives_message.primitives();
    primitives.clear();
    std::uint64_t dropped = 0;
    for (const auto& p : frame.primitives) {
      if (!domain::primitive_fault(p).empty() || domain::degenerate_plane(p)) {
        ++dropped;
        continue;
      }
      primitives.emplace_back();
      dds::to_msg(p, primitives.back());
    }
    primitives_writer.write(primitives_message);
    patches_message.header(header);
    auto& patches = patches_message.patches();
    patches.clear();
    for (const auto& patch : frame.patches) {
      const bool finite = patch.centroid.allFinite() && patch.normal.allFinite() &&
                          std::isfinite(patch.area) && std::isfinite(patch.radius) &&
                          std::isfinite(patch.kappa_max) && std::isfinite(patch.kappa_min) &&
                          patch.direction_max.allFinite() && patch.direction_min.allFinite();
      if (!finite) {
        ++dropped;
        continue;
      }
      patches.emplace_back();
      dds::to_msg(patch, patches.back());
    }
    patches_writer.write(patches_message);
    if (dropped > 0) node.count("invalid_primitives_dropped", dropped);
  }

  // With `message` just taken from `clouds`: processes it, then lets the buffers it grew go when
  // it was outsized.
  void process_one() {
    const std::size_t bytes = message.data().size();
    process_message();
    if (const std::size_t grown_for = outsized.release_after(bytes)) release_buffers(grown_for);
  }
  void release_buffers(std::size_t grown_for) {
    message = sensor_msgs::msg::PointCloud2{};
    cloud_message = cloud::CloudMessage{};
    cloud = cloud::Cloud{};
    frame = PerceptionFrame{};
    pipeline.release_buffers();
    {
      std::lock_guard<std::mutex> lock(occupancy_mutex);
      if (occupancy_pending) {
        occupancy_release = true;
      } else {
        occupancy_cloud = cloud::Cloud{};
      }
    }
    return_free_memory();
    node.count("buffers_released");
    node.log().info(
        "released the buffers grown by an outsized cloud of {:.1f} MB (over twice the recent ones)",
        double(grown_for) / 1e6);
  }
  void process_message() {
    std::optional<Eigen::Vector3d> accel;
    geometry::Pose3 X_WC = configured_X_WC;
    std::string world_frame;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (accelerometer_C && std::chrono::steady_clock::now() - imu_time < kImuMaxAge)
        accel = accelerometer_C;
      if (topic_X_WC) X_WC = *topic_X_WC, world_frame = topic_world_frame;
    }
    std_msgs::msg::Header header = message.header();
    // /tf first: the world frame <- the cloud's frame at the cloud's stamp.
    const std::string& world = pipeline.params().world_frame;
    if (!header.frame_id().empty() && header.frame_id() != world) {
      const auto X =
          tf.lookup(world, header.frame_id(), tf::to_ns(header.stamp().sec(), header.stamp().nanosec()),
                    "camera pose of /afford/camera/points; using /afford/camera/pose or camera_pose");
      if (X) X_WC = *X, world_frame = world;
    }
    const bool world_known = !world_frame.empty() || !pipeline.params().camera_pose.empty();
    if (world_known) header.frame_id(world_frame.empty() ? pipeline.params().world_frame : world_frame);
    try {
      dds::to_cloud_message(message, cloud_message);
      cloud::decode(cloud_message, cloud);
      // Beyond 10 km is no measurement (the bound primitive_fault applies to results too).
      if (const std::size_t far = cloud::invalidate_beyond(cloud, 1e4f); far > 0)
        node.count("implausible_points", far);
    } catch (const InvalidInput& e) {
      dds::reject_input(node, dds::ports::kCameraPoints.topic, e.what(), "published no primitives");
      frame = PerceptionFrame{};
      publish(header, frame);
      return;
    }
    pipeline.process(cloud, accel, X_WC, frame);
    ++frames;
    if (!frame.organized.empty()) {
      node.count("clouds_organized");
      if (node.counter("clouds_organized") == 1)
        node.log().info("/afford/camera/points: {}", frame.organized);
    }
    if (frame.rejected.empty()) maybe_update_occupancy(header, X_WC);
    if (!frame.rejected.empty()) {
      node.count("frames_rejected");
      node.report_error("/afford/camera/points: " + frame.rejected + "; published no primitives");
    }
    publish(header, frame);
    node.count("frames_processed");
    const auto& t = frame.times;
    const std::pair<const char*, double> stages[] = {{"planes", t.planes},     {"curved", t.curved},
                                                     {"describe", t.describe}, {"surface", t.surface},
                                                     {"patches", t.patches},   {"total", t.total}};
    for (const auto& [name, ms] : stages)
      node.set_counter(std::string("stage_us_") + name, std::uint64_t(ms * 1000.0));
    node.log().debug(
        "frame: {} primitives, {} patches, up from {}; ms: planes {:.1f} curved {:.1f} describe {:.1f} "
        "surface {:.1f} "
        "patches {:.1f} total {:.1f}",
        frame.primitives.size(), frame.patches.size(), to_string(frame.up_source), t.planes, t.curved,
        t.describe, t.surface, t.patches, t.total);
  }

  // Hands every occupancy_every-th accepted cloud to the occupancy thread, unless it is still
  // busy with the previous one (then this cloud is skipped: the map lags, the frames do not).
  void maybe_update_occupancy(const std_msgs::msg::Header& header, const geometry::Pose3& X_WC) {
    const int every = pipeline.params().occupancy_every;
    if (every <= 0 || (frames - 1) % std::uint64_t(every) != 0) return;
    std::lock_guard<std::mutex> lock(occupancy_mutex);
    if (occupancy_pending) {
      node.count("occupancy_skipped");
      return;
    }
    occupancy_cloud.points = cloud.points;
    occupancy_header = header;
    occupancy_X_WC = X_WC;
    occupancy_pending = true;
    occupancy_ready.notify_one();
  }
  void occupancy_loop() {
    while (true) {
      {
        std::unique_lock<std::mutex> lock(occupancy_mutex);
        occupancy_ready.wait(lock, [&] { return occupancy_pending || occupancy_stop; });
        if (occupancy_stop) return;
      }
      const auto start = std::chrono::steady_clock::now();
      try {
        occupancy.insert(occupancy_cloud, occupancy_X_WC);
        occupancy_message.header(occupancy_header);
        to_msg(occupancy, occupancy_message);
        occupancy_writer.write(occupancy_message);
        node.count("occupancy_updates");
      } catch (const std::exception& e) {
        node.report_error(std::string("occupancy update failed: ") + e.what());
      }
      node.set_counter(
          "stage_us_occupancy",
          std::uint64_t(
              std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count()));
      std::lock_guard<std::mutex> lock(occupancy_mutex);
      occupancy_pending = false;
      if (occupancy_release) {
        occupancy_cloud = cloud::Cloud{};
        occupancy_release = false;
      }
    }
  }
  void stop_occupancy() {
    {
      std::lock_guard<std::mutex> lock(occupancy_mutex);
      occupancy_stop = true;
      occupancy_ready.notify_one();
    }
    if (occupancy_thread.joinable()) occupancy_thread.join();
  }

  dds::Node& node;
  PerceptionPipeline pipeline;
  std::uint64_t frames = 0;
  OccupancyMap occupancy;
  std::mutex occupancy_mutex;
  std::condition_variable occupancy_ready;
  bool occupancy_pending = false, occupancy_stop = false, occupancy_release = false;
  cloud::Cloud occupancy_cloud;
  std_msgs::msg::Header occupancy_header;
  geometry::Pose3 occupancy_X_WC;
  std::thread occupancy_thread;
  geometry::Pose3 configured_X_WC;
  dds::TfListener tf;
  dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives_writer;
  dds::Writer<afford_msgs::msg::SurfacePatchArrayPubSubType> patches_writer;
  dds::Writer<octomap_msgs::msg::OctomapPubSubType> occupancy_writer;

  dds::NewestFirst<sensor_msgs::msg::PointCloud2> clouds;
  std::mutex mutex;  // the IMU and pose state below
  std::optional<Eigen::Vector3d> accelerometer_C;
  std::chrono::steady_clock::time_point imu_time;
  std::optional<geometry::Pose3> topic_X_WC;
  std::string topic_world_frame;

  // Worker-thread state, reused every frame.
  sensor_msgs::msg::PointCloud2 message;
  cloud::CloudMessage cloud_message;
  cloud::Cloud cloud;
  PerceptionFrame frame;
  afford_msgs::msg::PrimitiveArray primitives_message;
  afford_msgs::msg::SurfacePatchArray patches_message;
  octomap_msgs::msg::Octomap occupancy_message;
  OutsizedInputs outsized;

  // Readers last: their callbacks use everything above.
  dds::Reader<sensor_msgs::msg::PointCloud2PubSubType> points_reader;
  dds::Reader<sensor_msgs::msg::ImuPubSubType> imu_reader;
  dds::StateOwner pose_owner;
  dds::Reader<geometry_msgs::msg::PoseStampedPubSubType> pose_reader;
};

PerceptionNode::PerceptionNode(const PerceptionParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("perception", options);
  impl_ = std::make_unique<PerceptionNodeState>(*node_, params);
  node_->log().info("listening on {}; publishing {}, {}, {}", dds::ports::kCameraPoints.topic,
                    dds::ports::kPrimitives.topic, dds::ports::kPatches.topic, dds::ports::kOccupancy.topic);
}

PerceptionNode::~PerceptionNode() = default;

std::uint64_t PerceptionNode::run(std::uint64_t max_frames) {
  return dds::run_frames(*node_, stop_, max_frames, [this] {
    if (!impl_->clouds.take(impl_->message, std::chrono::milliseconds(100))) return false;
    impl_->process_one();
    return true;
  });
}

}  // namespace afford::perception
