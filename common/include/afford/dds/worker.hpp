// The worker loop every frame-processing node runs: take the next input (waiting at most a
// moment, so stop and shutdown are noticed), process it, count it; log the total at the end.
#pragma once

#include <atomic>
#include <cstdint>

#include "afford/dds/node.hpp"
#include "afford/dds/shutdown.hpp"

namespace afford::dds {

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
