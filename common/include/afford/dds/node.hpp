// Node: what every component's DDS side shares. It owns a participant, publishes a
// ComponentStatus heartbeat on /afford/status (state, counters, last error), and gives
// readers an error handler that logs and counts exceptions so the node keeps running.
// Several nodes may live in one process (each with its own participant; Fast DDS delivers
// between them intra-process).
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "afford/common/log.hpp"
#include "afford/dds/participant.hpp"

namespace afford::dds {

// Every component is the ROS 2 node /afford/<component> in the ROS 2 graph (ros_discovery_info).
inline constexpr const char* kRosNamespace = "/afford";

enum class NodeState : std::uint8_t { Starting = 0, Running = 1, Degraded = 2, Error = 3, Stopping = 4 };

struct NodeOptions {
  ParticipantOptions participant;
  // Heartbeat period on /afford/status [s]; 0 disables the heartbeat.
  double status_period = 1.0;
};

class Node {
 public:
  // `component` names the node in logs and in ComponentStatus (e.g. "scene_source").
  Node(const std::string& component, const NodeOptions& options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& component() const { return component_; }
  Participant& participant() { return *participant_; }
  spdlog::logger& log() { return *log_; }

  // Adds `n` to the named counter reported in ComponentStatus.
  void count(const std::string& counter, std::uint64_t n = 1);
  // Sets a gauge-like counter (e.g. the last frame's stage time in microseconds).
  void set_counter(const std::string& counter, std::uint64_t value);
  std::uint64_t counter(const std::string& counter) const;
  // Logs an error, counts it under "errors" and reports it as last_error. The node goes on.
  void report_error(const std::string& message);
  void set_state(NodeState state);
  NodeState state() const { return state_.load(); }

  // For Reader's on_error: a callback's exception as "callback on <topic> failed: <what>",
  // counted under "callback_errors"; an undecodable sample as "<topic>: dropped a sample ..."
  // (the reader counts it, see status_counters). Both are reported like report_error().
  ErrorHandler error_handler();

  // Publishes one ComponentStatus now (the heartbeat thread calls it periodically).
  void publish_status();
  // The counters ComponentStatus reports: the node's own, its endpoints' QoS status (deadlines
  // missed, liveliness lost, samples lost, undecodable samples dropped: totals and per topic)
  // and the real-time settings.
  std::map<std::string, std::uint64_t> status_counters() const;
  // One line on how the node is connected, for logs when data does not arrive:
  // "<component>: 10 participants discovered (secured: 10 authenticated, 0 refused); no match yet
  // for reader /afford/hypotheses" (or "every endpoint matched").
  std::string connectivity() const;

 private:
  void heartbeat_loop();

  std::string component_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<Participant> participant_;
  struct StatusWriter;
  std::unique_ptr<StatusWriter> status_writer_;
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counters_;
  std::string last_error_;
  std::chrono::system_clock::time_point last_error_time_{};
  std::atomic<NodeState> state_{NodeState::Starting};
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  double status_period_ = 1.0;
  std::atomic<bool> stop_{false};
  std::thread heartbeat_;
};

}  // namespace afford::dds
