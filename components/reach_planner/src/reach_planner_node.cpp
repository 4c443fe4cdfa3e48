#include "afford/reach_planner/reach_planner_node.hpp"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/action.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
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
  auto planner = std::make_shared<ReachPlanner>(
      robot::RobotModel::from_urdf_file(p.robot.empty() ? robot::default_robot_path() : p.robot), p.planner);
  planner->set_current_configuration(robot::with_positions(planner->model(), planner->current_configuration(),
                                                           {p.joint_names, p.joint_positions},
                                                           "joint_names and joint_positions"));
  return planner;
}

namespace C = afford_msgs::msg::ReachPlan_Constants;

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

// Sends successful plans to the robot's FollowJointTrajectory controller, one goal at a time on
// its own thread, and publishes each plan again with what became of it.
class PlanExecutor {
 public:
  using Action = dds::FollowJointTrajectoryAction;
  using Clock = std::chrono::steady_clock;

  PlanExecutor(dds::Node& node, const ReachPlannerNodeParams& p,
               dds::Writer<afford_msgs::msg::ReachPlanPubSubType>& writer)
      : node_(node),
        params_(p),
        writer_(writer),
        client_(node.participant(), p.controller_action),
        thread_([this] { loop(); }) {}
  ~PlanExecutor() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    ready_.notify_all();
    thread_.join();
  }

  // Queues `plan` (a successful one, published with execution SENT); a plan still waiting is
  // replaced, and published as CANCELED.
  void execute(const afford_msgs::msg::ReachPlan& plan) {
    std::optional<afford_msgs::msg::ReachPlan> replaced;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (next_) replaced = std::move(next_);
      next_ = plan;
    }
    ready_.notify_all();
    if (replaced)
      finish(*replaced, C::EXECUTION_CANCELED,
             "superseded by plan '" + plan.request_id() + "' before it was sent", 0.0);
  }

 private:
  void loop() {
    while (true) {
      afford_msgs::msg::ReachPlan plan;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return stop_ || next_.has_value(); });
        if (stop_) return;
        plan = std::move(*next_);
        next_.reset();
      }
      run(plan);
    }
  }

  void run(afford_msgs::msg::ReachPlan& plan) {
    const auto started = Clock::now();
    const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - started).count(); };
    const auto wait =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(params_.controller_wait));
    const std::string& action = params_.controller_action;
    while (!client_.server_ready() && Clock::now() - started < wait && !stopping()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!client_.server_ready()) {
      return finish(plan, C::EXECUTION_NO_CONTROLLER,
                    "no FollowJointTrajectory server on " + action + " within " +
                        seconds_text(params_.controller_wait) +
                        " (is the controller running, on this domain?)",
                    elapsed());
    }
    Action::Goal goal;
    goal.trajectory(plan.trajectory());
    // A zero stamp: start now (joint_trajectory_controller's reading of the header).
    goal.trajectory().header().stamp(builtin_interfaces::msg::Time());
    const dds::GoalId id = dds::random_goal_id();
    const auto answer = client_.send_goal(id, goal, Clock::now() + wait);
    if (!answer) {
      return finish(plan, C::EXECUTION_NO_CONTROLLER,
                    action + " did not answer the goal within " + seconds_text(params_.controller_wait),
                    elapsed());
    }
    if (!answer->accepted) {
      return finish(
          plan, C::EXECUTION_REJECTED,
          action +
              " rejected the goal (joints it does not own, or a first point away from where the robot "
              "stands; the controller's log says which)",
          elapsed());
    }
    const auto& points = plan.trajectory().points();
    const double duration = points.empty() ? 0.0
                                           : points.back().time_from_start().sec() +
                                                 1e-9 * points.back().time_from_start().nanosec();
    node_.log().info("request '{}': executing on {} (goal {}, {:.2f} s)", plan.request_id(), action,
                     dds::to_string(id), duration);
    const double budget = duration + params_.execution_margin;
    const auto outcome = client_.get_result(id, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                                   std::chrono::duration<double>(budget)));
    if (!outcome) {
      const auto cancel = client_.cancel_goal(id, Clock::now() + wait);
      return finish(plan, C::EXECUTION_TIMED_OUT,
                    "no result from " + action + " within " + seconds_text(budget) +
                        " (the trajectory takes " + seconds_text(duration) + "); " +
                        (cancel ? "goal canceled" : "the cancel request went unanswered"),
                    elapsed());
    }
    const std::string code = dds::follow_joint_trajectory_error(outcome->result.error_code());
    const std::string text =
        outcome->result.error_string().empty() ? code : code + ": " + outcome->result.error_string();
    switch (outcome->status) {
      case dds::GoalStatus::Succeeded:
        if (outcome->result.error_code() ==
            control_msgs::action::FollowJointTrajectory_Result_Constants::SUCCESSFUL) {
          return finish(plan, C::EXECUTION_SUCCEEDED, "", elapsed());
        }
        return finish(plan, C::EXECUTION_ABORTED, "the controller ended the goal with " + text, elapsed());
      case dds::GoalStatus::Canceled:
        return finish(plan, C::EXECUTION_CANCELED, "the controller canceled the goal (" + text + ")",
                      elapsed());
      case dds::GoalStatus::Aborted:
        return finish(plan, C::EXECUTION_ABORTED, "the controller aborted the goal (" + text + ")",
                      elapsed());
      default:
        return finish(
            plan, C::EXECUTION_ABORTED,
            std::string("the controller answered get_result with status ") + dds::to_string(outcome->status),
            elapsed());
    }
  }

  void finish(afford_msgs::msg::ReachPlan plan, std::uint8_t execution, const std::string& reason,
              double seconds) {
    plan.execution(execution);
    plan.execution_reason(reason);
    plan.execution_time(seconds);
    writer_.write(plan);
    if (execution == C::EXECUTION_SUCCEEDED) {
      node_.count("executions_succeeded");
      node_.log().info("request '{}': executed in {:.2f} s", plan.request_id(), seconds);
    } else {
      node_.count("executions_failed");
      node_.report_error("request '" + printable(plan.request_id(), 64) + "': not executed: " + reason);
    }
  }

  bool stopping() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stop_;
  }

  dds::Node& node_;
  const ReachPlannerNodeParams& params_;
  dds::Writer<afford_msgs::msg::ReachPlanPubSubType>& writer_;
  dds::ActionClient<Action> client_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<afford_msgs::msg::ReachPlan> next_;
  bool stop_ = false;
  std::thread thread_;  // last: it uses everything above
};

}  // namespace

struct ReachPlannerNodeState {
  ReachPlannerNodeState(dds::Node& node, const ReachPlannerNodeParams& p)
      : node(node),
        params(p),
        planner(make_planner(p)),
        X_WB(geometry::pose_from_vector(p.base_pose, "base_pose")),
        writer(node.participant(), dds::ports::kReachPlan),
        tf(node, p.tf) {
    require_input(p.scene_wait >= 0.0, "scene_wait must not be negative");
    require_input(std::isfinite(p.joint_state_max_age) && p.joint_state_max_age > 0.0,
                  "joint_state_max_age must be positive");
    if (!p.joint_states_topic.empty()) {
      joint_state_reader.emplace(
          node.participant(), p.joint_states_topic, "sensor_stream",
          [this](sensor_msgs::msg::JointState& m, const auto&) { on_joint_state(m); }, node.error_handler());
    }
    pose_reader.emplace(node.participant(), dds::ports::kBasePose,
                        dds::store_base_pose(node, mutex, X_WB, &pose_owner,
                                             [this](const dds::StateOwner::Handle& h) {
                                               return pose_reader->writer_matched(h);
                                             }),
                        node.error_handler());
    primitives_reader.emplace(
        node.participant(), dds::ports::kPrimitives,
        [this](afford_msgs::msg::PrimitiveArray& m, const auto&) { on_primitives(m); }, node.error_handler());
    if (p.use_occupancy) {
      occupancy_reader.emplace(
          node.participant(), dds::ports::kOccupancy,
          [this](octomap_msgs::msg::Octomap& m, const auto&) { on_occupancy(m); }, node.error_handler());
    }
    require_input(std::isfinite(p.controller_wait) && p.controller_wait > 0.0,
                  "controller_wait must be positive");
    require_input(std::isfinite(p.execution_margin) && p.execution_margin >= 0.0,
                  "execution_margin must not be negative");
    if (!p.controller_action.empty()) executor.emplace(node, params, writer);
    request_reader.emplace(node.participant(), dds::ports::kReachRequest,
                           dds::enqueue_into(mutex, requests, ready), node.error_handler());
  }

  bool in_world(const std::string& frame, const std::string& topic) {
    return dds::in_world_frame(node, frame, params.world_frame, topic, "bad_inputs", "ignored");
  }

  void on_primitives(const afford_msgs::msg::PrimitiveArray& m) {
    if (!in_world(m.header().frame_id(), dds::ports::kPrimitives.topic)) return;
    std::vector<ObstaclePrimitive> decoded;
    dds::for_each_decoded(
        node, dds::ports::kPrimitives.topic, m.primitives(),
        [&](const auto& p) {
          ObstaclePrimitive obstacle = to_obstacle(dds::from_msg(p));
          ObstacleScene check({obstacle}, params.planner.environment);  // its shape builds
          decoded.push_back(std::move(obstacle));
        },
        "primitive left out");
    std::lock_guard<std::mutex> lock(mutex);
    primitives = std::move(decoded);
    have_primitives = true;
    scene.reset();
    node.count("scenes");
    ready.notify_one();
  }

  void on_occupancy(const octomap_msgs::msg::Octomap& m) {
    if (!in_world(m.header().frame_id(), dds::ports::kOccupancy.topic)) return;
    try {
      ObstacleScene check({}, params.planner.environment);
      check.set_occupancy(m.id(), m.resolution(), m.data());
    } catch (const InvalidInput& e) {
      dds::reject_input(node, dds::ports::kOccupancy.topic, e.what(), "keeping the last occupancy");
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
      dds::reject_input(node, params.joint_states_topic, why, "joint state ignored");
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
    if (!ready.wait_for(lock, std::chrono::milliseconds(100), [&] { return !requests.empty(); }))
      return false;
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
    Eigen::Isometry3d base = X_WB.isometry();
    std::optional<Eigen::VectorXd> start;
    std::string start_error;
    try {
      start = start_configuration();
    } catch (const InvalidInput& e) {
      start_error = e.what();
    }
    lock.unlock();
    // /tf first, as reachability takes it: the newest X_WB.
    if (const auto from_tf =
            tf.lookup(params.world_frame, params.base_frame, 0,
                      "base pose X_WB of a reach request; using /afford/robot/base_pose or base_pose")) {
      base = from_tf->isometry();
    }

    afford_msgs::msg::ReachPlan plan;
    plan.header().frame_id(params.world_frame);
    plan.header().stamp(request.header().stamp());  // the data's time: the camera frame planned on
    ReachResult result;
    if (!request.header().frame_id().empty() && request.header().frame_id() != params.world_frame) {
      result.status = PlanStatus::InvalidRequest;
      result.reason = "frame_id '" + printable(request.header().frame_id(), 64) +
                      "' is not the world frame '" + params.world_frame + "'";
    } else if (!scene_known) {
      result.status = PlanStatus::PlanningFailed;
      result.reason = "no scene: nothing arrived on /afford/primitives within " +
                      std::to_string(params.scene_wait) + " s, and planning blind could hit anything";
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
    const bool execute = executor && result.status == PlanStatus::Success;
    plan.execution(execute ? C::EXECUTION_SENT : C::EXECUTION_NOT_SENT);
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
    if (execute) executor->execute(plan);
    return true;
  }

  dds::Node& node;
  ReachPlannerNodeParams params;
  std::shared_ptr<ReachPlanner> planner;
  geometry::Pose3 X_WB;
  dds::Writer<afford_msgs::msg::ReachPlanPubSubType> writer;
  dds::TfListener tf;

  std::mutex mutex;
  std::condition_variable ready;
  std::deque<afford_msgs::msg::ReachRequest> requests;
  std::vector<ObstaclePrimitive> primitives;
  bool have_primitives = false;
  std::optional<octomap_msgs::msg::Octomap> occupancy;
  std::shared_ptr<const ObstacleScene> scene;
  robot::JointPositions joints{planner->model()};
  std::optional<PlanExecutor> executor;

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
  node_->log().info(
      "robot '{}'; planning /afford/reach_request with {} ({} s budget) against /afford/primitives{}; {}",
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
