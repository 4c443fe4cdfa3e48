// Per-topic statistics the monitor prints: count, bytes, and the rate over a sliding window.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>

namespace afford::monitor {

class TopicStats {
 public:
  using Clock = std::chrono::steady_clock;
  explicit TopicStats(Clock::duration window = std::chrono::seconds(2)) : window_(window) {}

  void add(std::size_t bytes, Clock::time_point now = Clock::now());
  // Messages per second over the window ending at `now`; 0 with fewer than two arrivals.
  double rate(Clock::time_point now = Clock::now()) const;
  std::uint64_t count() const { return count_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  Clock::duration window_;
  std::deque<Clock::time_point> arrivals_;
  std::uint64_t count_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace afford::monitor
