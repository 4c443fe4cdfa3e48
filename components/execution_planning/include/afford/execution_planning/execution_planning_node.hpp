// The execution planning DDS node. Ports:
//   in  /afford/task             afford_msgs/msg/TaskRequest       command: every task is answered
//   in  /afford/reachable        afford_msgs/msg/HypothesisArray   state: H_R with stabilities
//   in  /tf, /tf_static          tf2_msgs/msg/TFMessage            tf, tf_static: X_WB = world_frame
//       <- base_frame, the newest
//   in  /afford/robot/base_pose  geometry_msgs/msg/PoseStamped     state: X_WB when /tf gives none
//       (else base_pose)
//   in  /afford/reach_plan       afford_msgs/msg/ReachPlan         command: the planner's answers
//   out /afford/reach_request    afford_msgs/msg/ReachRequest      command: targets of the
//       selected hypothesis (request_id "<task>#1", "<task>#2", ... per attempt, so the
//       planner's successful plan is "<task>#k")
//   out /afford/reach_plan       afford_msgs/msg/ReachPlan         command: the task's answer
//       under its own id "<task>": the successful attempt's plan, or the failure when nothing
//       fits (NO_HYPOTHESIS, NOT_REACHABLE, INVALID_REQUEST) or every attempt failed
//   out /afford/status           afford_msgs/msg/ComponentStatus   status: counters tasks,
//       requests_sent, requests_resent, tasks_succeeded, tasks_failed, bad_inputs
//
// What becomes of a task is the TaskTracker's (task_tracker.hpp): it waits up to task_timeout for
// a hypothesis that fits (fusion and reachability may still be warming up); a plan that fails
// (IK, planning, timeout) makes it try the next best hypothesis, up to max_attempts; a request the
// reach planner does not answer within its budget + 10 s (it died, or was not yet there) is sent
// again, three times at most, so an accepted task survives a planner restart.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/tf_buffer.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/execution_planning/task_tracker.hpp"

namespace afford::execution_planning {

struct ExecutionPlanningNodeParams {
  std::string world_frame = "world";
  std::string base_frame = "base_footprint";  // B in /tf (the stability maps' base frame)
  tf::TfParams tf;
  std::vector<double> base_pose{0, 0, 0, 0, 0, 0, 1};
  double task_timeout = 10.0;  // s a task waits for a fitting hypothesis
  int max_attempts = 5;        // hypotheses tried per task
  std::string planner;         // passed on in ReachRequest ("" = the planner's default)
  double planning_time = 0.0;  // passed on (0 = the planner's default)
  // The labels a task may ask for: Table II's and those of the user affordances the hierarchy
  // adds (its hierarchy_files); others are refused at once. check_labels false: any label.
  bool check_labels = true;
  std::vector<std::string> hierarchy_files;
  SelectionParams selection;
  template <class V>
  void visit(V& v) {
    v("world_frame", world_frame, "frame_id of hypotheses and targets");
    v("base_frame", base_frame,
      "the base frame B in /tf: on the floor, z up, between the soles (base_footprint)");
    v("tf", tf, "X_WB from /tf: world_frame <- base_frame, before /afford/robot/base_pose");
    v("base_pose", base_pose, "X_WB x y z qx qy qz qw until /tf or /afford/robot/base_pose says otherwise");
    v("task_timeout", task_timeout, "a task waits this long for a hypothesis that fits [s]");
    v("max_attempts", max_attempts, "hypotheses tried per task when plans fail");
    v("planner", planner, "OMPL planner asked for (empty: the reach planner's default)");
    v("planning_time", planning_time, "planning budget asked for [s] (0: the reach planner's default)");
    v("check_labels", check_labels,
      "refuse at once a task whose label is not Table II's or a hierarchy_files' one");
    v("hierarchy_files", hierarchy_files,
      "the hierarchy's YAML files of user affordances: their labels are known too");
    v("selection", selection, "");
  }
};

struct ExecutionPlanningNodeState;

class ExecutionPlanningNode : public dds::Component<ExecutionPlanningNodeState> {
 public:
  // Throws InvalidInput for bad parameters.
  ExecutionPlanningNode(const ExecutionPlanningNodeParams& params, const dds::NodeOptions& options);
  ~ExecutionPlanningNode();
  // Called (from the node's thread) when a task is settled, with its outcome.
  void on_outcome(std::function<void(const TaskOutcome&)> callback);
  // Works until shutdown or `max_tasks` settled (0: no limit); returns the tasks settled.
  std::uint64_t run(std::uint64_t max_tasks = 0);
};

}  // namespace afford::execution_planning
