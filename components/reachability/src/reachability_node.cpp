#include "afford/reachability/reachability_node.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
#include "afford/dds/worker.hpp"
#include "afford/reachability/reachability_messages.hpp"
#include "afford/robot/robot_model.hpp"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

namespace afford::reachability {

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// Loads every configured map, checked against the robot and its end-effector name.
std::vector<EndEffectorMap> load_maps(const ReachabilityNodeParams& p, const robot::RobotModel& model,
                                      spdlog::logger& log) {
  std::vector<EndEffectorMap> maps;
  const std::pair<const char*, const EndEffectorMapParams*> entries[] = {{"left_hand", &p.left_hand},
                                                                         {"right_hand", &p.right_hand},
                                                                         {"left_foot", &p.left_foot},
                                                                         {"right_foot", &p.right_foot}};
  for (const auto& [name, e] : entries) {
    if (e->map.empty()) continue;
    auto map = std::make_shared<StabilityMap>(StabilityMap::load(e->map));
    require_compatible(map->header(), model.description_hash(), model.name(), name, e->map);
    log.info("{}: map {} ({} samples, {} valid; {} of {} voxels reached) scores {}", name, e->map,
             map->header().samples, map->header().valid_samples, map->filled_voxels(),
             map->stability_cells().size() / map->header().orientation_count(), join(e->labels));
    maps.push_back({name, map, e->labels});
  }
  require_input(!maps.empty(),
                "reachability: no stability map configured (left_hand.map, right_hand.map, ...); "
                "build them with `afford_reachability build-map`");
  return maps;
}

}  // namespace

struct ReachabilityNodeState {
  ReachabilityNodeState(dds::Node& node, const ReachabilityNodeParams& p)
      : node(node),
        params(p),
        model(robot::RobotModel::from_urdf_file(p.robot.empty() ? robot::default_robot_path() : p.robot)),
        scorer(load_maps(p, *model, node.log()), p.reachability),
        X_WB(geometry::pose_from_vector(p.base_pose, "base_pose")),
        tf(node, p.tf),
        writer(node.participant(), dds::ports::kReachable) {
    require_input(!p.world_frame.empty(), "world_frame: must not be empty");
    if (p.markers) {
      markers_writer.emplace(node.participant(), dds::ports::kReachabilityMarkers);
      for (const auto& m : scorer.maps()) voxels.push_back(projected_voxels(*m.map, p.marker_min_value));
      publish_markers();
    }
    pose_reader.emplace(
        node.participant(), dds::ports::kBasePose,
        [this](geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
          on_base_pose(m, info);
        },
        node.error_handler());
    hypotheses_reader.emplace(
        node.participant(), dds::ports::kHypotheses,
        [this](afford_msgs::msg::HypothesisArray& m, const auto&) { on_hypotheses(m); },
        node.error_handler());
  }

  void on_hypotheses(afford_msgs::msg::HypothesisArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (incoming) node.count("frames_dropped");  // scoring fell behind: the newest replaces it
    incoming = std::move(m);
    ready.notify_one();
  }

  void on_base_pose(geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
    const auto pose =
        dds::decode_pose(node, m.pose(), dds::ports::kBasePose.topic, "pose ignored, keeping the last one");
    if (!pose) return;
    if (!pose_owner.admit(node, dds::ports::kBasePose.topic, info, *pose_reader)) return;
    std::lock_guard<std::mutex> lock(mutex);
    new_base_pose = pose;
    ready.notify_one();
  }

  void publish_markers() {
    if (!markers_writer) return;
    visualization_msgs::msg::MarkerArray array;
    for (std::size_t i = 0; i < scorer.maps().size(); ++i) {
      array.markers().emplace_back();
      to_marker(voxels[i], scorer.maps()[i].map->header().position_resolution, scorer.maps()[i].name,
                static_cast<int>(i), X_WB, params.world_frame, array.markers().back());
    }
    markers_writer->write(array);
  }

  // Whether the base moved enough for the reachable set to change (the maps' cells are 5 cm).
  static bool moved(const geometry::Pose3& a, const geometry::Pose3& b) {
    return (a.translation() - b.translation()).norm() > 0.005 ||
           a.rotation().angularDistance(b.rotation()) > 0.005;
  }

  // Waits for new hypotheses or a new base pose; false on timeout.
  bool take(std::chrono::milliseconds timeout) {
    // /tf first: while it gives X_WB, the pose topic's updates are not used.
    const auto from_tf = tf.lookup(params.world_frame, params.base_frame, 0,
                                   "base pose X_WB; using /afford/robot/base_pose or base_pose");
    std::unique_lock<std::mutex> lock(mutex);
    if (from_tf) new_base_pose = moved(*from_tf, X_WB) ? from_tf : std::nullopt;
    if (!ready.wait_for(lock, timeout, [&] { return incoming.has_value() || new_base_pose.has_value(); }))
      return false;
    const bool base_changed = new_base_pose.has_value();
    if (new_base_pose) {
      X_WB = *new_base_pose;
      new_base_pose.reset();
      node.count("base_pose_updates");
      lock.unlock();
      publish_markers();
      lock.lock();
    }
    if (incoming) {
      if (!dds::in_world_frame(node, incoming->header().frame_id(), params.world_frame,
                               dds::ports::kHypotheses.topic, "frames_rejected", "frame not scored")) {
        incoming.reset();
        return base_changed && have_hypotheses;
      }
      current = std::move(*incoming);
      incoming.reset();
      have_hypotheses = true;
      lock.unlock();
      decode();
    }
    return have_hypotheses;
  }

  // Once per received frame; re-scoring for a new base pose reuses the candidates.
  void decode() {
    candidates.clear();
    kept.clear();
    std::size_t i = 0;
    dds::for_each_decoded(
        node, dds::ports::kHypotheses.topic, current.hypotheses(),
        [&](const auto& h) {
          const std::size_t index = i++;
          candidates.push_back(candidate_of(dds::from_msg(h)));
          kept.push_back(index);
        },
        "hypothesis skipped");
  }

  void score_and_publish() {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<ScoredCandidate> scored = scorer.score(candidates, X_WB);
    out.header() = current.header();
    out.header().frame_id(params.world_frame);
    out.hypotheses().clear();
    std::uint64_t reachable = 0, hotspots = 0;
    for (std::size_t k = 0; k < scored.size(); ++k) {
      reachable += scored[k].reachable;
      hotspots += scored[k].hotspot;
      if (!scored[k].reachable && !params.publish_unreachable) continue;
      out.hypotheses().push_back(current.hypotheses()[kept[k]]);
      annotate(scored[k], out.hypotheses().back());
    }
    writer.write(out);
    const auto us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    node.count("frames_processed");
    node.set_counter("hypotheses", candidates.size());
    node.set_counter("reachable", reachable);
    node.set_counter("hotspots", hotspots);
    node.set_counter("score_us", static_cast<std::uint64_t>(us));
    node.log().debug("{} hypotheses -> {} reachable, {} hotspots in {:.2f} ms", candidates.size(), reachable,
                     hotspots, us / 1000.0);
  }

  dds::Node& node;
  ReachabilityNodeParams params;
  std::shared_ptr<const robot::RobotModel> model;
  ReachabilityScorer scorer;
  geometry::Pose3 X_WB;
  dds::TfListener tf;
  dds::Writer<afford_msgs::msg::HypothesisArrayPubSubType> writer;
  std::optional<dds::Writer<visualization_msgs::msg::MarkerArrayPubSubType>> markers_writer;
  std::vector<std::vector<ProjectedVoxel>> voxels;

  std::mutex mutex;
  std::condition_variable ready;
  std::optional<afford_msgs::msg::HypothesisArray> incoming;
  std::optional<geometry::Pose3> new_base_pose;

  // Worker-thread state.
  bool have_hypotheses = false;
  afford_msgs::msg::HypothesisArray current, out;
  std::vector<Candidate> candidates;
  std::vector<std::size_t> kept;

  dds::StateOwner pose_owner;
  std::optional<dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> pose_reader;
  std::optional<dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType>> hypotheses_reader;
};

ReachabilityNode::ReachabilityNode(const ReachabilityNodeParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("reachability", options);
  impl_ = std::make_unique<ReachabilityNodeState>(*node_, params);
  node_->log().info(
      "robot '{}' ({}); scoring /afford/hypotheses at base pose {}; publishing /afford/reachable",
      impl_->model->name(), impl_->model->source(), [&] {
        std::string s;
        for (double v : params.base_pose) s += (s.empty() ? "" : " ") + std::to_string(v);
        return s;
      }());
}

ReachabilityNode::~ReachabilityNode() = default;

std::uint64_t ReachabilityNode::run(std::uint64_t max_frames) {
  return dds::run_frames(*node_, stop_, max_frames, [this] {
    if (!impl_->take(std::chrono::milliseconds(100))) return false;
    impl_->score_and_publish();
    return true;
  });
}

}  // namespace afford::reachability
