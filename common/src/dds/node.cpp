#include "afford/dds/node.hpp"

#include "afford/common/error.hpp"

#include <unistd.h>

#include <algorithm>

#include "afford/dds/conversions.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/realtime.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"

namespace afford::dds {

struct Node::StatusWriter {
  Writer<afford_msgs::msg::ComponentStatusPubSubType> writer;
  afford_msgs::msg::ComponentStatus message;
  StatusWriter(Participant& p) : writer(p, dds::ports::kStatus) {}
};

Node::Node(const std::string& component, const NodeOptions& options)
    : component_(component), log_(afford::log::get(component)), status_period_(options.status_period) {
  participant_ = std::make_unique<Participant>(component_participant(options.participant, component));
  participant_->announce_node(kRosNamespace, component_);
  status_writer_ = std::make_unique<StatusWriter>(*participant_);
  log_->debug("participant on domain {} with profile '{}' from {}", participant_->domain_id(),
              options.participant.transport, participant_->qos_file());
  if (status_period_ > 0.0) heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

Node::~Node() {
  set_state(NodeState::Stopping);
  stop_ = true;
  if (heartbeat_.joinable()) heartbeat_.join();
  publish_status();  // a last word, so monitors see the node stop rather than vanish
  status_writer_.reset();
  participant_.reset();
}

void Node::count(const std::string& counter, std::uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_[counter] += n;
}

void Node::set_counter(const std::string& counter, std::uint64_t value) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_[counter] = value;
}

std::uint64_t Node::counter(const std::string& counter) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = counters_.find(counter);
  return it == counters_.end() ? 0 : it->second;
}

void Node::report_error(const std::string& message) {
  // Errors quote input from the domain (frame ids, labels, field names): bounded and escaped
  // before they reach the log and every later ComponentStatus.
  const std::string safe = printable(message, 2000);
  log_->error("{}", safe);
  std::lock_guard<std::mutex> lock(mutex_);
  counters_["errors"] += 1;
  last_error_ = safe;
  last_error_time_ = std::chrono::system_clock::now();
}

void Node::set_state(NodeState state) { state_ = state; }

ErrorHandler Node::error_handler() {
  return [this](const std::string& topic, ReaderFault fault, const std::string& what) {
    if (fault == ReaderFault::Undecodable) {
      report_error(topic + ": " + what);  // counted by the reader: "undecodable_samples"
      return;
    }
    count("callback_errors");
    report_error("callback on " + topic + " failed: " + what);
  };
}

void Node::publish_status() {
  auto& m = status_writer_->message;
  const auto now = std::chrono::system_clock::now();
  set_stamp(m.header().stamp(), now);
  m.header().frame_id("");
  m.component_name(component_);
  m.pid(static_cast<std::int32_t>(::getpid()));
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  m.host(host);
  m.state(static_cast<std::uint8_t>(state_.load()));
  m.uptime(std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
  {
    const auto all = status_counters();
    std::lock_guard<std::mutex> lock(mutex_);
    m.counters().resize(all.size());
    std::size_t i = 0;
    for (const auto& [name, value] : all) {
      m.counters()[i].name(name);
      m.counters()[i].value(value);
      ++i;
    }
    m.last_error(last_error_);
    if (!last_error_.empty()) set_stamp(m.last_error_stamp(), last_error_time_);
  }
  status_writer_->writer.write(m);
}

std::string Node::connectivity() const {
  const PeerCounts peers = participant_->peers();
  std::string out = component_ + ": " + std::to_string(peers.discovered) + " participant(s) discovered";
  if (participant_->secure()) {
    out += " (secured: " + std::to_string(peers.authorized) + " authenticated, " +
           std::to_string(peers.unauthorized) + " refused, " + std::to_string(peers.removals_dropped) +
           " unauthenticated removals dropped)";
  }
  std::string unmatched;
  for (const auto& e : participant_->endpoints()) {
    if (e.matched > 0 || e.topic == ports::kStatus.topic) continue;
    unmatched += (unmatched.empty() ? "" : ", ") + std::string(e.writer ? "writer " : "reader ") + e.topic;
  }
  return out + (unmatched.empty() ? "; every endpoint matched" : "; no match yet for " + unmatched);
}

std::map<std::string, std::uint64_t> Node::status_counters() const {
  std::map<std::string, std::uint64_t> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out = counters_;
  }
  // The endpoints' QoS status: totals always (0 says "watched, nothing missed"), and per
  // topic where something happened, e.g. "deadlines_missed /afford/camera/points".
  std::uint64_t deadlines = 0, liveliness = 0, lost = 0, undecodable = 0;
  for (const auto& e : participant_->endpoints()) {
    deadlines += e.deadlines_missed, liveliness += e.liveliness_lost, lost += e.samples_lost;
    undecodable += e.undecodable;
    if (e.undecodable > 0) out["undecodable_samples " + e.topic] += e.undecodable;
    const std::string side = e.writer ? " (writer)" : "";
    if (e.deadlines_missed > 0) out["deadlines_missed " + e.topic + side] += e.deadlines_missed;
    if (e.liveliness_lost > 0) out["liveliness_lost " + e.topic + side] += e.liveliness_lost;
    if (e.samples_lost > 0) out["samples_lost " + e.topic] += e.samples_lost;
  }
  out["deadlines_missed"] = deadlines;
  out["liveliness_lost"] = liveliness;
  out["samples_lost"] = lost;
  out["undecodable_samples"] = undecodable;
  if (participant_->secure()) {
    const PeerCounts peers = participant_->peers();
    out["participant_removals_dropped"] = peers.removals_dropped;
    out["participants_removed"] = std::uint64_t(std::max(peers.removed, 0));
  }
  // What the real-time process settings achieved (0 when not asked for or not permitted).
  const RealtimeStatus rt = realtime_status();
  if (rt.requested) {
    out["rt_priority"] = static_cast<std::uint64_t>(rt.priority);
    out["rt_memory_locked"] = rt.memory_locked ? 1 : 0;
    out["rt_cpu_mask"] = rt.cpu_mask;
  }
  return out;
}

void Node::heartbeat_loop() {
  const auto period = std::chrono::duration<double>(status_period_);
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    publish_status();
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    while (!stop_ && std::chrono::steady_clock::now() < next) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

}  // namespace afford::dds
