#include "afford/execution_planning/execution_planning_node.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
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

// Why a task cannot be served whatever the hypotheses (empty when it can): its label is not a
// label (letters, digits and '-', Table II's "Bi-G-Al-Pr" at most 32) or an end effector not a name.
// With `labels` (the rule set's), a label outside them is refused too, naming the known ones.
std::string task_fault(const Task& task, const std::vector<std::string>& labels) {
  if (!is_name(task.label, 32, "-")) {
    return "affordance_label '" + printable(task.label, 40) +
           "' is not an affordance label (1..32 letters, digits and '-', e.g. G-Pr or Bi-Tn)";
  }
  if (!labels.empty() && std::find(labels.begin(), labels.end(), task.label) == labels.end()) {
    return "affordance_label '" + task.label +
           "' is not a label of the hierarchy; known: " + join_labels(labels);
  }
  if (task.end_effectors.size() > 8) {
    return std::to_string(task.end_effectors.size()) + " end effectors asked for; at most 8";
  }
  for (const auto& e : task.end_effectors) {
    if (!is_name(e, 64, "_")) {
      return "end effector '" + printable(e, 40) + "' is not a name (1..64 letters, digits and '_')";
    }
  }
  return {};
}

using Clock = std::chrono::steady_clock;
namespace C = afford_msgs::msg::ReachPlan_Constants;
}  // namespace

struct ExecutionPlanningNodeState {
  struct Pending {
    Task task;
    Clock::time_point deadline;
    int attempts = 0;
    std::vector<Tried> tried;
    std::string in_flight;  // request_id awaiting a plan
    Clock::time_point answer_deadline;
    afford_msgs::msg::ReachRequest request;  // the one in flight, for sending again
    int resends = 0;
    afford_msgs::msg::ReachPlan plan;  // the successful attempt's plan
    Selection selection;
    std::string last_failure;
    std::uint8_t last_status = C::NO_HYPOTHESIS;
  };

  // A request unanswered this long is sent again, at most kMaxResends times: the planning budget
  // (5 s when the planner's own is used) plus 10 s for queueing behind other requests.
  static constexpr int kMaxResends = 3;
  Clock::duration answer_time() const {
    const double budget = params.planning_time > 0.0 ? params.planning_time : 5.0;
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget + 10.0));
  }

  ExecutionPlanningNodeState(dds::Node& node, const ExecutionPlanningNodeParams& p)
      : node(node),
        params(p),
        X_WB(geometry::pose_from_vector(p.base_pose, "base_pose")),
        request_writer(node.participant(), dds::ports::kReachRequest),
        plan_writer(node.participant(), dds::ports::kReachPlan),
        tf(node, p.tf) {
    require_input(p.task_timeout >= 0.0 && std::isfinite(p.task_timeout),
                  "task_timeout must be a non-negative number");
    require_input(p.max_attempts >= 1, "max_attempts must be at least 1");
    require_input(p.planning_time >= 0.0, "planning_time must not be negative");
    require_input(p.selection.pre_grasp_distance >= 0.0, "selection.pre_grasp_distance must not be negative");
    if (p.check_labels) {
      labels = hierarchy_labels(default_hierarchy_file());
      for (const auto& file : p.hierarchy_files) {
        const auto more = hierarchy_labels(file);
        labels.insert(labels.end(), more.begin(), more.end());
      }
    }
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
        [&](const auto& h) { decoded.push_back(from_msg(h)); }, "hypothesis skipped");
    std::lock_guard<std::mutex> lock(mutex);
    hypotheses = std::move(decoded);
    hypotheses_stamp = m.header().stamp();
    have_hypotheses = true;
    ++hypotheses_version;
    ready.notify_one();
  }

  void settle(Pending& p, bool success, std::uint8_t status, const std::string& reason) {
    TaskOutcome outcome{p.task.request_id, success, status, reason, p.selection, p.attempts};
    if (!success) {
      afford_msgs::msg::ReachPlan plan;
      plan.header().frame_id(params.world_frame);
      dds::set_stamp(plan.header().stamp(), std::chrono::system_clock::now());
      plan.request_id(p.task.request_id);
      plan.status(status);
      plan.reason(reason);
      plan_writer.write(plan);
      node.count("tasks_failed");
      node.log().warn("task '{}' ({}): {}", p.task.request_id, printable(p.task.label, 40), reason);
    } else {
      // The task's answer under its own id, as for a failure: the client needs to have matched
      // only this node, not the planner that answered the attempt (a restarted planner's writer
      // can still be undiscovered by a client when its plan goes out on the volatile topic).
      p.plan.request_id(p.task.request_id);
      plan_writer.write(p.plan);
      node.count("tasks_succeeded");
      node.log().info("task '{}' ({}): planned on hypothesis {} after {} attempt(s)", p.task.request_id,
                      p.task.label, p.selection.hypothesis_id, p.attempts);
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
    const builtin_interfaces::msg::Time hyps_stamp = hypotheses_stamp;
    geometry::Pose3 base = X_WB;
    lock.unlock();
    // /tf first, as reachability takes it: the newest X_WB.
    if (const auto from_tf = tf.lookup(params.world_frame, params.base_frame, 0,
                                       "base pose X_WB; using /afford/robot/base_pose or base_pose")) {
      base = *from_tf;
    }

    std::uint64_t settled = 0;
    const auto now = Clock::now();
    for (auto& m : new_tasks) {
      node.count("tasks");
      // An id that cannot be echoed (too long, control characters) is not answered.
      if (!is_request_id(m.request_id())) {
        node.count("bad_inputs");
        node.report_error("task with request_id '" + printable(m.request_id(), 32) + "' (" +
                          std::to_string(m.request_id().size()) +
                          " bytes; at most 256, no control characters): dropped unanswered");
        continue;
      }
      // A sender that heard nothing writes its task again under the same id (/afford/task is
      // volatile, so the first may have reached no one): a repeat of a pending task is that task.
      if (std::any_of(pending.begin(), pending.end(),
                      [&](const Pending& q) { return q.task.request_id == m.request_id(); })) {
        node.count("tasks_repeated");
        continue;
      }
      Pending p;
      p.task = from_msg(m);
      p.deadline = now + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(params.task_timeout));
      if (!m.header().frame_id().empty() && m.header().frame_id() != params.world_frame) {
        node.count("bad_inputs");
        settle(p, false, C::INVALID_REQUEST,
               "region frame_id '" + printable(m.header().frame_id(), 64) + "' is not the world frame '" +
                   params.world_frame + "'");
        ++settled;
        continue;
      }
      // Refused at once rather than held for the task timeout: what cannot be a label of the
      // hierarchy, or an end effector, never will be.
      if (const std::string fault = task_fault(p.task, labels); !fault.empty()) {
        node.count("bad_inputs");
        settle(p, false, C::INVALID_REQUEST, fault);
        ++settled;
        continue;
      }
      node.log().info("task '{}': {} with {}{}", p.task.request_id, p.task.label,
                      p.task.end_effectors.empty() ? std::string("any end effector") : [&] {
                        std::string s;
                        for (const auto& e : p.task.end_effectors) s += (s.empty() ? "" : ", ") + e;
                        return s;
                      }(),
                      p.task.use_region ? " in a region" : "");
      pending.push_back(std::move(p));
    }
    for (const auto& plan : new_plans) {
      for (auto& p : pending) {
        if (p.in_flight.empty() || plan.request_id() != p.in_flight) continue;
        p.in_flight.clear();
        if (plan.status() == C::SUCCESS) {
          p.last_status = C::SUCCESS;
          p.plan = plan;
        } else {
          p.last_status = plan.status();
          p.last_failure = "attempt " + std::to_string(p.attempts) + " on hypothesis " +
                           std::to_string(p.selection.hypothesis_id) + ": " + plan.reason();
          node.log().info("task '{}': {}", p.task.request_id, p.last_failure);
        }
      }
    }
    for (auto it = pending.begin(); it != pending.end();) {
      Pending& p = *it;
      bool done = false;
      if (p.last_status == C::SUCCESS) {
        settle(p, true, C::SUCCESS, "");
        done = true;
      } else if (!p.in_flight.empty()) {
        if (now > p.answer_deadline && p.resends < kMaxResends) {
          // The planner died, or was not there when the request went out (/afford/reach_request is
          // volatile): the same request again, so an accepted task survives a planner restart.
          ++p.resends;
          p.answer_deadline = now + answer_time();
          request_writer.write(p.request);
          node.count("requests_resent");
          node.log().warn(
              "task '{}': no answer from the reach planner to '{}'; sending it again ({} of {}, {} "
              "planner(s) matched)",
              p.task.request_id, p.in_flight, p.resends, kMaxResends, request_writer.matched_readers());
        } else if (now > p.answer_deadline) {
          settle(p, false, C::PLANNING_FAILED,
                 "no answer from the reach planner to '" + p.in_flight + "' (sent " +
                     std::to_string(1 + p.resends) + " times)");
          done = true;
        }
      } else if (p.attempts >= params.max_attempts) {
        settle(p, false, p.last_status, "every attempt failed; last " + p.last_failure);
        done = true;
      } else {
        const Selection s = select(hyps, p.task, base, params.selection, p.tried);
        if (s.status == SelectionStatus::Selected) {
          p.selection = s;
          const ReachableHypothesis& h = hyps[s.index];
          const auto& poses =
              h.samples.empty() ? h.end_effector_poses : h.samples[s.sample].end_effector_poses;
          p.tried.push_back({s.hypothesis_id, poses[0].translation()});
          ++p.attempts;
          p.in_flight = p.task.request_id + "#" + std::to_string(p.attempts);
          p.answer_deadline = now + answer_time();
          p.resends = 0;
          afford_msgs::msg::ReachRequest& request = p.request;
          request = afford_msgs::msg::ReachRequest();
          request.header().frame_id(params.world_frame);
          // The time of the data the request is built on: the camera frame behind the reachable
          // hypotheses (so a plan's age is measured from the camera, as ROS 2 headers mean it).
          request.header().stamp(hyps_stamp);
          to_msg(s, p.task, p.in_flight, request);
          request.planner(params.planner);
          request.planning_time(params.planning_time);
          request_writer.write(request);
          node.count("requests_sent");
          node.log().info(
              "task '{}': hypothesis {} of {} candidates (score {:.3f} = certainty {:.2f} x existence {:.2f} "
              "x stability {:.2f}{}) -> request '{}'",
              p.task.request_id, s.hypothesis_id, s.candidates, s.score, s.certainty, s.existence,
              s.stability, s.body < 1.0 ? fmt::format(" x body height {:.2f}", s.body) : std::string(),
              p.in_flight);
        } else if (s.status == SelectionStatus::InvalidRequest) {
          node.count("bad_inputs");
          settle(p, false, static_cast<std::uint8_t>(s.status), s.reason);
          done = true;
        } else if (now >= p.deadline) {
          const std::string wait = have_hypotheses ? "" : " (nothing arrived on /afford/reachable)";
          settle(p, false, p.attempts > 0 ? p.last_status : static_cast<std::uint8_t>(s.status),
                 (p.attempts > 0 ? p.last_failure + "; then " : std::string()) + s.reason + wait);
          done = true;
        }
      }
      if (done) {
        ++settled;
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
    return settled;
  }

  dds::Node& node;
  ExecutionPlanningNodeParams params;
  std::vector<std::string> labels;  // a task may ask for (empty: any)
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

  std::vector<Pending> pending;  // worker thread only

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
