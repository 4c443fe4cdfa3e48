// Every profile of qos/afford_qos.xml loads by name and carries the policies DESIGN.md fixes.
#include <gtest/gtest.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstdlib>

#include "afford/common/error.hpp"
#include "afford/dds/participant.hpp"

using namespace eprosima::fastdds::dds;
using afford::dds::Participant;
using afford::dds::ParticipantOptions;

namespace {
const std::string kQosFile = AFFORD_SOURCE_DIR "/qos/afford_qos.xml";
constexpr int kDomain = 111;

ParticipantOptions options(const std::string& transport) {
  ParticipantOptions o;
  o.transport = transport;
  o.domain_id = kDomain;
  o.qos_file = kQosFile;
  return o;
}

DomainParticipantQos participant_profile(const std::string& name) {
  afford::dds::load_qos_file(kQosFile);
  DomainParticipantQos qos;
  EXPECT_EQ(DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(name, qos),
            ReturnCode_t::RETCODE_OK)
      << name;
  return qos;
}
}  // namespace

TEST(Qos, TransportProfilesLoadAndCreateParticipants) {
  for (const char* name : {"shm_udp", "loopback", "cross_host", "discovery_client"}) {
    Participant p(options(name));
    EXPECT_EQ(p.domain_id(), kDomain) << name;
  }
}

TEST(Qos, DefaultProfileIsSharedMemoryPlusUdpWithLargeSegments) {
  const auto qos = participant_profile("shm_udp");
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 2u);
  auto shm = std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(
      qos.transport().user_transports[0]);
  ASSERT_NE(shm, nullptr);
  EXPECT_GE(shm->segment_size(), 32u << 20);  // a 6 MB cloud with room for the history
  EXPECT_NE(std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
                qos.transport().user_transports[1]),
            nullptr);
}

TEST(Qos, LoopbackProfileUsesOnly127001) {
  const auto qos = participant_profile("loopback");
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports[0]);
  ASSERT_NE(udp, nullptr);
  ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
  EXPECT_EQ(udp->interfaceWhiteList[0], "127.0.0.1");
}

TEST(Qos, DiscoveryClientPointsAtLocalServer) {
  const auto qos = participant_profile("discovery_client");
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.discoveryProtocol,
            eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers.size(), 1u);
}

TEST(Qos, CrossHostTakesPeersFromEnvironment) {
  ::setenv("AFFORD_PEERS", "10.0.0.2,10.0.0.3:7412", 1);
  {
    Participant p(options("cross_host"));
    const auto& peers = p.get().get_qos().wire_protocol().builtin.initialPeersList;
    ASSERT_EQ(peers.size(), 2u);
    EXPECT_EQ(peers.begin()->port, 0u);  // 0: Fast DDS fills in the well-known ports
  }
  ::setenv("AFFORD_PEERS", "not-an-address", 1);
  EXPECT_THROW(Participant(options("cross_host")), afford::InvalidInput);
  ::unsetenv("AFFORD_PEERS");
}

TEST(Qos, EndpointProfilesCarryTheDesignedPolicies) {
  Participant p(options("loopback"));
  struct Expected {
    const char* profile;
    ReliabilityQosPolicyKind reliability;
    DurabilityQosPolicyKind durability;
    HistoryQosPolicyKind history;
    int depth;
  };
  for (const Expected& e :
       {Expected{"sensor_stream", BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, KEEP_LAST_HISTORY_QOS,
                 5},
        Expected{"state", RELIABLE_RELIABILITY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS, KEEP_LAST_HISTORY_QOS, 1},
        Expected{"command", RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, KEEP_ALL_HISTORY_QOS, -1},
        Expected{"status", BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, KEEP_LAST_HISTORY_QOS, 1}}) {
    const DataWriterQos w = afford::dds::writer_qos(p, e.profile);
    const DataReaderQos r = afford::dds::reader_qos(p, e.profile);
    EXPECT_EQ(w.reliability().kind, e.reliability) << e.profile;
    EXPECT_EQ(r.reliability().kind, e.reliability) << e.profile;
    EXPECT_EQ(w.durability().kind, e.durability) << e.profile;
    EXPECT_EQ(r.durability().kind, e.durability) << e.profile;
    EXPECT_EQ(w.history().kind, e.history) << e.profile;
    EXPECT_EQ(r.history().kind, e.history) << e.profile;
    if (e.depth > 0) {
      EXPECT_EQ(w.history().depth, e.depth) << e.profile;
      EXPECT_EQ(r.history().depth, e.depth) << e.profile;
    }
    EXPECT_EQ(w.endpoint().history_memory_policy,
              eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE)
        << e.profile;
  }
  const DataWriterQos status = afford::dds::writer_qos(p, "status");
  EXPECT_EQ(status.liveliness().kind, AUTOMATIC_LIVELINESS_QOS);
  EXPECT_EQ(status.liveliness().lease_duration.seconds, 3);
}

// ROS 2's tf2_ros QoS, so that a robot's robot_state_publisher and our readers match (and the
// fixed transforms reach a reader that joins late).
TEST(Qos, TfProfilesAreRos2s) {
  for (const bool realtime : {false, true}) {
    auto o = options("loopback");
    o.realtime = realtime;
    Participant p(o);
    const DataWriterQos tf_w = afford::dds::writer_qos(p, "tf");
    const DataReaderQos tf_r = afford::dds::reader_qos(p, "tf");
    for (const auto& [reliability, durability, kind, depth] :
         {std::tuple{tf_w.reliability().kind, tf_w.durability().kind, tf_w.history().kind,
                     tf_w.history().depth},
          std::tuple{tf_r.reliability().kind, tf_r.durability().kind, tf_r.history().kind,
                     tf_r.history().depth}}) {
      EXPECT_EQ(reliability, RELIABLE_RELIABILITY_QOS) << realtime;
      EXPECT_EQ(durability, VOLATILE_DURABILITY_QOS) << realtime;
      EXPECT_EQ(kind, KEEP_LAST_HISTORY_QOS) << realtime;
      EXPECT_EQ(depth, 100) << realtime;
    }
    const DataWriterQos static_w = afford::dds::writer_qos(p, "tf_static");
    const DataReaderQos static_r = afford::dds::reader_qos(p, "tf_static");
    EXPECT_EQ(static_w.reliability().kind, RELIABLE_RELIABILITY_QOS);
    EXPECT_EQ(static_r.reliability().kind, RELIABLE_RELIABILITY_QOS);
    EXPECT_EQ(static_w.durability().kind, TRANSIENT_LOCAL_DURABILITY_QOS);
    EXPECT_EQ(static_r.durability().kind, TRANSIENT_LOCAL_DURABILITY_QOS);
    EXPECT_EQ(static_w.history().depth, 1);
    EXPECT_EQ(static_r.history().depth, 100);
  }
}

TEST(Qos, UnknownProfilesAreNamedInTheError) {
  try {
    Participant p(options("no_such_transport"));
    FAIL();
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("'no_such_transport'"), std::string::npos);
  }
  Participant p(options("loopback"));
  EXPECT_THROW(afford::dds::writer_qos(p, "fast"), afford::InvalidInput);
}

TEST(Qos, RosTopicNamesMapToRtPrefix) {
  EXPECT_EQ(afford::dds::ros_to_dds_topic("/afford/camera/points"), "rt/afford/camera/points");
  EXPECT_THROW(afford::dds::ros_to_dds_topic("afford/x"), afford::InvalidInput);
  EXPECT_THROW(afford::dds::ros_to_dds_topic("/afford//x"), afford::InvalidInput);
  EXPECT_THROW(afford::dds::ros_to_dds_topic("/afford/x-y"), afford::InvalidInput);
}
