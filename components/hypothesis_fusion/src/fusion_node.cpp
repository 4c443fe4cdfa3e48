#include "afford/hypothesis_fusion/fusion_node.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
#include "afford/dds/worker.hpp"
#include "afford/hypothesis_fusion/fusion_messages.hpp"
#include "afford/hypothesis_fusion/snapshot.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"

namespace afford::hypothesis_fusion {
namespace {

const std::vector<std::string> kInputs = {"affordances", "learned_grasps", "patches"};
constexpr std::size_t kCameraPoseHistory = 256;

const FusionNodeParams& checked(const FusionNodeParams& p) {
  require_input(!p.inputs.empty(), "inputs: give at least one of affordances, learned_grasps, patches");
  for (const auto& i : p.inputs) {
    require_input(std::find(kInputs.begin(), kInputs.end(), i) != kInputs.end(),
                  "inputs: unknown input '" + i + "' (affordances, learned_grasps or patches)");
  }
  require_input(!p.world_frame.empty(), "world_frame: must not be empty");
  require_input(p.snapshot_period > 0.0,
                "snapshot_period: " + std::to_string(p.snapshot_period) + " must be positive");
  if (!p.camera_pose.empty()) geometry::pose_from_vector(p.camera_pose, "camera_pose");
  p.fusion.validate();
  p.patch_heuristics.validate();
  return p;
}

bool uses(const FusionNodeParams& p, const std::string& input) {
  return std::find(p.inputs.begin(), p.inputs.end(), input) != p.inputs.end();
}

}  // namespace

struct FusionNodeState {
  FusionNodeState(dds::Node& node, const FusionNodeParams& p)
      : node(node),
        params(checked(p)),
        fusion(params.fusion),
        tf(node, params.tf),
        hypotheses_writer(node.participant(), dds::ports::kHypotheses) {
    if (!params.camera_pose.empty())
      static_X_WC = geometry::pose_from_vector(params.camera_pose, "camera_pose");
    restore();
    pose_reader.emplace(
        node.participant(), dds::ports::kCameraPose,
        [this](geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
          on_pose(m, info);
        },
        node.error_handler());
    if (uses(params, "affordances")) {
      affordances_reader.emplace(
          node.participant(), dds::ports::kAffordances,
          [this](afford_msgs::msg::AffordanceArray& m, const auto&) { offer(m, inbox.affordances); },
          node.error_handler());
    }
    if (uses(params, "learned_grasps")) {
      learned_reader.emplace(
          node.participant(), dds::ports::kLearnedGrasps,
          [this](afford_msgs::msg::AffordanceArray& m, const auto&) { offer(m, inbox.learned); },
          node.error_handler());
    }
    if (uses(params, "patches")) {
      patches_reader.emplace(
          node.participant(), dds::ports::kPatches,
          [this](afford_msgs::msg::SurfacePatchArray& m, const auto&) { offer(m, inbox.patches); },
          node.error_handler());
    }
  }

  // ---- DDS callbacks ----
  template <class Message>
  void offer(Message& m, std::optional<Message>& slot) {
    std::lock_guard<std::mutex> lock(inbox.mutex);
    if (slot) node.count("frames_dropped");  // fusion fell behind: the newest frame replaces it
    slot = std::move(m);
    inbox.ready.notify_one();
  }
  void on_pose(geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
    const auto X_WC = dds::decode_pose(node, m.pose(), dds::ports::kCameraPose.topic, "pose ignored");
    if (!X_WC) return;
    if (!pose_owner.admit(node, dds::ports::kCameraPose.topic, info, *pose_reader)) return;
    {
      std::lock_guard<std::mutex> lock(inbox.mutex);
      camera_poses.emplace_back(to_seconds(m.header().stamp()), *X_WC);
      if (camera_poses.size() > kCameraPoseHistory) camera_poses.pop_front();
    }
    node.count("camera_poses_received");
  }

  // The camera pose of the frame stamped `t`: the published one nearest in time, else the
  // parameter.
  std::optional<geometry::Pose3> camera_pose_at(double t) {
    std::lock_guard<std::mutex> lock(inbox.mutex);
    const std::pair<double, geometry::Pose3>* best = nullptr;
    for (const auto& entry : camera_poses) {
      if (!best || std::abs(entry.first - t) < std::abs(best->first - t)) best = &entry;
    }
    if (best) return best->second;
    return static_X_WC;
  }

  // ---- Worker ----
  // Takes the waiting frame with the oldest stamp; false when none arrives within `timeout`.
  bool take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(inbox.mutex);
    if (!inbox.ready.wait_for(lock, timeout,
                              [&] { return inbox.affordances || inbox.learned || inbox.patches; })) {
      return false;
    }
    double best = std::numeric_limits<double>::infinity();
    int which = -1;
    auto consider = [&](double t, int s) {
      if (t < best) best = t, which = s;
    };
    if (inbox.affordances) consider(to_seconds(inbox.affordances->header().stamp()), 0);
    if (inbox.learned) consider(to_seconds(inbox.learned->header().stamp()), 1);
    if (inbox.patches) consider(to_seconds(inbox.patches->header().stamp()), 2);
    stream = unsigned(which);
    if (which == 0) affordances_in = std::move(*inbox.affordances), inbox.affordances.reset();
    if (which == 1) affordances_in = std::move(*inbox.learned), inbox.learned.reset();
    if (which == 2) patches_in = std::move(*inbox.patches), inbox.patches.reset();
    return true;
  }

  static const char* topic(unsigned stream) {
    return stream == 0   ? dds::ports::kAffordances.topic
           : stream == 1 ? dds::ports::kLearnedGrasps.topic
                         : dds::ports::kPatches.topic;
  }

  // X_WF of a frame: identity in the world frame, else from /tf at the stamp, else the camera pose.
  std::optional<geometry::Pose3> frame_pose(const std_msgs::msg::Header& header,
                                            const std::optional<geometry::Pose3>& X_WC) {
    const std::string& frame_id = header.frame_id();
    if (frame_id.empty() || frame_id == params.world_frame) return geometry::Pose3();
    if (auto X =
            tf.lookup(params.world_frame, frame_id, tf::to_ns(header.stamp().sec(), header.stamp().nanosec()),
                      std::string(topic(stream)) + "'s frame; using /afford/camera/pose or camera_pose")) {
      return X;
    }
    return X_WC;
  }

  void process_one() {
    const auto start = std::chrono::steady_clock::now();
    const std_msgs::msg::Header& header = stream == 2 ? patches_in.header() : affordances_in.header();
    const double t = to_seconds(header.stamp());
    const std::optional<geometry::Pose3> X_WC = camera_pose_at(t);
    const std::optional<geometry::Pose3> X_WF = frame_pose(header, X_WC);
    if (!X_WF) {
      node.count("frames_rejected");
      node.report_error(std::string(topic(stream)) + ": frame_id '" + header.frame_id() +
                        "' is not the world frame '" + params.world_frame +
                        "' and no camera pose is known (publish /tf, /afford/camera/pose or set "
                        "camera_pose); frame not fused");
      return;
    }
    observations.clear();
    if (stream == 2) {
      patches.clear();
      dds::for_each_decoded(
          node, dds::ports::kPatches.topic, patches_in.patches(),
          [&](const auto& pm) { patches.push_back(dds::from_msg(pm)); }, "patch skipped");
      // The heuristics compare normals with up in the patches' own frame (world up seen from F).
      const Eigen::Vector3d up_F = X_WF->rotation().conjugate() * Eigen::Vector3d::UnitZ();
      observations_from_patches(patches, up_F, params.patch_heuristics,
                                afford_msgs::msg::Affordance_Constants::SOURCE_PATCH, *X_WF, observations);
    } else {
      samples.clear();
      pose_table.assign(affordances_in);
      dds::for_each_decoded(
          node, topic(stream), affordances_in.affordances(),
          [&](const auto& am) { samples.push_back(from_msg(am, pose_table)); }, "affordance skipped");
      observations_from_samples(samples, *X_WF, observations);
    }
    const FusionStats stats = fusion.step(t, observations, X_WC, stream);
    publish(header);
    save(false);
    const auto us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    node.count("frames_processed");
    node.count("observations", stats.observations);
    node.count("matched", stats.matched);
    node.count("created", stats.created);
    node.count("duplicates", stats.duplicates);
    node.count("missed", stats.missed);
    node.count("removed", stats.removed);
    node.set_counter("hypotheses", stats.hypotheses);
    node.set_counter("fuse_us", std::uint64_t(us));
    node.log().debug(
        "{}: {} observations -> {} matched, {} new, {} duplicates, {} missed, {} removed; {} hypotheses "
        "in {:.1f} ms",
        topic(stream), stats.observations, stats.matched, stats.created, stats.duplicates, stats.missed,
        stats.removed, stats.hypotheses, us / 1000.0);
  }

  // The snapshot of an earlier run, if any; published at once for the state topic's late joiners.
  void restore() {
    if (params.snapshot_file.empty() || !std::filesystem::exists(params.snapshot_file)) return;
    try {
      Snapshot s = load_snapshot(params.snapshot_file, params.fusion.ukf_alpha);
      const std::size_t n = s.hypotheses.size();
      fusion.restore(std::move(s.hypotheses), s.next_id);
      node.log().info(
          "restored {} hypotheses from {} (saved {:.1f} s ago)", n, params.snapshot_file,
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
              s.saved_at);
      node.set_counter("restored", n);
      std_msgs::msg::Header header;
      dds::set_stamp(header.stamp(), std::chrono::system_clock::now());
      publish(header);
    } catch (const InvalidInput& e) {
      node.count("snapshot_errors");
      node.report_error(std::string(e.what()) + "; starting with no hypotheses");
    }
  }

  // Saves the snapshot when `force` or snapshot_period has passed since the last save.
  void save(bool force) {
    if (params.snapshot_file.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_save < std::chrono::duration<double>(params.snapshot_period)) return;
    last_save = now;
    try {
      save_snapshot(
          fusion, params.snapshot_file,
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
      node.count("snapshots_saved");
    } catch (const InvalidInput& e) {
      node.count("snapshot_errors");
      node.report_error(e.what());
    }
  }

  void publish(const std_msgs::msg::Header& header) {
    out.header().stamp(header.stamp());
    out.header().frame_id(params.world_frame);
    out.hypotheses().clear();
    for (const auto& h : fusion.hypotheses()) {
      if (h.existence() < params.publish_min_existence) continue;
      out.hypotheses().emplace_back();
      to_msg(h, out.hypotheses().back());
    }
    hypotheses_writer.write(out);
  }

  dds::Node& node;
  FusionNodeParams params;
  dds::AffordancePoses pose_table;  // the affordance array's poses, decoded once per frame
  Fusion fusion;
  std::optional<geometry::Pose3> static_X_WC;
  dds::TfListener tf;
  dds::Writer<afford_msgs::msg::HypothesisArrayPubSubType> hypotheses_writer;

  struct Inbox {
    std::mutex mutex;  // also guards camera_poses
    std::condition_variable ready;
    std::optional<afford_msgs::msg::AffordanceArray> affordances, learned;
    std::optional<afford_msgs::msg::SurfacePatchArray> patches;
  } inbox;
  std::deque<std::pair<double, geometry::Pose3>> camera_poses;
  std::chrono::steady_clock::time_point last_save = std::chrono::steady_clock::now();

  // Worker-thread state, reused every frame.
  unsigned stream = 0;
  afford_msgs::msg::AffordanceArray affordances_in;
  afford_msgs::msg::SurfacePatchArray patches_in;
  std::vector<AffordanceSample> samples;
  std::vector<domain::SurfacePatch> patches;
  std::vector<ActionObservation> observations;
  afford_msgs::msg::HypothesisArray out;

  // Readers last: their callbacks use everything above.
  dds::StateOwner pose_owner;
  std::optional<dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> pose_reader;
  std::optional<dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType>> affordances_reader, learned_reader;
  std::optional<dds::Reader<afford_msgs::msg::SurfacePatchArrayPubSubType>> patches_reader;
};

FusionNode::FusionNode(const FusionNodeParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("hypothesis_fusion", options);
  impl_ = std::make_unique<FusionNodeState>(*node_, params);
  std::string inputs;
  for (const auto& i : params.inputs) inputs += (inputs.empty() ? "/afford/" : ", /afford/") + i;
  node_->log().info("fusing {} in frame '{}'; publishing /afford/hypotheses", inputs, params.world_frame);
}

FusionNode::~FusionNode() = default;

std::uint64_t FusionNode::run(std::uint64_t max_frames) {
  const std::uint64_t processed = dds::run_frames(*node_, stop_, max_frames, [this] {
    if (!impl_->take(std::chrono::milliseconds(100))) return false;
    impl_->process_one();
    return true;
  });
  impl_->save(true);
  node_->log().info("{} hypotheses{}", impl_->fusion.hypotheses().size(),
                    impl_->params.snapshot_file.empty() ? "" : ", saved to " + impl_->params.snapshot_file);
  return processed;
}

}  // namespace afford::hypothesis_fusion
