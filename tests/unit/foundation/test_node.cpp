// The DDS node runtime: typed readers/writers with the rt/ naming, the QoS profiles' behaviour
// (late joiners on state, no loss on command), exceptions in callbacks caught and counted, and
// the ComponentStatus heartbeat, and a state topic's one source (StateOwner).
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/input.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "test_support.hpp"

using namespace afford::dds;
using namespace std::chrono_literals;
using afford::test::eventually;

namespace {
constexpr int kDomain = 112;

ParticipantOptions options() {
  ParticipantOptions o;
  o.transport = "loopback";
  o.domain_id = kDomain;
  o.qos_file = AFFORD_SOURCE_DIR "/qos/afford_qos.xml";
  return o;
}

template <class W, class R>
bool matched(W& writer, R& reader) {
  return eventually([&] { return writer.matched_readers() > 0 && reader.matched_writers() > 0; });
}
}  // namespace

TEST(Node, WritersAndReadersMeetOnRtTopics) {
  Participant a(options()), b(options());
  Writer<geometry_msgs::msg::PoseStampedPubSubType> writer(a, "/afford/test/pose", "sensor_stream");
  EXPECT_EQ(writer.get().get_topic()->get_name(), "rt/afford/test/pose");
  std::atomic<int> received{0};
  std::atomic<double> last_z{0.0};
  Reader<geometry_msgs::msg::PoseStampedPubSubType> reader(
      b, "/afford/test/pose", "sensor_stream", [&](geometry_msgs::msg::PoseStamped& m, const auto&) {
        last_z = m.pose().position().z();
        ++received;
      });
  ASSERT_TRUE(matched(writer, reader));
  geometry_msgs::msg::PoseStamped m;
  m.pose().position().z(1.5);
  // Best effort: keep writing until one arrives.
  EXPECT_TRUE(eventually([&] {
    writer.write(m);
    return received > 0;
  }));
  EXPECT_DOUBLE_EQ(last_z, 1.5);
}

TEST(Node, StateProfileDeliversTheLatestSampleToLateJoiners) {
  Participant a(options());
  Writer<geometry_msgs::msg::PoseStampedPubSubType> writer(a, "/afford/test/state", "state");
  geometry_msgs::msg::PoseStamped m;
  for (int i = 1; i <= 3; ++i) {
    m.pose().position().x(i);
    writer.write(m);
  }
  Participant b(options());
  std::vector<double> seen;
  std::mutex mutex;
  Reader<geometry_msgs::msg::PoseStampedPubSubType> reader(
      b, "/afford/test/state", "state", [&](geometry_msgs::msg::PoseStamped& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        seen.push_back(s.pose().position().x());
      });
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return !seen.empty();
  }));
  std::this_thread::sleep_for(200ms);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(seen.size(), 1u);  // keep last 1
  EXPECT_DOUBLE_EQ(seen[0], 3.0);
}

TEST(Node, CommandProfileLosesNoRequest) {
  Participant a(options()), b(options());
  Writer<afford_msgs::msg::TaskRequestPubSubType> writer(a, "/afford/test/task", "command");
  std::atomic<int> received{0};
  std::atomic<bool> in_order{true};
  Reader<afford_msgs::msg::TaskRequestPubSubType> reader(
      b, "/afford/test/task", "command", [&](afford_msgs::msg::TaskRequest& t, const auto&) {
        if (t.request_id() != std::to_string(received.load())) in_order = false;
        ++received;
      });
  ASSERT_TRUE(matched(writer, reader));
  constexpr int kRequests = 200;
  afford_msgs::msg::TaskRequest t;
  for (int i = 0; i < kRequests; ++i) {
    t.request_id(std::to_string(i));
    ASSERT_TRUE(writer.write(t));
  }
  EXPECT_TRUE(eventually([&] { return received == kRequests; }));
  EXPECT_EQ(received, kRequests);
  EXPECT_TRUE(in_order);
}

TEST(Node, ExceptionsInCallbacksAreCountedAndTheReaderGoesOn) {
  NodeOptions node_options;
  node_options.participant = options();
  node_options.status_period = 0.0;
  Node node("test_node", node_options);
  Participant other(options());
  Writer<afford_msgs::msg::TaskRequestPubSubType> writer(other, "/afford/test/bad", "command");
  std::atomic<int> good{0};
  Reader<afford_msgs::msg::TaskRequestPubSubType> reader(
      node.participant(), "/afford/test/bad", "command",
      [&](afford_msgs::msg::TaskRequest& t, const auto&) {
        if (t.affordance_label() == "bad") throw afford::InvalidInput("label 'bad' is not in Table II");
        ++good;
      },
      node.error_handler());
  ASSERT_TRUE(matched(writer, reader));
  afford_msgs::msg::TaskRequest t;
  for (const char* label : {"G-Pr", "bad", "Sp", "bad", "Bi-Tn"}) {
    t.affordance_label(label);
    writer.write(t);
  }
  EXPECT_TRUE(eventually([&] { return good == 3 && node.counter("callback_errors") == 2; }));
  EXPECT_EQ(reader.counters().callback_errors, 2u);
  EXPECT_EQ(node.counter("errors"), 2u);
}

TEST(Node, AMessageOutOfTheWorldFrameIsCountedAndRefused) {
  NodeOptions node_options;
  node_options.participant = options();
  node_options.status_period = 0.0;
  Node node("test_node", node_options);
  EXPECT_TRUE(afford::dds::in_world_frame(node, "world", "world", "/afford/test", "bad_inputs", "ignored"));
  EXPECT_TRUE(afford::dds::in_world_frame(node, "", "world", "/afford/test", "bad_inputs", "ignored"));
  EXPECT_EQ(node.counter("bad_inputs"), 0u);
  EXPECT_FALSE(
      afford::dds::in_world_frame(node, "camera_optical", "world", "/afford/test", "bad_inputs", "ignored"));
  EXPECT_FALSE(afford::dds::in_world_frame(node, std::string(1 << 20, 'x'), "world", "/afford/test",
                                           "frames_rejected", "frame not used"));
  EXPECT_EQ(node.counter("bad_inputs"), 1u);
  EXPECT_EQ(node.counter("frames_rejected"), 1u);
  EXPECT_EQ(node.counter("errors"), 2u);  // each reported
}

TEST(Node, HeartbeatPublishesComponentStatus) {
  Participant monitor(options());
  std::mutex mutex;
  afford_msgs::msg::ComponentStatus last;
  std::atomic<int> received{0};
  Reader<afford_msgs::msg::ComponentStatusPubSubType> reader(
      monitor, "/afford/status", "status", [&](afford_msgs::msg::ComponentStatus& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        if (s.component_name() != "heartbeat_test") return;
        last = s;
        ++received;
      });
  NodeOptions node_options;
  node_options.participant = options();
  node_options.status_period = 0.1;
  Node node("heartbeat_test", node_options);
  node.set_state(NodeState::Running);
  node.count("frames", 7);
  node.report_error("file x.pcd: truncated");
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return received >= 3;
  }));
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(last.state(), std::uint8_t(NodeState::Running));
  EXPECT_EQ(last.last_error(), "file x.pcd: truncated");
  EXPECT_GT(last.uptime(), 0.0);
  std::map<std::string, std::uint64_t> counters;
  for (const auto& c : last.counters()) counters[c.name()] = c.value();
  // The node's own counters, and its endpoints' QoS totals (nothing missed on this quiet node).
  const std::map<std::string, std::uint64_t> expected = {{"frames", 7},           {"errors", 1},
                                                         {"deadlines_missed", 0}, {"liveliness_lost", 0},
                                                         {"samples_lost", 0},     {"undecodable_samples", 0}};
  EXPECT_EQ(counters, expected);
}

TEST(Node, SigtermRequestsShutdown) {
  install_shutdown_handlers();
  EXPECT_FALSE(shutdown_requested());
  EXPECT_FALSE(wait_for_shutdown(20ms));
  std::raise(SIGTERM);
  EXPECT_TRUE(wait_for_shutdown(1s));
}

TEST(Node, SeveralNodesLiveInOneProcess) {
  Participant monitor(options());
  std::mutex mutex;
  std::set<std::string> seen;
  Reader<afford_msgs::msg::ComponentStatusPubSubType> reader(
      monitor, "/afford/status", "status", [&](afford_msgs::msg::ComponentStatus& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        seen.insert(s.component_name());
      });
  NodeOptions node_options;
  node_options.participant = options();
  node_options.status_period = 0.1;
  Node first("first_in_process", node_options);
  Node second("second_in_process", node_options);
  // The two nodes also talk to each other in-process.
  Writer<afford_msgs::msg::TaskRequestPubSubType> writer(first.participant(), "/afford/test/in_process",
                                                         "command");
  std::atomic<int> received{0};
  Reader<afford_msgs::msg::TaskRequestPubSubType> task_reader(
      second.participant(), "/afford/test/in_process", "command",
      [&](afford_msgs::msg::TaskRequest&, const auto&) { ++received; }, second.error_handler());
  ASSERT_TRUE(matched(writer, task_reader));
  afford_msgs::msg::TaskRequest t;
  writer.write(t);
  EXPECT_TRUE(eventually([&] { return received == 1; }));
  EXPECT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return seen.count("first_in_process") == 1 && seen.count("second_in_process") == 1;
  }));
}

// A state topic has one source: the first writer's poses are taken; a stranger's, published
// while that writer lives, are refused and counted; once the first writer is gone (its component
// stopped or restarted), the next writer's are taken.
TEST(Node, AStateTopicFollowsItsFirstLiveWriter) {
  NodeOptions node_options;
  node_options.participant = options();
  node_options.status_period = 0.0;
  Node node("owner_test", node_options);
  StateOwner owner;
  std::mutex mutex;
  std::vector<double> taken;
  std::optional<Reader<geometry_msgs::msg::PoseStampedPubSubType>> reader;
  reader.emplace(node.participant(), "/afford/camera/pose", "state",
                 [&](geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo& info) {
                   if (!owner.admit(node, "/afford/camera/pose", info, *reader)) return;
                   std::lock_guard<std::mutex> lock(mutex);
                   taken.push_back(m.pose().position().x());
                 });
  const auto pose = [](double x) {
    geometry_msgs::msg::PoseStamped m;
    m.header().frame_id("world");
    m.pose().position().x(x);
    m.pose().orientation().w(1.0);
    return m;
  };
  const auto taken_count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return taken.size();
  };
  Participant camera(options()), stranger(options());
  auto owner_writer = std::make_unique<Writer<geometry_msgs::msg::PoseStampedPubSubType>>(
      camera, "/afford/camera/pose", "state");
  Writer<geometry_msgs::msg::PoseStampedPubSubType> stranger_writer(stranger, "/afford/camera/pose", "state");
  ASSERT_TRUE(eventually([&] { return reader->matched_writers() == 2; }))
      << "waited for both writers to match";
  auto m = pose(1.0);
  owner_writer->write(m);
  ASSERT_TRUE(eventually([&] { return taken_count() == 1; })) << "waited for the first writer's pose";
  m = pose(9.0);
  stranger_writer.write(m);
  ASSERT_TRUE(eventually([&] { return node.counter("foreign_writer_samples") == 1; }))
      << "waited for the stranger's pose to be refused";
  m = pose(2.0);
  owner_writer->write(m);
  ASSERT_TRUE(eventually([&] { return taken_count() == 2; })) << "waited for the owner's second pose";

  owner_writer.reset();  // the camera's driver stops
  ASSERT_TRUE(eventually([&] { return reader->matched_writers() == 1; }))
      << "waited for the owner to unmatch";
  m = pose(3.0);
  stranger_writer.write(m);
  ASSERT_TRUE(eventually([&] { return taken_count() == 3; })) << "waited for the next writer's pose";
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(taken, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(node.counter("foreign_writer_samples"), 1u);
  reader.reset();
}

// Every node is a ROS 2 node in the ROS 2 graph, announced as rmw_fastrtps_cpp does: on the DDS
// topic ros_discovery_info (no rt/ prefix; reliable, transient local, so a late joiner such as
// `ros2 node list` gets it), its participant's GID and, per node, the namespace, the name and the
// GIDs of its readers and writers (each a GUID: 12-byte prefix, 4-byte entity id, 8 zero bytes),
// published again when an endpoint comes or goes.
TEST(Node, AnnouncesItselfOnRosDiscoveryInfoAsRos2NodesDo) {
  ParticipantOptions o = options();
  o.domain_id = kDomain + 100;
  Node node("perception", NodeOptions{o, 0.0});
  Writer<afford_msgs::msg::TaskRequestPubSubType> writer(node.participant(), "/afford/task", "command");
  std::optional<Reader<geometry_msgs::msg::PoseStampedPubSubType>> reader;
  reader.emplace(node.participant(), "/afford/camera/pose", "state",
                 [](geometry_msgs::msg::PoseStamped&, const eprosima::fastdds::dds::SampleInfo&) {});

  // The graph reader joins late, with rmw_fastrtps's subscription QoS.
  Participant graph(o);
  using Info = rmw_dds_common::msg::ParticipantEntitiesInfo;
  auto& topic = graph.topic(
      "ros_discovery_info",
      eprosima::fastdds::dds::TypeSupport(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType()));
  EXPECT_EQ(topic.get_type_name(), "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
  auto qos = graph.subscriber().get_default_datareader_qos();
  qos.reliability().kind = eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = eprosima::fastdds::dds::KEEP_ALL_HISTORY_QOS;
  auto* raw = graph.subscriber().create_datareader(&topic, qos);
  ASSERT_NE(raw, nullptr);
  const auto gid_of = [](const eprosima::fastrtps::rtps::GUID_t& g) {
    std::array<std::uint8_t, 24> d{};
    std::copy(std::begin(g.guidPrefix.value), std::end(g.guidPrefix.value), d.begin());
    std::copy(std::begin(g.entityId.value), std::end(g.entityId.value), d.begin() + 12);
    return d;
  };
  const auto contains = [](const std::vector<rmw_dds_common::msg::Gid>& seq,
                           const std::array<std::uint8_t, 24>& gid) {
    return std::any_of(seq.begin(), seq.end(), [&](const auto& g) { return g.data() == gid; });
  };
  std::optional<Info> last;
  const auto take_all = [&] {
    Info info;
    eprosima::fastdds::dds::SampleInfo si;
    while (raw->take_next_sample(&info, &si) == ReturnCode_t::RETCODE_OK) {
      if (si.valid_data && info.gid().data() == gid_of(node.participant().get().guid())) last = info;
    }
  };
  const auto reader_gid = gid_of(reader->get().guid()), writer_gid = gid_of(writer.get().guid());
  ASSERT_TRUE(eventually(
      [&] {
        take_all();
        return last && last->node_entities_info_seq().size() == 1 &&
               contains(last->node_entities_info_seq()[0].reader_gid_seq(), reader_gid) &&
               contains(last->node_entities_info_seq()[0].writer_gid_seq(), writer_gid);
      },
      60s))
      << "waited for the node's ros_discovery_info with its reader and writer";
  const auto& entry = last->node_entities_info_seq()[0];
  EXPECT_EQ(entry.node_namespace(), "/afford");
  EXPECT_EQ(entry.node_name(), "perception");
  EXPECT_FALSE(contains(entry.reader_gid_seq(), writer_gid));
  EXPECT_FALSE(contains(entry.writer_gid_seq(), reader_gid));
  // The heartbeat's writer (/afford/status) is one of the node's writers too.
  EXPECT_EQ(entry.writer_gid_seq().size(), 2u);
  EXPECT_EQ(entry.reader_gid_seq().size(), 1u);

  // A reader removed: announced again without it.
  reader.reset();
  ASSERT_TRUE(eventually(
      [&] {
        take_all();
        return last->node_entities_info_seq()[0].reader_gid_seq().empty();
      },
      60s))
      << "waited for the announcement without the removed reader";
  graph.subscriber().delete_datareader(raw);
}
