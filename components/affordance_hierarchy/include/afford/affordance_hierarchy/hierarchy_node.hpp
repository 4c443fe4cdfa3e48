// The affordance hierarchy DDS node. Ports:
//   in  /afford/primitives   afford_msgs/msg/PrimitiveArray     state
//   in  /tf, /tf_static, /afford/robot/base_pose: the base's position, around which
//       extraction.action_radius (when set) bounds the full-resolution sampling
//   in  /afford/task         afford_msgs/msg/TaskRequest        command (task_focus): a pending
//       task's label is extracted even when `labels` leaves it out, its region at full resolution
//       wherever it lies, and its affordances are published before any other
//   out /afford/affordances  afford_msgs/msg/AffordanceArray    state, the primitives' header
//   out /afford/status       afford_msgs/msg/ComponentStatus    status: counters frames_processed,
//       frames_dropped, bad_inputs, affordances_published, affordances_truncated,
//       tasks_received, task_frames (frames that kept a task's
//       affordances first), and the last frame's extraction time extract_us, actions (how many
//       it found) and task_affordances (how many of its affordances were the task's).
// Every primitives message yields one AffordanceArray from the configured extractors: the
// hierarchy of Table II (source HIERARCHY) and the whole-body paper's rules (RULE_SET), grouped
// into actions (actions.hpp): each action's kept samples are published, numbered by action.
// Frames are processed on a worker thread, newest first, as in perception. (The fusion paper's
// patch heuristics are hypothesis fusion's, on /afford/patches.) A primitive that does not decode is skipped
// and counted; the others are used.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/affordance_hierarchy/rules.hpp"
#include "afford/common/tf_buffer.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"

namespace afford::affordance_hierarchy {

struct HierarchyNodeParams {
  std::string embodiment = "armar3";
  std::vector<std::string> hierarchy_files;
  std::vector<std::string> labels;
  std::vector<std::string> extractors = {"hierarchy"};
  std::uint64_t max_published = 20000;
  std::string world_frame = "world";
  std::string base_frame = "base_footprint";
  std::vector<double> base_pose{0, 0, 0, 0, 0, 0, 1};
  tf::TfParams tf;
  bool task_focus = true;
  double task_hold = 30.0;
  ExtractionParams extraction;
  ActionParams actions;
  WholeBodyRuleParams whole_body_rules;

  template <class Visitor>
  void visit(Visitor& v) {
    v("embodiment", embodiment, "embodiment: human, armar3, armar4 or a YAML file (Table I)");
    v("hierarchy_files", hierarchy_files, "YAML files of user affordances added to Table II");
    v("labels", labels, "hierarchy labels to extract (empty: all)");
    v("extractors", extractors, "any of hierarchy, whole_body_rules");
    v("max_published", max_published, "affordances per message at most, the most certain first (0: all)");
    v("world_frame", world_frame, "the world frame of the primitives and of /tf");
    v("base_frame", base_frame, "the base frame B in /tf, whose position centres extraction.action_radius");
    v("base_pose", base_pose, "X_WB x y z qx qy qz qw until /tf or /afford/robot/base_pose says otherwise");
    v("tf", tf, "X_WB from /tf: world_frame <- base_frame, before /afford/robot/base_pose");
    v("task_focus", task_focus,
      "listen to /afford/task: the pending task's label and region first, at full resolution");
    v("task_hold", task_hold, "a task is pending this long after it came, or until the next one [s]");
    v("extraction", extraction, "");
    v("actions", actions,
      "how samples become actions (connected regions of a label), and the samples each keeps");
    v("whole_body_rules", whole_body_rules, "");
  }
};

// The hierarchy of the parameters: Table II plus the hierarchy_files. Throws InvalidInput.
Hierarchy load_hierarchy(const HierarchyNodeParams& params);

struct HierarchyNodeState;

class HierarchyNode : public dds::Component<HierarchyNodeState> {
 public:
  // Throws InvalidInput for a bad embodiment, hierarchy file, label or extractor.
  HierarchyNode(const HierarchyNodeParams& params, const dds::NodeOptions& options);
  ~HierarchyNode();

  // Processes primitives messages until shutdown is requested or `max_frames` were processed (0:
  // no limit). Returns the frames processed.
  std::uint64_t run(std::uint64_t max_frames = 0);
};

}  // namespace afford::affordance_hierarchy
