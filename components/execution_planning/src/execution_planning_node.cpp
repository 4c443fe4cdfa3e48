#include "afford/execution_planning/execution_planning_node.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
#include "afford/execution_planning/execution_messages.hpp"
#include "afford/execution_planning/labels.hpp"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/ReachRequestPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"

namespace afford::execution_planning {

namespace {

namespace C = afford_msgs::msg::ReachPlan_Constants;
static_assert(C::SUCCESS == plan_status::kSuccess && C::NO_HYPOTHESIS == plan_status::kNoHypothesis &&
              C::PLANNING_FAILED == plan_status::kPlanningFailed &&
              C::INVALID_REQUEST == plan_status::kInvalidRequest);

TaskTrackerParams tracker_params(const ExecutionPlanningNodeParams& p) {
  TaskTrackerParams t;
  t.world_frame = p.world_frame;
  t.task_timeout = p.task_timeout;
  t.max_attempts = p.max_attempts;
  t.planning_time = p.planning_time;
  t.selection = p.selection;
  if (p.check_labels) {
    t.labels = hierarchy_labels(default_hierarchy_file());
    for (const auto& file : p.hierarchy_files) {
      const auto more = hierarchy_labels(file);
      t.labels.insert(t.labels.end(), more.begin(), more.end());
    }
  }
  return t;
}

}  // namespace

// The node around the TaskTracker: readers hand tasks, plans and hypotheses to one worker, whose
// step gives them to the tracker with the time and writes what it decided.
struct ExecutionPlanningNodeState {
  ExecutionPlanningNodeState(dds::Node& node, const ExecutionPlanningNodeParams& p)
      : node(node),
        params(p),
        tracker(tracker_params(p)),
        X_WB(geometry::pose_from_vector(p.base_pose, "base_pose")),
        request_writer(node.participant(), dds::ports::kReachRequest),
        plan_writer(node.participant(), dds::ports::kReachPlan),
        tf(node, p.tf) {
    pose_reader.emplace(node.participant(), dds::ports::kBasePose,
                        dds::store_base_pose(node, mutex, X_WB, &pose_owner,
                                             [this](const dds::StateOwner::Handle& h) {
                                               return pose_reader->writer_matched(h);
                                             }),
                        node.error_handler());
    hypotheses_reader.emplace(
        node.participant(), dds::ports::kReachable,
        [this](afford_msgs::msg::HypothesisArray& m, const auto&) { on_hypotheses(m); },
        node.error_handler());
    plan_reader.emplace(node.participant(), dds::ports::kReachPlan, dds::enqueue_into(mutex, plans, ready),
                        node.error_handler());
    task_reader.emplace(node.participant(), dds::ports::kTask, dds::enqueue_into(mutex, tasks, ready),
                        node.error_handler());
  }

  void on_hypotheses(const afford_msgs::msg::HypothesisArray& m) {
    if (!dds::in_world_frame(node, m.header().frame_id(), params.world_frame, dds::ports::kReachable.topic,
                             "bad_inputs", "ignored")) {
      return;
    }
    std::vector<ReachableHypothesis> decoded;
    decoded.reserve(m.hypotheses().size());
    dds::for_each_decoded(
        node, dds::ports::kReachable.topic, m.hypotheses(),
        [&](const auto& h) { decoded.push_back(dds::from_msg(h)); }, "hypothesis skipped");
    std::lock_guard<std::mutex> lock(mutex);
    hypotheses = std::move(decoded);
    hypotheses_stamp = m.header().stamp();
    have_hypotheses = true;
    ++hypotheses_version;
    ready.notify_one();
  }

  void send(const PlanRequest& r) {
    afford_msgs::msg::ReachRequest request;
    request.header().frame_id(params.world_frame);
    // The time of the data the request is built on: the camera frame behind the reachable
    // hypotheses (so a plan's age is measured from the camera, as ROS 2 headers mean it).
    dds::set_stamp(request.header().stamp(), r.data_stamp);
    to_msg(r.selection, r.task, r.request_id, request);
    request.planner(params.planner);
    request.planning_time(params.planning_time);
    request_writer.write(request);
    const Selection& s = r.selection;
    if (r.sends == 1) {
      node.count("requests_sent");
      node.log().info(
          "task '{}': hypothesis {} of {} candidates (score {:.3f} = certainty {:.2f} x existence {:.2f} "
          "x stability {:.2f}{}) -> request '{}'",
          r.task.request_id, s.hypothesis_id, s.candidates, s.score, s.certainty, s.existence, s.stability,
          s.body < 1.0 ? fmt::format(" x body height {:.2f}", s.body) : std::string(), r.request_id);
    } else {
      node.count("requests_resent");
      node.log().warn(
          "task '{}': no answer from the reach planner to '{}'; sending it again ({} of {}, {} planner(s) "
          "matched)",
          r.task.request_id, r.request_id, r.sends - 1, TaskTracker::kMaxResends,
          request_writer.matched_readers());
    }
  }

  // The task's answer under its own id, for a failure as for a success: the client needs to have
  // matched only this node, not the planner that answered the attempt (a restarted planner's
  // writer can still be undiscovered by a client when its plan goes out on the volatile topic).
  void answer(const TaskOutcome& outcome, const std::deque<afford_msgs::msg::ReachPlan>& new_plans) {
    const auto planned = std::find_if(new_plans.begin(), new_plans.end(), [&](const auto& plan) {
      return outcome.success && plan.request_id() == outcome.plan_id;
    });
    if (planned != new_plans.end()) {
      afford_msgs::msg::ReachPlan plan = *planned;
      plan.request_id(outcome.request_id);
      plan_writer.write(plan);
      node.count("tasks_succeeded");
      node.log().info("task '{}' ({}): planned on hypothesis {} after {} attempt(s)", outcome.request_id,
                      outcome.label, outcome.selection.hypothesis_id, outcome.attempts);
    } else {
      AFFORD_DEMAND(!outcome.success);  // a success is settled in the step its plan arrived
      afford_msgs::msg::ReachPlan plan;
      plan.header().frame_id(params.world_frame);
      dds::set_stamp(plan.header().stamp(), std::chrono::system_clock::now());
      plan.request_id(outcome.request_id);
      plan.status(outcome.status);
      plan.reason(outcome.reason);
      plan_writer.write(plan);
      node.count("tasks_failed");
      node.log().warn("task '{}' ({}): {}", outcome.request_id, printable(outcome.label, 40), outcome.reason);
    }
    if (callback) callback(outcome);
  }

  // One pass over new tasks, plans and pending tasks; returns the tasks settled.
  std::uint64_t step() {
    std::unique_lock<std::mutex> lock(mutex);
    ready.wait_for(lock, std::chrono::milliseconds(100),
                   [&] { return !tasks.empty() || !plans.empty() || hypotheses_version != seen_version; });
    std::deque<afford_msgs::msg::TaskRequest> new_tasks;
    new_tasks.swap(tasks);
    std::deque<afford_msgs::msg::ReachPlan> new_plans;
    new_plans.swap(plans);
    seen_version = hypotheses_version;
    const std::vector<ReachableHypothesis> hyps = hypotheses;
    HypothesesView view{&hyps, dds::to_time_point(hypotheses_stamp), have_hypotheses, X_WB};
    lock.unlock();
    // /tf first, as reachability takes it: the newest X_WB.
    if (const auto from_tf = tf.lookup(params.world_frame, params.base_frame, 0,
                                       "base pose X_WB; using /afford/robot/base_pose or base_pose")) {
      view.X_WB = *from_tf;
    }
    std::vector<IncomingTask> incoming;
    incoming.reserve(new_tasks.size());
    for (const auto& m : new_tasks) incoming.push_back({from_msg(m), m.header().frame_id()});
    std::vector<PlanAnswer> answers;
    answers.reserve(new_plans.size());
    for (const auto& m : new_plans) answers.push_back({m.request_id(), m.status(), m.reason()});

    const TrackerStep out =
        tracker.step(std::chrono::steady_clock::now(), std::move(incoming), answers, view);
    if (out.tasks > 0) node.count("tasks", out.tasks);
    if (out.repeated > 0) node.count("tasks_repeated", out.repeated);
    if (out.bad_inputs > 0) node.count("bad_inputs", out.bad_inputs);
    for (const auto& e : out.errors) node.report_error(e);
    for (const auto& n : out.notes) node.log().info("{}", n);
    for (const auto& r : out.requests) send(r);
    for (const auto& o : out.settled) answer(o, new_plans);
    return out.settled.size();
  }

  dds::Node& node;
  ExecutionPlanningNodeParams params;
  TaskTracker tracker;  // worker thread only
  std::function<void(const TaskOutcome&)> callback;

  std::mutex mutex;
  std::condition_variable ready;
  geometry::Pose3 X_WB;
  std::vector<ReachableHypothesis> hypotheses;
  builtin_interfaces::msg::Time hypotheses_stamp;
  bool have_hypotheses = false;
  std::uint64_t hypotheses_version = 0, seen_version = 0;
  std::deque<afford_msgs::msg::TaskRequest> tasks;
  std::deque<afford_msgs::msg::ReachPlan> plans;

  dds::Writer<afford_msgs::msg::ReachRequestPubSubType> request_writer;
  dds::Writer<afford_msgs::msg::ReachPlanPubSubType> plan_writer;
  dds::TfListener tf;
  dds::StateOwner pose_owner;
  std::optional<dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> pose_reader;
  std::optional<dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType>> hypotheses_reader;
  std::optional<dds::Reader<afford_msgs::msg::ReachPlanPubSubType>> plan_reader;
  std::optional<dds::Reader<afford_msgs::msg::TaskRequestPubSubType>> task_reader;
};

ExecutionPlanningNode::ExecutionPlanningNode(const ExecutionPlanningNodeParams& params,
                                             const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("execution_planning", options);
  impl_ = std::make_unique<ExecutionPlanningNodeState>(*node_, params);
  node_->log().info(
      "selecting targets for /afford/task among /afford/reachable; requests on /afford/reach_request");
}

ExecutionPlanningNode::~ExecutionPlanningNode() = default;

void ExecutionPlanningNode::on_outcome(std::function<void(const TaskOutcome&)> callback) {
  impl_->callback = std::move(callback);
}

std::uint64_t ExecutionPlanningNode::run(std::uint64_t max_tasks) {
  node_->set_state(dds::NodeState::Running);
  std::uint64_t settled = 0;
  while (!stop_ && !dds::shutdown_requested() && (max_tasks == 0 || settled < max_tasks))
    settled += impl_->step();
  node_->log().info("settled {} task(s)", settled);
  return settled;
}

}  // namespace afford::execution_planning
