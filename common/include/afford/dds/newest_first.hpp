// The hand-off of a node's sensor-rate input from its DDS callback to its worker thread, newest
// first: a message arriving while the worker is busy waits in one slot, replacing (and counting
// as dropped) the one waiting before it, so a slow frame never blocks DDS and the worker always
// takes the newest. Used by perception (clouds) and the affordance hierarchy (primitives).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <utility>

#include "afford/dds/node.hpp"

namespace afford::dds {

template <class Message>
class NewestFirst {
 public:
  // From the DDS callback: `m` waits for the worker (moved from); a message still waiting is
  // replaced and counted in `node`'s `dropped_counter`.
  void offer(Message& m, Node& node, const char* dropped_counter = "frames_dropped") {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) node.count(dropped_counter);
    waiting_ = std::move(m);
    pending_ = true;
    ready_.notify_one();
  }
  // From the worker: swaps the waiting message into `out` if one arrives within `timeout`.
  bool take(Message& out, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [&] { return pending_; })) return false;
    std::swap(out, waiting_);
    pending_ = false;
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  bool pending_ = false;
  Message waiting_;
};

}  // namespace afford::dds
