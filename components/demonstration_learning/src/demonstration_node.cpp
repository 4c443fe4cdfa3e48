#include "afford/demonstration_learning/demonstration_node.hpp"

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <optional>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
#include "afford/dds/worker.hpp"
#include "afford/demonstration_learning/segments.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/GraspDemonstrationPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"

namespace afford::demonstration_learning {

// ---------------------------------------------------------------------------------------------
struct LearnedGraspNodeState {
  LearnedGraspNodeState(dds::Node& node, const LearnedGraspParams& p)
      : node(node),
        params(p),
        model(Model::load(p.model)),
        rng(p.seed),
        writer(node.participant(), dds::ports::kLearnedGrasps),
        tf(node, p.tf) {
    require_input(p.candidates >= 1 && p.candidates <= 1000, "candidates must be in [1, 1000]");
    require_input(p.focal > 0, "focal must be positive");
    require_input(!p.label.empty(), "label must not be empty");
    if (!p.camera_pose.empty()) static_X_WC = geometry::pose_from_vector(p.camera_pose, "camera_pose");
    pose_reader.emplace(
        node.participant(), dds::ports::kCameraPose,
        [this](geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
          const auto X =
              dds::decode_pose(this->node, m.pose(), dds::ports::kCameraPose.topic, "pose ignored");
          if (!X) return;
          if (!pose_owner.admit(this->node, dds::ports::kCameraPose.topic, info, *pose_reader)) return;
          std::lock_guard<std::mutex> lock(mutex);
          topic_X_WC = *X;
        },
        node.error_handler());
    primitives_reader.emplace(
        node.participant(), dds::ports::kPrimitives,
        [this](afford_msgs::msg::PrimitiveArray& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex);
          if (incoming) this->node.count("frames_dropped");
          incoming = std::move(m);
          ready.notify_one();
        },
        node.error_handler());
  }

  bool take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex);
    if (!ready.wait_for(lock, timeout, [&] { return incoming.has_value(); })) return false;
    current = std::move(*incoming);
    incoming.reset();
    const auto& stamp = current.header().stamp();
    const auto from_tf =
        tf.lookup(params.world_frame, params.camera_frame, tf::to_ns(stamp.sec(), stamp.nanosec()),
                  "camera pose of the blob features; using /afford/camera/pose or camera_pose");
    X_WC = from_tf ? from_tf : topic_X_WC ? topic_X_WC : static_X_WC;
    return true;
  }

  void process() {
    const auto start = std::chrono::steady_clock::now();
    if (!dds::in_world_frame(node, current.header().frame_id(), params.world_frame,
                             dds::ports::kPrimitives.topic, "frames_rejected", "frame not used")) {
      return;
    }
    if (!X_WC) {
      node.count("frames_rejected");
      node.report_error(
          "no camera pose (publish /tf, /afford/camera/pose or set camera_pose): the blob features need it; "
          "frame not used");
      return;
    }
    out.header() = current.header();
    out.header().frame_id(params.world_frame);
    out.embodiment("learned");
    out.poses().clear();
    out.affordances().clear();
    std::uint64_t objects = 0;
    for (const auto& p : current.primitives()) {
      ObjectSegment s;
      s.id = p.id();
      double area = 0.0;
      try {
        const domain::Primitive primitive = dds::from_msg(p);
        s.X_WP = primitive.pose;
        s.extents = primitive.extents;
        area = primitive.area;
      } catch (const InvalidInput& e) {
        dds::reject_input(node, dds::ports::kPrimitives.topic, e.what(), "skipped");
        continue;
      }
      if (!is_object(s.extents, area, params.max_object_area, params.max_object_extent)) continue;
      Eigen::Matrix2d blob;
      try {
        blob = segment_blob(s, *X_WC, params.focal);
        require_input(blob.determinant() > 0, "its image has no area");
      } catch (const InvalidInput& e) {
        dds::reject_input(node, dds::ports::kPrimitives.topic,
                          fmt::format("primitive {}: {}", p.id(), e.what()), "skipped");
        continue;
      }
      ++objects;
      const geometry::Pose3 X_WO = object_frame(s, *X_WC);
      for (const auto& c : model.propose(blob, params.candidates, rng, params.average_prior)) {
        afford_msgs::msg::Affordance a;
        a.label(params.label);
        a.source(afford_msgs::msg::Affordance_Constants::SOURCE_LEARNED);
        a.primitive_ids().push_back(s.id);
        a.pose_indices().push_back(
            static_cast<std::uint32_t>(out.poses().size()));  // each candidate its own pose
        out.poses().emplace_back();
        dds::to_msg(X_WO * geometry::Pose3(c.orientation, c.position), out.poses().back());
        a.certainty(model.affordance_posterior(blob, static_cast<std::size_t>(c.sample),
                                               params.average_prior)[c.affordance]);
        out.affordances().push_back(a);
      }
    }
    writer.write(out);
    node.count("frames_processed");
    node.set_counter("objects", objects);
    node.set_counter("candidates", out.affordances().size());
    node.set_counter(
        "predict_us",
        static_cast<std::uint64_t>(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count()));
  }

  dds::Node& node;
  LearnedGraspParams params;
  Model model;
  std::mt19937_64 rng;
  dds::Writer<afford_msgs::msg::AffordanceArrayPubSubType> writer;
  dds::TfListener tf;
  std::optional<geometry::Pose3> static_X_WC, topic_X_WC, X_WC;
  std::mutex mutex;
  std::condition_variable ready;
  std::optional<afford_msgs::msg::PrimitiveArray> incoming;
  afford_msgs::msg::PrimitiveArray current;
  afford_msgs::msg::AffordanceArray out;
  dds::StateOwner pose_owner;
  std::optional<dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> pose_reader;
  std::optional<dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType>> primitives_reader;
};

LearnedGraspNode::LearnedGraspNode(const LearnedGraspParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("demonstration_learning", options);
  impl_ = std::make_unique<LearnedGraspNodeState>(*node_, params);
  node_->log().info(
      "model {} ({} affordances with data, {} samples); {} candidates per object on /afford/learned_grasps",
      params.model,
      [&] {
        int used = 0;
        for (const auto& a : impl_->model.samples().back().affordances) used += a.count > 0;
        return used;
      }(),
      impl_->model.samples().size(), params.candidates);
}

LearnedGraspNode::~LearnedGraspNode() = default;

std::uint64_t LearnedGraspNode::run(std::uint64_t max_frames) {
  return dds::run_frames(*node_, stop_, max_frames, [this] {
    if (!impl_->take(std::chrono::milliseconds(100))) return false;
    impl_->process();
    return true;
  });
}

// ---------------------------------------------------------------------------------------------
struct DemonstrationRecorderState {
  DemonstrationRecorderState(dds::Node& node, const std::string& path)
      : node(node), path(path), file(path, std::ios::app) {
    require_input(file.good(), "cannot open demonstration file '" + path + "' for appending");
    reader.emplace(
        node.participant(), dds::ports::kGraspDemonstrations,
        [this](afford_msgs::msg::GraspDemonstration& m, const auto&) { on_demonstration(m); },
        node.error_handler());
  }

  void on_demonstration(const afford_msgs::msg::GraspDemonstration& m) {
    Demonstration d;
    d.object_id = m.object_id();
    const auto& b = m.blob_moments();
    d.blob << b[0], b[1], b[2], b[3];
    d.centroid = Eigen::Vector3d(m.object_centroid().x(), m.object_centroid().y(), m.object_centroid().z());
    d.hand_position = Eigen::Vector3d(m.hand_position().x(), m.hand_position().y(), m.hand_position().z());
    d.hand_orientation = Eigen::Quaterniond(m.hand_orientation().w(), m.hand_orientation().x(),
                                            m.hand_orientation().y(), m.hand_orientation().z());
    try {
      validate(d, "/afford/grasp_demonstrations: demonstration of '" + m.object_id() + "'");
    } catch (const InvalidInput& e) {
      node.count("bad_inputs");
      node.report_error(std::string(e.what()) + "; not recorded");
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    file << format_demonstration(d) << "\n";
    file.flush();
    if (!file.good()) {
      node.report_error("writing '" + path + "' failed (disk full?)");
      return;
    }
    ++recorded;
    node.count("demonstrations_recorded");
    ready.notify_one();
  }

  dds::Node& node;
  std::string path;
  std::ofstream file;
  std::mutex mutex;
  std::condition_variable ready;
  std::uint64_t recorded = 0, reported = 0;
  std::optional<dds::Reader<afford_msgs::msg::GraspDemonstrationPubSubType>> reader;
};

DemonstrationRecorder::DemonstrationRecorder(const std::string& path, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("demonstration_recorder", options);
  impl_ = std::make_unique<DemonstrationRecorderState>(*node_, path);
  node_->log().info("recording /afford/grasp_demonstrations into {}", path);
}

DemonstrationRecorder::~DemonstrationRecorder() = default;

std::uint64_t DemonstrationRecorder::run(std::uint64_t max_demonstrations) {
  // One "frame" per recorded demonstration.
  return dds::run_frames(*node_, stop_, max_demonstrations, [this] {
    std::unique_lock<std::mutex> lock(impl_->mutex);
    if (!impl_->ready.wait_for(lock, std::chrono::milliseconds(100),
                               [&] { return impl_->recorded > impl_->reported; }))
      return false;
    ++impl_->reported;
    return true;
  });
}

}  // namespace afford::demonstration_learning
