#include "afford/visualizer/visualizer_node.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/ports.hpp"
#include "afford/visualizer/markers.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

namespace afford::visualizer {

struct VisualizerNodeState {
  VisualizerNodeState(dds::Node& node, const RenderParams& params)
      : node(node), params(params), markers(node.participant(), dds::ports::kMarkers) {
    reader.emplace(
        node.participant(), dds::ports::kAffordances,
        [this](afford_msgs::msg::AffordanceArray& m, const auto&) { on_affordances(m); },
        node.error_handler());
  }

  // Draws on the reader's thread: a message is turned into markers as it comes.
  void on_affordances(const afford_msgs::msg::AffordanceArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    try {
      to_markers(from_msg(m), params, m.header(), message);
    } catch (const InvalidInput& e) {
      dds::reject_input(node, dds::ports::kAffordances.topic, e.what(), "message skipped");
      return;
    }
    markers.write(message);
    node.count("messages_drawn");
    ++drawn;
    changed.notify_one();
  }

  // True when a message was drawn since the last call, waiting at most `timeout`.
  bool next_drawn(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex);
    if (!changed.wait_for(lock, timeout, [&] { return drawn > counted; })) return false;
    ++counted;
    return true;
  }

  dds::Node& node;
  RenderParams params;
  dds::Writer<visualization_msgs::msg::MarkerArrayPubSubType> markers;
  std::mutex mutex;
  std::condition_variable changed;
  visualization_msgs::msg::MarkerArray message;
  std::uint64_t drawn = 0, counted = 0;
  // The reader last: its callback uses everything above.
  std::optional<dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType>> reader;
};

VisualizerNode::VisualizerNode(const RenderParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("visualizer", options);
  impl_ = std::make_unique<VisualizerNodeState>(*node_, params);
  node_->log().info("drawing {} on {}", dds::ports::kAffordances.topic, dds::ports::kMarkers.topic);
}

VisualizerNode::~VisualizerNode() = default;

std::uint64_t VisualizerNode::run(std::uint64_t max_messages) {
  return dds::run_frames(*node_, stop_, max_messages,
                         [this] { return impl_->next_drawn(std::chrono::milliseconds(100)); });
}

}  // namespace afford::visualizer
