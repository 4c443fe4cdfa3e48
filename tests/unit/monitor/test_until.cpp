// --until's TOPIC=N: a topic the monitor listens to and a positive count, else refused by name.
#include <gtest/gtest.h>

#include "afford/common/error.hpp"
#include "afford/monitor/monitor_node.hpp"

using afford::monitor::parse_until;

TEST(MonitorUntil, ATopicAndAPositiveCountOrTheArgumentIsNamed) {
  EXPECT_EQ(parse_until("primitives=3"), std::make_pair(std::string("primitives"), std::uint64_t(3)));
  EXPECT_EQ(parse_until("status=120").second, 120u);
  for (const char* bad :
       {"primitives", "primitives=", "primitives=0", "primitives=3x", "primitives=-1", "lidar=2", "=2"}) {
    try {
      parse_until(bad);
      ADD_FAILURE() << "accepted --until '" << bad << "'";
    } catch (const afford::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
}
