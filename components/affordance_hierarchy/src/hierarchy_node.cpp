#include "afford/affordance_hierarchy/hierarchy_node.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

#include "afford/affordance_hierarchy/affordance_messages.hpp"
#include "afford/common/error.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/newest_first.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/tf_listener.hpp"
#include "afford/dds/worker.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"

namespace afford::affordance_hierarchy {

Hierarchy load_hierarchy(const HierarchyNodeParams& params) {
  Hierarchy h = Hierarchy::paper();
  for (const auto& file : params.hierarchy_files) h.add_file(file);
  return h;
}

namespace {

const std::vector<std::string> kExtractors = {"hierarchy", "whole_body_rules"};

bool uses(const HierarchyNodeParams& p, const std::string& extractor) {
  return std::find(p.extractors.begin(), p.extractors.end(), extractor) != p.extractors.end();
}

const HierarchyNodeParams& checked(const HierarchyNodeParams& p) {
  require_input(!p.extractors.empty(), "extractors: give at least one of hierarchy, whole_body_rules");
  for (const auto& e : p.extractors) {
    require_input(std::find(kExtractors.begin(), kExtractors.end(), e) != kExtractors.end(),
                  "extractors: unknown extractor '" + e + "' (hierarchy or whole_body_rules)");
  }
  require_input(p.extraction.threshold >= 0.0 && p.extraction.threshold <= 1.0,
                "extraction.threshold: " + std::to_string(p.extraction.threshold) + " is not in [0, 1]");
  require_input(std::isfinite(p.task_hold) && p.task_hold >= 0.0,
                "task_hold: " + std::to_string(p.task_hold) + " must be a finite number of seconds >= 0");
  p.actions.validate();
  return p;
}

// The task request the node focuses on: its label, and its region when it gives one.
struct PendingTask {
  std::string label;
  std::optional<Eigen::AlignedBox3d> region;
  std::chrono::steady_clock::time_point received;
};

}  // namespace

struct HierarchyNodeState {
  HierarchyNodeState(dds::Node& node, const HierarchyNodeParams& p)
      : node(node),
        params(checked(p)),
        embodiment(load_embodiment(params.embodiment)),
        hierarchy(load_hierarchy(params)),
        extractor(hierarchy, embodiment, params.extraction),
        grouper(params.actions),
        affordances_writer(node.participant(), dds::ports::kAffordances),
        X_WB(geometry::pose_from_vector(params.base_pose, "base_pose")),
        // The base's position matters only to action_radius: without it, no /tf is listened to.
        tf(node,
           [&] {
             tf::TfParams t = params.tf;
             t.use_tf = t.use_tf && params.extraction.action_radius > 0.0;
             return t;
           }()),
        primitives_reader(
            node.participant(), dds::ports::kPrimitives,
            [this](afford_msgs::msg::PrimitiveArray& m, const auto&) { on_primitives(m); },
            node.error_handler()) {
    for (const auto& label : params.labels) hierarchy.definition(label);  // throws for an unknown one
    if (params.task_focus) {
      task_reader.emplace(
          node.participant(), dds::ports::kTask,
          [this](afford_msgs::msg::TaskRequest& m, const auto&) { on_task(m); }, node.error_handler());
    }
    if (params.extraction.action_radius > 0.0) {
      pose_reader.emplace(node.participant(), dds::ports::kBasePose,
                          dds::store_base_pose(node, mutex, X_WB, &pose_owner,
                                               [this](const dds::StateOwner::Handle& h) {
                                                 return pose_reader->writer_matched(h);
                                               }),
                          node.error_handler());
    }
  }

  // The base's world x, y: /tf first, then /afford/robot/base_pose, then the base_pose parameter.
  Eigen::Vector2d base_position() {
    if (const auto from_tf =
            tf.lookup(params.world_frame, params.base_frame, 0,
                      "base pose X_WB for action_radius; using /afford/robot/base_pose or base_pose")) {
      return from_tf->translation().head<2>();
    }
    std::lock_guard<std::mutex> lock(mutex);
    return X_WB.translation().head<2>();
  }

  void on_primitives(afford_msgs::msg::PrimitiveArray& m) { frames.offer(m, node); }

  // A task request: pending from now on, in place of the one before. A request this node cannot
  // use (an unknown label, a region that is not a box in the world frame) is counted and said;
  // the task pending before stays.
  void on_task(const afford_msgs::msg::TaskRequest& m) {
    // A peer's request id, label or frame id may be megabytes of anything: each is quoted short
    // and escaped, so the error names the field and value without carrying them.
    const std::string at = "/afford/task '" + printable(m.request_id(), 64) + "': ";
    PendingTask task;
    task.label = m.affordance_label();
    try {
      hierarchy.definition(task.label);
    } catch (const InvalidInput&) {
      node.count("bad_inputs");
      node.report_error(at + "label '" + printable(task.label, 64) +
                        "' is not in the hierarchy; not focused on");
      return;
    }
    if (m.use_region()) {
      const Eigen::Vector3d lo(m.region_min().x(), m.region_min().y(), m.region_min().z());
      const Eigen::Vector3d hi(m.region_max().x(), m.region_max().y(), m.region_max().z());
      if (m.header().frame_id() != params.world_frame || !lo.allFinite() || !hi.allFinite() ||
          (lo.array() > hi.array()).any()) {
        node.count("bad_inputs");
        node.report_error(at + "region in frame '" + printable(m.header().frame_id(), 64) +
                          "' is not a finite box (min <= max) in '" + params.world_frame +
                          "'; not focused on");
        return;
      }
      task.region = Eigen::AlignedBox3d(lo, hi);
    }
    task.received = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex);
    pending = std::move(task);
    node.count("tasks_received");
  }

  // The task pending now, if any (task_hold after it came).
  std::optional<PendingTask> pending_task() {
    std::lock_guard<std::mutex> lock(mutex);
    if (pending &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - pending->received).count() >
            params.task_hold) {
      pending.reset();
    }
    return pending;
  }
  // With `message` just taken from `frames`.
  void process_one() {
    const auto start = std::chrono::steady_clock::now();
    primitives.clear();
    ids.clear();
    dds::for_each_decoded(
        node, dds::ports::kPrimitives.topic, message.primitives(),
        [&](const auto& pm) {
          primitives.push_back(dds::from_msg(pm));
          ids.push_back(pm.id());
        },
        "primitive skipped");
    out.header(message.header());
    sources.clear();
    const std::optional<PendingTask> task = pending_task();
    if (uses(params, "hierarchy")) {
      const Eigen::Vector2d centre =
          params.extraction.action_radius > 0.0 ? base_position() : Eigen::Vector2d::Zero().eval();
      labels = params.labels;
      if (task && !labels.empty() && std::find(labels.begin(), labels.end(), task->label) == labels.end()) {
        labels.push_back(task->label);
      }
      extractor.extract(primitives, extraction[0], labels, centre,
                        task && task->region ? &*task->region : nullptr);
      node.set_counter("samples_evaluated", extraction[0].stats.samples);
      sources.push_back(
          {afford_msgs::msg::Affordance_Constants::SOURCE_HIERARCHY, &extraction[0], &ids, &actions[0]});
    }
    if (uses(params, "whole_body_rules")) {
      whole_body_rules(primitives, params.whole_body_rules, params.extraction, extraction[1]);
      sources.push_back(
          {afford_msgs::msg::Affordance_Constants::SOURCE_RULE_SET, &extraction[1], &ids, &actions[1]});
    }
    // Samples become actions: connected regions of a label, a few samples each.
    std::size_t action_count = 0;
    for (const auto& s : sources) {
      auto& of_source = actions[std::size_t(s.extraction - extraction.data())];
      grouper.group(*s.extraction, of_source, task && task->region ? &*task->region : nullptr);
      action_count += of_source.size();
    }
    node.set_counter("actions", action_count);
    // The task's own affordances (its label, within its region) go first, whatever the cap.
    std::size_t focused = 0;
    AffordanceFilter first;
    if (task) {
      first = [&](const Extraction& e, const Extraction::Affordance& a) {
        if (e.label(a) != task->label) return false;
        if (task->region && !(task->region->contains(e.e1(a).translation()) &&
                              (!a.bimanual() || task->region->contains(e.e2(a).translation())))) {
          return false;
        }
        ++focused;
        return true;
      };
    }
    const std::size_t dropped = to_msg(sources, embodiment.name, params.max_published, out, first);
    if (task) {
      node.count("task_frames");
      const std::size_t cap = params.max_published;  // 0: no cap
      node.set_counter("task_affordances", cap == 0 ? focused : std::min<std::size_t>(focused, cap));
    }
    affordances_writer.write(out);
    const auto us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    node.count("frames_processed");
    node.count("affordances_published", out.affordances().size());
    if (dropped > 0) node.count("affordances_truncated", dropped);
    node.set_counter("extract_us", std::uint64_t(us));
    node.log().debug("frame: {} primitives -> {} affordances ({} over max_published dropped) in {:.1f} ms",
                     primitives.size(), out.affordances().size(), dropped, us / 1000.0);
  }

  dds::Node& node;
  HierarchyNodeParams params;
  Embodiment embodiment;
  Hierarchy hierarchy;
  Extractor extractor;
  ActionGrouper grouper;  // worker thread only
  dds::Writer<afford_msgs::msg::AffordanceArrayPubSubType> affordances_writer;

  dds::NewestFirst<afford_msgs::msg::PrimitiveArray> frames;
  std::mutex mutex;  // X_WB, pending
  std::optional<PendingTask> pending;
  geometry::Pose3 X_WB;
  dds::TfListener tf;
  dds::StateOwner pose_owner;

  // Worker-thread state, reused every frame.
  afford_msgs::msg::PrimitiveArray message;
  std::vector<domain::Primitive> primitives;
  std::vector<std::uint32_t> ids;
  std::vector<std::string> labels;
  std::array<Extraction, 2> extraction;  // hierarchy, whole-body rules
  std::array<std::vector<Action>, 2> actions;
  std::vector<SourceExtraction> sources;
  afford_msgs::msg::AffordanceArray out;

  // Readers last: their callbacks use everything above.
  dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType> primitives_reader;
  std::optional<dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> pose_reader;
  std::optional<dds::Reader<afford_msgs::msg::TaskRequestPubSubType>> task_reader;
};

HierarchyNode::HierarchyNode(const HierarchyNodeParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("affordance_hierarchy", options);
  impl_ = std::make_unique<HierarchyNodeState>(*node_, params);
  std::string extractors;
  for (const auto& e : params.extractors) extractors += (extractors.empty() ? "" : ", ") + e;
  node_->log().info(
      "embodiment {}, extractors {}; listening on /afford/primitives; publishing /afford/affordances",
      impl_->embodiment.name, extractors);
}

HierarchyNode::~HierarchyNode() = default;

std::uint64_t HierarchyNode::run(std::uint64_t max_frames) {
  return dds::run_frames(*node_, stop_, max_frames, [this] {
    if (!impl_->frames.take(impl_->message, std::chrono::milliseconds(100))) return false;
    impl_->process_one();
    return true;
  });
}

}  // namespace afford::affordance_hierarchy
