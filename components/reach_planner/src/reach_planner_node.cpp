#include "afford/reach_planner/reach_planner_node.hpp"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/input.hpp"
#include "afford/reach_planner/planner_messages.hpp"
#include "afford/robot/joint_state.hpp"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/ReachRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"

namespace afford::reach_planner {

namespace {

std::shared_ptr<ReachPlanner> make_planner(const ReachPlannerNodeParams& p) {
  auto planner = std::make_shared<ReachPlanner>(robot::RobotModel::from_urdf_file(p.robot.empty() ? robot::default_robot_path() : p.robot),
                                                p.planner);
  require_input(p.joint_names.size() == p.joint_positions.size(),
                "joint_names and joint_positions: " + std::to_string(p.joint_names.size()) + " names but " +
                    std::to_string(p.joint_positions.size()) + " positions");
  Eigen::VectorXd q = planner->current_configuration();
  for (std::size_t k = 0; k < p.joint_names.size(); ++k) q(planner->model().joint_index(p.joint_names[k])) = p.joint_positions[k];
  planner->set_current_configuration(q);
  return planner;
}

}  // namespace

struct ReachPlannerNodeState {
  ReachPlannerNodeState(dds::Node& node, const ReachPlannerNodeParams& p)
      : node(node),
        params(p),
        planner(make_planner(p)),
        X_WB(geometry::pose_from_vector(p.base_pose, "base_pose")),
        writer(node.participant(), "/afford/reach_plan", "command") {
    require_input(p.scene_wait >= 0.0, "scene_wait must not be negative");
    require_input(std::isfinite(p.joint_state_max_age) && p.joint_state_max_age > 0.0,
                  "joint_state_max_age must be positive");
    if (!p.joint_states_topic.empty()) {
      joint_state_reader.emplace(node.participant(), p.joint_states_topic, "sensor_stream",
                                 [this](sensor_msgs::msg::JointState& m, const auto&) { on_joint_state(m); },
                                 node.error_handler());
    }
    pose_reader.emplace(node.participant(), "/afford/robot/base_pose", "state", dds::store_base_pose(node, mutex, X_WB, &pose_owner, [this](const dds::StateOwner::Handle& h) { return pose_reader->writer_matched(h); }),
                        node.error_handler());
    primitives_reader.emplace(node.participant(), "/afford/primitives", "state",
                              [this](afford_msgs::msg::PrimitiveArray& m, const auto&) { on_primitives(m); },
                              node.error_handler());
    if (p.use_occupancy) {
      occupancy_reader.emplace(node.participant(), "/afford/occupancy", "state",
                               [this](octomap_msgs::msg::Octomap& m, const auto&) { on_occupancy(m); },
                               node.error_handler());
    }
    request_reader.emplace(node.participant(), "/afford/reach_request", "command",
                           dds::enqueue_into(mutex, requests, ready), node.error_handler());
  }

  bool in_world(const std::string& frame, const std::string& topic) {
    if (frame.empty() || frame == params.world_frame) return true;
    node.count("bad_inputs");
    node.report_error(topic + ": frame_id '" + printable(frame, 64) + "' is not the world frame '" + params.world_frame +
                      "'; ignored");
    return false;
  }

  void on_primitives(const afford_msgs::msg::PrimitiveArray& m) {
    if (!in_world(m.header().frame_id(), "/afford/primitives")) return;
    std::vector<ObstaclePrimitive> decoded;
    for (const auto& p : m.primitives()) {
      try {
        ObstaclePrimitive obstacle = from_msg(p);
        ObstacleScene check({obstacle}, params.planner.environment);  // its shape builds
        decoded.push_back(std::move(obstacle));
      } catch (const InvalidInput& e) {
        node.count("bad_inputs");
        node.report_error(std::string("/afford/primitives: ") + e.what() + "; primitive left out");
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    primitives = std::move(decoded);
    have_primitives = true;
    scene.reset();
    node.count("scenes");
    ready.notify_one();
  }

  void on_occupancy(const octomap_msgs::msg::Octomap& m) {
    if (!in_world(m.header().frame_id(), "/afford/occupancy")) return;
    try {
      ObstacleScene check({}, params.planner.environment);
      check.set_occupancy(m.id(), m.resolution(), m.data());
    } catch (const InvalidInput& e) {
      node.count("bad_inputs");
      node.report_error(std::string("/afford/occupancy: ") + e.what() + "; keeping the last occupancy");
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    occupancy = m;
    scene.reset();
    node.count("occupancy_updates");
  }

  // Joint positions by name, merged over messages (robot::JointPositions says what is refused).
  void on_joint_state(const sensor_msgs::msg::JointState& m) {
    std::unique_lock<std::mutex> lock(mutex);
    const std::string why = joints.update(m.name(), m.position(), std::chrono::steady_clock::now());
    lock.unlock();
    if (!why.empty()) {
      node.count("bad_inputs");
      node.report_error(params.joint_states_topic + ": " + why + "; joint state ignored");
      return;
    }
    node.count("joint_states");
  }

  // The configuration a request starts from: the joint states' once any arrived. Throws
  // InvalidInput naming the joints without a position, or stale ones and their age.
  Eigen::VectorXd start_configuration() const {
    return joints.configuration(planner->current_configuration(), std::chrono::steady_clock::now(),
                                params.joint_state_max_age, params.joint_states_topic);
  }

  // The scene of the latest primitives and occupancy (built when either changed).
  std::shared_ptr<const ObstacleScene> current_scene() {
    if (!scene) {
      auto s = std::make_shared<ObstacleScene>(primitives, params.planner.environment);
      if (occupancy) s->set_occupancy(occupancy->id(), occupancy->resolution(), occupancy->data());
      scene = s;
    }
    return scene;
  }

  bool step() {
    std::unique_lock<std::mutex> lock(mutex);
    if (!ready.wait_for(lock, std::chrono::milliseconds(100), [&] { return !requests.empty(); })) return false;
    afford_msgs::msg::ReachRequest request = std::move(requests.front());
    requests.pop_front();
    node.count("requests");
    if (!is_request_id(request.request_id())) {
      node.count("bad_inputs");
      lock.unlock();
      node.report_error("reach request with request_id '" + printable(request.request_id(), 32) + "' (" +
                        std::to_string(request.request_id().size()) +
                        " bytes; at most 256, no control characters): dropped unanswered");
      return true;
    }
    if (!have_primitives) {
      ready.wait_for(lock, std::chrono::duration<double>(params.scene_wait), [&] { return have_primitives; });
    }
    const bool scene_known = have_primitives;
    std::shared_ptr<const ObstacleScene> s = scene_known ? current_scene() : nullptr;
    const Eigen::Isometry3d base = X_WB.isometry();
    std::optional<Eigen::VectorXd> start;
    std::string start_error;
    try {
      start = start_configuration();
    } catch (const InvalidInput& e) {
      start_error = e.what();
    }
    lock.unlock();

    afford_msgs::msg::ReachPlan plan;
    plan.header().frame_id(params.world_frame);
    plan.header().stamp(request.header().stamp());  // the data's time: the camera frame planned on
    ReachResult result;
    if (!request.header().frame_id().empty() && request.header().frame_id() != params.world_frame) {
      result.status = PlanStatus::InvalidRequest;
      result.reason =
          "frame_id '" + printable(request.header().frame_id(), 64) + "' is not the world frame '" + params.world_frame + "'";
    } else if (!scene_known) {
      result.status = PlanStatus::PlanningFailed;
      result.reason = "no scene: nothing arrived on /afford/primitives within " + std::to_string(params.scene_wait) +
                      " s, and planning blind could hit anything";
    } else if (!start) {
      result.status = PlanStatus::InvalidRequest;
      result.reason = "no start configuration: " + start_error;
    } else {
      try {
        planner->set_current_configuration(*start);
        result = planner->plan(from_msg(request), *s, base);
      } catch (const InvalidInput& e) {
        result.status = PlanStatus::InvalidRequest;
        result.reason = e.what();
      }
    }
    if (result.status == PlanStatus::InvalidRequest) node.count("bad_inputs");
    to_msg(result, request.request_id(), plan);
    writer.write(plan);
    node.count(result.status == PlanStatus::Success ? "plans_succeeded" : "plans_failed");
    node.set_counter("plan_ms", static_cast<std::uint64_t>(result.planning_time * 1000.0));
    if (result.status == PlanStatus::Success) {
      node.log().info("request '{}': {} waypoints over {} joints, {:.2f} s long, planned in {:.1f} ms ({})",
                      request.request_id(), result.trajectory.positions.size(), result.joint_names.size(),
                      result.trajectory.duration(), result.planning_time * 1000.0, result.planner);
    } else {
      node.log().warn("request '{}': {}: {}", request.request_id(), to_string(result.status), result.reason);
    }
    return true;
  }

  dds::Node& node;
  ReachPlannerNodeParams params;
  std::shared_ptr<ReachPlanner> planner;
  geometry::Pose3 X_WB;
  dds::Writer<afford_msgs::msg::ReachPlanPubSubType> writer;

  std::mutex mutex;
  std::condition_variable ready;
  std::deque<afford_msgs::msg::ReachRequest> requests;
  std::vector<ObstaclePrimitive> primitives;
  bool have_primitives = false;
  std::optional<octomap_msgs::msg::Octomap> occupancy;
  std::shared_ptr<const ObstacleScene> scene;
  robot::JointPositions joints{planner->model()};

  dds::StateOwner pose_owner;
  std::optional<dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> pose_reader;
  std::optional<dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType>> primitives_reader;
  std::optional<dds::Reader<octomap_msgs::msg::OctomapPubSubType>> occupancy_reader;
  std::optional<dds::Reader<afford_msgs::msg::ReachRequestPubSubType>> request_reader;
  std::optional<dds::Reader<sensor_msgs::msg::JointStatePubSubType>> joint_state_reader;
};

ReachPlannerNode::ReachPlannerNode(const ReachPlannerNodeParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("reach_planner", options);
  impl_ = std::make_unique<ReachPlannerNodeState>(*node_, params);
  node_->log().info("robot '{}'; planning /afford/reach_request with {} ({} s budget) against /afford/primitives{}; {}",
                    impl_->planner->model().name(), params.planner.planner, params.planner.planning_time,
                    params.use_occupancy ? " and /afford/occupancy" : "",
                    params.joint_states_topic.empty()
                        ? std::string("plans start from the configured joint state")
                        : "plans start from " + params.joint_states_topic + " once it speaks (positions at most " +
                              std::to_string(params.joint_state_max_age).substr(0, 4) + " s old)");
}

ReachPlannerNode::~ReachPlannerNode() = default;

std::uint64_t ReachPlannerNode::run(std::uint64_t max_requests) {
  return dds::run_frames(*node_, stop_, max_requests, [this] { return impl_->step(); });
}

}  // namespace afford::reach_planner
