// Helpers for the tests that run nodes over DDS: loopback participants on a domain of the test's
// own (so tests running in parallel do not see each other), with the repository's QoS profiles.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <mutex>
#include <vector>

#include "afford/dds/conversions.hpp"
#include "afford/dds/node.hpp"
#include "test_support.hpp"
#include "tf2_msgs/msg/TFMessage.h"

namespace afford::test {

// A /tf or /tf_static message of one transform X_parent_child stamped `sec`.
inline tf2_msgs::msg::TFMessage tf_message(const std::string& parent, const std::string& child,
                                           const geometry::Pose3& X_parent_child, std::int32_t sec) {
  tf2_msgs::msg::TFMessage m;
  m.transforms().emplace_back();
  auto& t = m.transforms().back();
  t.header().stamp().sec(sec);
  t.header().frame_id(parent);
  t.child_frame_id(child);
  dds::to_msg(X_parent_child, t.transform());
  return m;
}

// ctest runs each case of a test executable as a process of its own, two at a time: the cases of
// one fixture need a domain each. The domain `table` gives the running case, by its name.
inline int domain_of_this_test(std::initializer_list<std::pair<const char*, int>> table) {
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  for (const auto& [test, domain] : table) {
    if (name == test) return domain;
  }
  ADD_FAILURE() << "no DDS domain for test " << name;
  return 0;
}

inline dds::ParticipantOptions loopback_participant(int domain) {
  dds::ParticipantOptions o;
  o.transport = "loopback";
  o.domain_id = domain;
  o.qos_file = AFFORD_SOURCE_DIR "/qos/afford_qos.xml";
  return o;
}

// A node on that participant; status_period 0 = no heartbeat unless the test wants one.
inline dds::NodeOptions loopback_node(int domain, double status_period = 0.0) {
  dds::NodeOptions options;
  options.participant = loopback_participant(domain);
  options.status_period = status_period;
  return options;
}

// Keeps every message a reader delivers, for the test thread to wait on and look at.
template <class Message>
class Inbox {
 public:
  // The reader callback: `dds::Reader<...>(participant, topic, profile, inbox.callback())`.
  auto callback() {
    return [this](Message& m, const auto&) {
      std::lock_guard<std::mutex> lock(mutex_);
      messages_.push_back(m);
    };
  }
  bool at_least(std::size_t n) {
    return eventually([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return messages_.size() >= n;
    });
  }
  Message last() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.back();
  }
  std::vector<Message> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }

 private:
  std::mutex mutex_;
  std::vector<Message> messages_;
};

}  // namespace afford::test
