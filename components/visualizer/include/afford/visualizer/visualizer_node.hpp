// The visualizer DDS node: affordances as rviz2 markers. Ports:
//   in  /afford/affordances  afford_msgs/msg/AffordanceArray         state (a message with a bad
//       pose is skipped whole, counted as bad_inputs and named in last_error)
//   out /afford/markers      visualization_msgs/msg/MarkerArray      state: one LINE_LIST per
//       label, in the affordances' frame, after a DELETEALL
//   out /afford/status       afford_msgs/msg/ComponentStatus         status: counters
//       messages_drawn, bad_inputs
#pragma once

#include <cstdint>
#include <memory>

#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/visualizer/render.hpp"

namespace afford::visualizer {

struct VisualizerNodeState;

class VisualizerNode : public dds::Component<VisualizerNodeState> {
 public:
  VisualizerNode(const RenderParams& params, const dds::NodeOptions& options);
  ~VisualizerNode();
  // Draws every AffordanceArray that arrives until shutdown, or until `max_messages` were drawn
  // (0: no limit). Returns the messages drawn.
  std::uint64_t run(std::uint64_t max_messages = 0);
};

}  // namespace afford::visualizer
