// The real-time profile: the realtime.* QoS as documented in qos/afford_qos.xml, missed deadlines
// and lost liveliness counted per endpoint and reported in ComponentStatus, and the process
// settings (SCHED_FIFO, CPU affinity, mlockall) applied or refused with a warning.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <fstream>
#include <thread>

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/realtime.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "dds_test_support.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"

using namespace afford::dds;
using namespace std::chrono_literals;
using afford::test::eventually;

namespace {
constexpr int kDomain = 117;  // 113 is the perception node test's

ParticipantOptions realtime_options() {
  ParticipantOptions o = afford::test::loopback_participant(kDomain);
  o.realtime = true;  // replaces the loopback profile by the shared-memory-only one
  return o;
}
}  // namespace

TEST(Realtime, ProfilesAreSharedMemoryOnlyWithDeadlinesLivelinessAndPreallocatedHistory) {
  Participant p(realtime_options());
  const auto& transport = p.get().get_qos().transport();
  EXPECT_FALSE(transport.use_builtin_transports);
  ASSERT_EQ(transport.user_transports.size(), 1u);
  EXPECT_NE(dynamic_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(
                transport.user_transports[0].get()),
            nullptr);

  const auto sensor = writer_qos(p, "sensor_stream");
  EXPECT_EQ(sensor.deadline().period, eprosima::fastrtps::Duration_t(0, 200000000));
  EXPECT_EQ(sensor.liveliness().kind, eprosima::fastdds::dds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
  EXPECT_EQ(sensor.liveliness().lease_duration, eprosima::fastrtps::Duration_t(1, 0));
  EXPECT_EQ(sensor.reliability().kind,
            eprosima::fastdds::dds::BEST_EFFORT_RELIABILITY_QOS);  // as ROS 2's sensor data
  EXPECT_EQ(sensor.history().depth, 5);
  EXPECT_EQ(sensor.resource_limits().allocated_samples, 5);
  EXPECT_EQ(sensor.endpoint().history_memory_policy,
            eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE);
  const auto state = reader_qos(p, "state");
  EXPECT_EQ(state.deadline().period, eprosima::fastrtps::Duration_t(2, 0));
  EXPECT_EQ(state.durability().kind, eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(state.resource_limits().allocated_samples, 1);
  const auto command = writer_qos(p, "command");
  EXPECT_EQ(command.history().kind, eprosima::fastdds::dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(command.deadline().period, eprosima::fastrtps::c_TimeInfinite);  // commands are sporadic
  EXPECT_EQ(command.liveliness().lease_duration, eprosima::fastrtps::Duration_t(2, 0));
}

TEST(Realtime, SilentStreamCountsMissedDeadlinesAndLostLivelinessInComponentStatus) {
  NodeOptions node_options;
  node_options.participant = realtime_options();
  node_options.status_period = 0.0;  // published by hand below
  Node node("rt_listener", node_options);
  std::atomic<int> received{0};
  Reader<geometry_msgs::msg::PoseStampedPubSubType> reader(
      node.participant(), "/afford/test/rt_stream", "sensor_stream",
      [&](geometry_msgs::msg::PoseStamped&, const auto&) { ++received; });

  Participant other(realtime_options());
  std::map<std::string, std::uint64_t> reported;
  std::mutex mutex;
  Reader<afford_msgs::msg::ComponentStatusPubSubType> status(
      other, "/afford/status", "status", [&](afford_msgs::msg::ComponentStatus& m, const auto&) {
        if (m.component_name() != "rt_listener") return;
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& c : m.counters()) reported[c.name()] = c.value();
      });
  {
    Writer<geometry_msgs::msg::PoseStampedPubSubType> writer(other, "/afford/test/rt_stream",
                                                             "sensor_stream");
    ASSERT_TRUE(eventually([&] { return writer.matched_readers() > 0 && reader.matched_writers() > 0; }));
    geometry_msgs::msg::PoseStamped m;
    ASSERT_TRUE(eventually([&] {
      writer.write(m);
      return received > 0;
    }));
    // Then silence: the 200 ms deadline passes at once, the 1 s manual lease a second later.
    ASSERT_TRUE(eventually(
        [&] { return reader.counters().deadlines_missed > 0 && reader.counters().liveliness_lost > 0; },
        30s));
    EXPECT_GT(writer.counters().deadlines_missed.load(), 0u);
    EXPECT_TRUE(eventually([&] { return writer.counters().liveliness_lost > 0; }, 30s));
    const auto counters = node.status_counters();
    EXPECT_GE(counters.at("deadlines_missed"), 1u);
    EXPECT_GE(counters.at("liveliness_lost"), 1u);
    EXPECT_GE(counters.at("deadlines_missed /afford/test/rt_stream"), 1u);
    EXPECT_EQ(counters.count("samples_lost /afford/test/rt_stream"), 0u);
  }
  // The same counters reach a monitor in ComponentStatus.
  ASSERT_TRUE(eventually([&] {
    node.publish_status();
    std::lock_guard<std::mutex> lock(mutex);
    return reported.count("liveliness_lost /afford/test/rt_stream") == 1;
  }));
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_GE(reported.at("deadlines_missed"), 1u);
}

TEST(Realtime, CpuListsAreParsedAndBadOnesNamed) {
  EXPECT_EQ(parse_cpu_list("0,2-3"), 0b1101u);
  EXPECT_EQ(parse_cpu_list("5"), 1u << 5);
  for (const char* bad : {"", "a", "1,,2", "3-1", "64", "1-x", "-1"}) {
    try {
      parse_cpu_list(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const afford::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
  auto log = afford::log::get("test_realtime");
  RealtimeOptions o;
  o.priority = 120;
  EXPECT_THROW(apply_realtime(o, *log), afford::InvalidInput);
}

// Run in a thread of its own: priority and affinity are per thread, and the test's main thread
// keeps its normal scheduling.
TEST(Realtime, ProcessSettingsTakeEffectOrAreReportedAsRefused) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof(allowed), &allowed), 0);
  int first = 0;
  while (!CPU_ISSET(first, &allowed)) ++first;
  std::thread([&] {
    auto log = afford::log::get("test_realtime");
    RealtimeOptions o;
    o.priority = 1;
    o.cpus = std::to_string(first);
    o.lock_memory = true;
    const RealtimeStatus s = apply_realtime(o, *log);
    EXPECT_TRUE(s.requested);
    EXPECT_EQ(s.cpu_mask, std::uint64_t{1} << first);
    int policy = 0;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    if (s.priority == 1) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(param.sched_priority, 1);
    } else {
      EXPECT_EQ(policy, SCHED_OTHER);  // refused: warned and left as it was
    }
    // VmLck in /proc/self/status is non-zero exactly when mlockall took effect.
    std::ifstream proc("/proc/self/status");
    std::string line;
    long locked_kb = 0;
    while (std::getline(proc, line))
      if (line.rfind("VmLck:", 0) == 0) locked_kb = std::stol(line.substr(6));
#ifndef AFFORD_TEST_UNDER_ASAN
    EXPECT_EQ(s.memory_locked, locked_kb > 0) << "VmLck " << locked_kb << " kB";
#else
    (void)locked_kb;  // ASan intercepts mlockall as a no-op (it would lock its terabytes of shadow)
#endif
    EXPECT_EQ(realtime_status().priority, s.priority);
    munlockall();
  }).join();
}
