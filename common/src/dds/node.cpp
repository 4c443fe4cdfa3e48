#include "afford/dds/node.hpp"

#include <unistd.h>

#include "afford/dds/conversions.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"

namespace afford::dds {

struct Node::StatusWriter {
  Writer<afford_msgs::msg::ComponentStatusPubSubType> writer;
  afford_msgs::msg::ComponentStatus message;
  StatusWriter(Participant& p) : writer(p, "/afford/status", "status") {}
};

Node::Node(const std::string& component, const NodeOptions& options)
    : component_(component), log_(afford::log::get(component)), status_period_(options.status_period) {
  ParticipantOptions participant_options = options.participant;
  if (participant_options.name == "afford") participant_options.name = "afford_" + component;
  participant_ = std::make_unique<Participant>(participant_options);
  status_writer_ = std::make_unique<StatusWriter>(*participant_);
  log_->debug("participant on domain {} with profile '{}' from {}", participant_->domain_id(),
              participant_options.transport, participant_->qos_file());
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
  log_->error("{}", message);
  std::lock_guard<std::mutex> lock(mutex_);
  counters_["errors"] += 1;
  last_error_ = message;
  last_error_time_ = std::chrono::system_clock::now();
}

void Node::set_state(NodeState state) { state_ = state; }

ErrorHandler Node::error_handler() {
  return [this](const std::string& topic, const std::string& what) {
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
    std::lock_guard<std::mutex> lock(mutex_);
    m.counters().resize(counters_.size());
    std::size_t i = 0;
    for (const auto& [name, value] : counters_) {
      m.counters()[i].name(name);
      m.counters()[i].value(value);
      ++i;
    }
    m.last_error(last_error_);
    if (!last_error_.empty()) set_stamp(m.last_error_stamp(), last_error_time_);
  }
  status_writer_->writer.write(m);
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
