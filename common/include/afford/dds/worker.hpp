// The worker loop every frame-processing node runs: take the next input (waiting at most a
// moment, so stop and shutdown are noticed), process it, count it; log the total at the end.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

#include "afford/dds/node.hpp"
#include "afford/dds/shutdown.hpp"

namespace afford::dds {

// The shell every component's node class shares: the node runtime, the component's state (a
// struct defined in its .cpp; the derived class declares its destructor there, where the state is
// complete) and a stop flag. The state is destroyed first: its readers' callbacks use the node.
template <class State>
class Component {
 public:
  // Makes run() return after the frame in progress (from any thread).
  void stop() { stop_ = true; }
  Node& node() { return *node_; }

 protected:
  Component() = default;
  ~Component() { impl_.reset(); }
  std::unique_ptr<Node> node_;
  std::unique_ptr<State> impl_;
  std::atomic<bool> stop_{false};
};

// Calls `step()` until `stop`, a shutdown request or `max_frames` processed frames (0: no limit);
// `step()` returns whether it processed a frame (false: nothing arrived in time). Returns the
// frames processed. The node is Running meanwhile.
template <class Step>
std::uint64_t run_frames(Node& node, const std::atomic<bool>& stop, std::uint64_t max_frames, Step&& step) {
  node.set_state(NodeState::Running);
  std::uint64_t processed = 0;
  while (!stop && !shutdown_requested() && (max_frames == 0 || processed < max_frames)) {
    if (step()) ++processed;
  }
  node.log().info("processed {} frame(s), dropped {}", processed, node.counter("frames_dropped"));
  return processed;
}

}  // namespace afford::dds
