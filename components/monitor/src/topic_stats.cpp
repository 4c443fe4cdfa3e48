#include "afford/monitor/topic_stats.hpp"

namespace afford::monitor {

void TopicStats::add(std::size_t bytes, Clock::time_point now) {
  ++count_;
  bytes_ += bytes;
  arrivals_.push_back(now);
  while (!arrivals_.empty() && now - arrivals_.front() > window_) arrivals_.pop_front();
}

double TopicStats::rate(Clock::time_point now) const {
  // Arrivals inside the window; the rate is (n - 1) intervals over the span they cover.
  std::size_t first = 0;
  while (first < arrivals_.size() && now - arrivals_[first] > window_) ++first;
  const std::size_t n = arrivals_.size() - first;
  if (n < 2) return 0.0;
  const double span = std::chrono::duration<double>(arrivals_.back() - arrivals_[first]).count();
  return span > 0.0 ? double(n - 1) / span : 0.0;
}

}  // namespace afford::monitor
