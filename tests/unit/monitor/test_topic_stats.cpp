#include <gtest/gtest.h>

#include "afford/monitor/topic_stats.hpp"

using afford::monitor::TopicStats;
using namespace std::chrono_literals;

TEST(TopicStats, RateOverTheWindow) {
  TopicStats stats(2s);
  const auto t0 = TopicStats::Clock::time_point{} + 100s;
  EXPECT_DOUBLE_EQ(stats.rate(t0), 0.0);
  for (int i = 0; i < 21; ++i) stats.add(1000, t0 + i * 100ms);  // 10 Hz for 2 s
  EXPECT_NEAR(stats.rate(t0 + 2s), 10.0, 1e-9);
  EXPECT_EQ(stats.count(), 21u);
  EXPECT_EQ(stats.bytes(), 21000u);
  // Nothing arrives for 5 s: the window empties and the rate drops to zero.
  EXPECT_DOUBLE_EQ(stats.rate(t0 + 7s), 0.0);
}
