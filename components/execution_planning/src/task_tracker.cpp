#include "afford/execution_planning/task_tracker.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/execution_planning/labels.hpp"

namespace afford::execution_planning {
namespace {

// Why a task cannot be served whatever the hypotheses (empty when it can): its label is not a
// label (letters, digits and '-', Table II's "Bi-G-Al-Pr" at most 32) or an end effector not a name.
// With `labels` (the rule set's), a label outside them is refused too, naming the known ones.
std::string task_fault(const Task& task, const std::vector<std::string>& labels) {
  if (!is_name(task.label, 32, "-")) {
    return fmt::format(
        "affordance_label '{}' is not an affordance label (1..32 letters, digits and '-', e.g. "
        "G-Pr or Bi-Tn)",
        printable(task.label, 40));
  }
  if (!labels.empty() && std::find(labels.begin(), labels.end(), task.label) == labels.end()) {
    return fmt::format("affordance_label '{}' is not a label of the hierarchy; known: {}", task.label,
                       join_labels(labels));
  }
  if (task.end_effectors.size() > 8) {
    return fmt::format("{} end effectors asked for; at most 8", task.end_effectors.size());
  }
  for (const auto& e : task.end_effectors) {
    if (!is_name(e, 64, "_")) {
      return fmt::format("end effector '{}' is not a name (1..64 letters, digits and '_')", printable(e, 40));
    }
  }
  return {};
}

TaskTracker::Clock::duration seconds(double s) {
  return std::chrono::duration_cast<TaskTracker::Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

TaskTracker::TaskTracker(TaskTrackerParams params) : params_(std::move(params)) {
  require_input(params_.task_timeout >= 0.0 && std::isfinite(params_.task_timeout),
                "task_timeout must be a non-negative number");
  require_input(params_.max_attempts >= 1, "max_attempts must be at least 1");
  require_input(params_.planning_time >= 0.0 && std::isfinite(params_.planning_time),
                "planning_time must not be negative");
  require_input(params_.selection.pre_grasp_distance >= 0.0,
                "selection.pre_grasp_distance must not be negative");
}

// The planning budget (5 s when the planner's own is used) plus 10 s for queueing behind other
// requests.
TaskTracker::Clock::duration TaskTracker::answer_time() const {
  return seconds((params_.planning_time > 0.0 ? params_.planning_time : 5.0) + 10.0);
}

TrackerStep TaskTracker::step(Clock::time_point now, std::vector<IncomingTask> tasks,
                              const std::vector<PlanAnswer>& answers, const HypothesesView& view) {
  TrackerStep out;
  for (auto& t : tasks) accept(now, std::move(t), out);
  for (const auto& a : answers) record(a, out);
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (advance(now, *it, view, out)) {
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

void TaskTracker::accept(Clock::time_point now, IncomingTask incoming, TrackerStep& out) {
  ++out.tasks;
  Task& task = incoming.task;
  // An id that cannot be echoed (too long, control characters) is not answered.
  if (!is_request_id(task.request_id)) {
    ++out.bad_inputs;
    out.errors.push_back(fmt::format(
        "task with request_id '{}' ({} bytes; at most 256, no control characters): dropped unanswered",
        printable(task.request_id, 32), task.request_id.size()));
    return;
  }
  // A sender that heard nothing writes its task again under the same id (/afford/task is
  // volatile, so the first may have reached no one): a repeat of a pending task is that task.
  if (std::any_of(pending_.begin(), pending_.end(),
                  [&](const Pending& q) { return q.task.request_id == task.request_id; })) {
    ++out.repeated;
    return;
  }
  Pending p;
  p.task = std::move(task);
  p.deadline = now + seconds(params_.task_timeout);
  // Refused at once rather than held for the task timeout: a region in another frame, or what
  // cannot be a label of the hierarchy or an end effector, never will be served.
  if (!incoming.region_frame.empty() && incoming.region_frame != params_.world_frame) {
    ++out.bad_inputs;
    settle(p, false, plan_status::kInvalidRequest,
           fmt::format("region frame_id '{}' is not the world frame '{}'",
                       printable(incoming.region_frame, 64), params_.world_frame),
           out);
    return;
  }
  if (std::string fault = task_fault(p.task, params_.labels); !fault.empty()) {
    ++out.bad_inputs;
    settle(p, false, plan_status::kInvalidRequest, std::move(fault), out);
    return;
  }
  std::string hands;
  for (const auto& e : p.task.end_effectors) hands += (hands.empty() ? "" : ", ") + e;
  out.notes.push_back(fmt::format("task '{}': {} with {}{}", p.task.request_id, p.task.label,
                                  hands.empty() ? std::string("any end effector") : hands,
                                  p.task.use_region ? " in a region" : ""));
  pending_.push_back(std::move(p));
}

void TaskTracker::record(const PlanAnswer& answer, TrackerStep& out) {
  for (auto& p : pending_) {
    if (p.request.request_id.empty() || answer.request_id != p.request.request_id) continue;
    p.last_status = answer.status;
    if (answer.status == plan_status::kSuccess) {
      p.plan_id = p.request.request_id;
    } else {
      p.last_failure = fmt::format("attempt {} on hypothesis {}: {}", p.attempts, p.selection.hypothesis_id,
                                   answer.reason);
      out.notes.push_back(fmt::format("task '{}': {}", p.task.request_id, p.last_failure));
    }
    p.request.request_id.clear();
  }
}

bool TaskTracker::advance(Clock::time_point now, Pending& p, const HypothesesView& view, TrackerStep& out) {
  if (p.last_status == plan_status::kSuccess) {
    settle(p, true, plan_status::kSuccess, "", out);
    return true;
  }
  if (!p.request.request_id.empty()) {  // an attempt in flight
    if (now <= p.answer_deadline) return false;
    if (p.request.sends <= kMaxResends) {
      // The planner died, or was not there when the request went out (/afford/reach_request is
      // volatile): the same request again, so an accepted task survives a planner restart.
      ++p.request.sends;
      p.answer_deadline = now + answer_time();
      out.requests.push_back(p.request);
      return false;
    }
    settle(p, false, plan_status::kPlanningFailed,
           fmt::format("no answer from the reach planner to '{}' (sent {} times)", p.request.request_id,
                       p.request.sends),
           out);
    return true;
  }
  if (p.attempts >= params_.max_attempts) {
    settle(p, false, p.last_status, "every attempt failed; last " + p.last_failure, out);
    return true;
  }
  static const std::vector<ReachableHypothesis> kNone;
  const auto& hyps = view.hypotheses ? *view.hypotheses : kNone;
  const Selection s = select(hyps, p.task, view.X_WB, params_.selection, p.tried);
  if (s.status == SelectionStatus::Selected) {
    p.selection = s;
    const ReachableHypothesis& h = hyps[s.index];
    const auto& poses = h.samples.empty() ? h.end_effector_poses : h.samples[s.sample].end_effector_poses;
    p.tried.push_back({s.hypothesis_id, poses[0].translation()});
    ++p.attempts;
    p.request = PlanRequest{fmt::format("{}#{}", p.task.request_id, p.attempts), p.task, s, view.stamp, 1};
    p.answer_deadline = now + answer_time();
    out.requests.push_back(p.request);
    return false;
  }
  if (s.status == SelectionStatus::InvalidRequest) {
    ++out.bad_inputs;
    settle(p, false, static_cast<std::uint8_t>(s.status), s.reason, out);
    return true;
  }
  if (now < p.deadline) return false;
  const std::string wait = view.arrived ? "" : " (nothing arrived on /afford/reachable)";
  settle(p, false, p.attempts > 0 ? p.last_status : static_cast<std::uint8_t>(s.status),
         (p.attempts > 0 ? p.last_failure + "; then " : std::string()) + s.reason + wait, out);
  return true;
}

void TaskTracker::settle(Pending& p, bool success, std::uint8_t status, std::string reason,
                         TrackerStep& out) {
  out.settled.push_back(TaskOutcome{p.task.request_id, p.task.label, success, status, std::move(reason),
                                    p.selection, p.attempts, p.plan_id});
}

}  // namespace afford::execution_planning
