// The execution-planning task tracker: what becomes of every task, as a pure function of the
// tasks, the planner's answers, the reachable hypotheses and the time.
//
// A task is refused at once when it can never be served (its region is not in the world frame,
// its label or an end effector is not a name, or not a label of the hierarchy). Otherwise it
// waits up to task_timeout for a hypothesis that fits; each fitting selection is one attempt,
// sent as a request "<task>#k". A request unanswered for the planning budget plus 10 s is sent
// again, kMaxResends times at most; a failed plan leads to the next attempt (selection leaves
// out the places already tried), max_attempts in all. A task's repeat under the same id while it
// is pending is that task.
//
// The tracker keeps no clock: every step is given its time, so a test can walk a task through
// timeouts and resends in microseconds. The node (execution_planning_node.hpp) turns its
// requests into /afford/reach_request messages and its outcomes into /afford/reach_plan ones.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "afford/execution_planning/selection.hpp"

namespace afford::execution_planning {

// ReachPlan's status codes (idl/afford_msgs/msg/ReachPlan.idl) a task can end with.
namespace plan_status {
inline constexpr std::uint8_t kSuccess = 0;
inline constexpr std::uint8_t kNoHypothesis = 1;
inline constexpr std::uint8_t kPlanningFailed = 4;
inline constexpr std::uint8_t kInvalidRequest = 5;
}  // namespace plan_status

struct TaskTrackerParams {
  std::string world_frame = "world";  // a task's region must be in it
  double task_timeout = 10.0;         // s a task waits for a fitting hypothesis
  int max_attempts = 5;               // hypotheses tried per task
  double planning_time = 0.0;         // budget asked of the planner [s]; 0: its default (5 s)
  SelectionParams selection;
  std::vector<std::string> labels;  // a task may ask for (empty: any)
};

// A task as it arrived: what it asks, and the frame its region is in.
struct IncomingTask {
  Task task;
  std::string region_frame;  // the region's frame_id: empty or the world frame
};

// The planner's answer to one request.
struct PlanAnswer {
  std::string request_id;
  std::uint8_t status = plan_status::kSuccess;
  std::string reason;
};

// A request to send: a new attempt (sends == 1) or the same one again.
struct PlanRequest {
  std::string request_id;  // "<task>#<attempt>"
  Task task;
  Selection selection;
  std::chrono::system_clock::time_point data_stamp;  // of the hypotheses the selection was made on
  int sends = 1;
};

// What became of one task.
struct TaskOutcome {
  std::string request_id;
  std::string label;  // asked for
  bool success = false;
  std::uint8_t status = 0;  // ReachPlan's status code
  std::string reason;
  Selection selection;  // the last selected hypothesis (status says whether there was one)
  int attempts = 0;
  std::string plan_id;  // on success: the attempt whose plan is the answer
};

// Everything one step decided.
struct TrackerStep {
  std::vector<PlanRequest> requests;  // to send, in order
  std::vector<TaskOutcome> settled;   // to answer, in order
  std::vector<std::string> notes;     // what happened, for the log
  std::vector<std::string> errors;    // inputs dropped unanswered (a request_id that cannot be echoed)
  std::uint64_t tasks = 0, repeated = 0, bad_inputs = 0;
};

// The hypotheses a step selects among.
struct HypothesesView {
  const std::vector<ReachableHypothesis>* hypotheses = nullptr;
  std::chrono::system_clock::time_point stamp;
  bool arrived = false;  // anything on /afford/reachable yet
  geometry::Pose3 X_WB;
};

class TaskTracker {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int kMaxResends = 3;

  // Throws InvalidInput for bad parameters, naming the field.
  explicit TaskTracker(TaskTrackerParams params);

  TrackerStep step(Clock::time_point now, std::vector<IncomingTask> tasks,
                   const std::vector<PlanAnswer>& answers, const HypothesesView& view);

  std::size_t pending() const { return pending_.size(); }
  // How long a request waits for an answer before it is sent again.
  Clock::duration answer_time() const;

 private:
  struct Pending {
    Task task;
    Clock::time_point deadline;
    int attempts = 0;
    std::vector<Tried> tried;
    PlanRequest request;  // the attempt in flight (request_id empty: none)
    Clock::time_point answer_deadline;
    std::string plan_id;  // the attempt that succeeded
    Selection selection;
    std::string last_failure;
    std::uint8_t last_status = plan_status::kNoHypothesis;
  };

  void accept(Clock::time_point now, IncomingTask incoming, TrackerStep& out);
  void record(const PlanAnswer& answer, TrackerStep& out);
  // One pending task's turn; true when it is settled.
  bool advance(Clock::time_point now, Pending& p, const HypothesesView& view, TrackerStep& out);
  void settle(Pending& p, bool success, std::uint8_t status, std::string reason, TrackerStep& out);

  TaskTrackerParams params_;
  std::vector<Pending> pending_;
};

}  // namespace afford::execution_planning
