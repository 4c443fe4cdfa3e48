// The type support every afford Writer and Reader registers (afford/dds/participant.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <vector>

#include "afford/dds/node.hpp"
#include "afford/dds/participant.hpp"
#include "dds_test_support.hpp"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "test_support.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

// A type support that writes whatever bytes it is given under another type's name: how a
// broken or hostile peer's samples look to an afford reader.
class RawBytesType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawBytesType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 64 * 1024;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<Bytes*>(data);
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<Bytes*>(data)->size()); };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

Bytes cdr_of(sensor_msgs::msg::PointCloud2& message) {
  sensor_msgs::msg::PointCloud2PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  EXPECT_TRUE(type.serialize(&message, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

}  // namespace

// A regression of fuzz_point_cloud2 (tests/fuzz): a PointCloud2 sample whose is_dense byte is
// neither 0 nor 1 made the generated type support throw out of Fast DDS's reader thread, which
// terminates the process. The type support every afford Reader uses refuses it instead.
TEST(Conversions, MalformedCdrSampleDoesNotDeserializeInsteadOfThrowing) {
  using Type = sensor_msgs::msg::PointCloud2PubSubType;
  Type plain;
  afford::dds::CheckedType<Type> checked;
  sensor_msgs::msg::PointCloud2 message;
  message.header().frame_id("camera_optical");
  message.height(1);
  message.width(2);
  auto serialize = [&](bool dense) {
    message.is_dense(dense);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(plain.getSerializedSizeProvider(&message)());
    EXPECT_TRUE(plain.serialize(&message, &payload));
    return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
  };
  const auto sparse = serialize(false), dense = serialize(true);
  ASSERT_EQ(sparse.size(), dense.size());
  std::size_t flag = sparse.size();
  for (std::size_t i = 0; i < sparse.size(); ++i) {
    if (sparse[i] != dense[i]) flag = i;
  }
  ASSERT_LT(flag, sparse.size()) << "is_dense not found in the CDR bytes";
  auto bad = dense;
  bad[flag] = 2;  // a bool byte Fast CDR refuses
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bad.size()));
  std::copy(bad.begin(), bad.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bad.size());
  sensor_msgs::msg::PointCloud2 out;
  EXPECT_ANY_THROW(plain.deserialize(&payload, &out));  // the generated code lets it out
  EXPECT_FALSE(checked.deserialize(&payload, &out));    // ours: dropped, not thrown
  std::copy(dense.begin(), dense.end(), payload.data);
  EXPECT_TRUE(checked.deserialize(&payload, &out));  // a valid one still reads
  EXPECT_TRUE(out.is_dense());
  EXPECT_EQ(out.header().frame_id(), "camera_optical");
}

// Malformed samples over DDS: a peer writes PointCloud2 samples that do not deserialize (a bool
// byte of 2, a payload cut in half, a sequence length beyond the payload) between valid ones,
// on a reliable topic so that every sample arrives, the three bad ones in a row. None reaches the
// callback; each is counted in ComponentStatus (undecodable_samples, in total and per topic) and
// named in last_error; the valid samples before, between and after them are all served, in order.
TEST(Node, UndecodableSamplesOverDdsAreDroppedCountedAndTheValidOnesServed) {
  constexpr int kDomain = 118;
  constexpr const char* kTopic = "/afford/test/raw_points";
  afford::dds::NodeOptions options;
  options.participant = afford::test::loopback_participant(kDomain);
  options.status_period = 0;
  afford::dds::Node node("listener", options);
  std::mutex mutex;
  std::vector<std::string> served;
  afford::dds::Reader<sensor_msgs::msg::PointCloud2PubSubType> reader(
      node.participant(), kTopic, "command",
      [&](sensor_msgs::msg::PointCloud2& m, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        served.push_back(m.header().frame_id());
      },
      node.error_handler());

  afford::dds::Participant peer(afford::test::loopback_participant(kDomain));
  const std::string type_name = sensor_msgs::msg::PointCloud2PubSubType().getName();
  auto& topic = peer.topic(afford::dds::ros_to_dds_topic(kTopic),
                           eprosima::fastdds::dds::TypeSupport(new RawBytesType(type_name)));
  auto* writer = peer.publisher().create_datawriter(&topic, afford::dds::writer_qos(peer, "command"));
  ASSERT_NE(writer, nullptr);
  ASSERT_TRUE(afford::test::eventually(
      [&] {
        eprosima::fastdds::dds::PublicationMatchedStatus status;
        writer->get_publication_matched_status(status);
        return reader.matched_writers() > 0 && status.current_count > 0;  // "command" is volatile
      },
      std::chrono::seconds(20)));

  sensor_msgs::msg::PointCloud2 message;
  message.height(1), message.width(2), message.is_dense(true);
  auto valid = [&](const char* frame) {
    message.header().frame_id(frame);
    return cdr_of(message);
  };
  // is_dense: the one byte where the dense and the sparse sample differ, set to 2.
  Bytes bad_bool = valid("bad_bool");
  message.is_dense(false);
  const Bytes sparse = valid("bad_bool");
  message.is_dense(true);
  ASSERT_EQ(sparse.size(), bad_bool.size());
  const auto flag = std::mismatch(sparse.begin(), sparse.end(), bad_bool.begin()).first - sparse.begin();
  ASSERT_LT(std::size_t(flag), sparse.size());
  bad_bool[flag] = 2;
  Bytes cut = valid("cut_in_half");
  cut.resize(cut.size() / 2);
  // data: its uint32 length (8) before its 8 bytes of 7, made to claim 1 GiB.
  message.data(Bytes(8, 7));
  Bytes long_sequence = valid("long_sequence");
  message.data({});
  const Bytes pattern = {8, 0, 0, 0, 7, 7, 7, 7, 7, 7, 7, 7};
  const auto at = std::search(long_sequence.begin(), long_sequence.end(), pattern.begin(), pattern.end());
  ASSERT_NE(at, long_sequence.end());
  const std::uint32_t claim = 1u << 30;
  std::memcpy(&*at, &claim, 4);
  for (Bytes sample : {valid("a"), bad_bool, valid("b"), cut, long_sequence, valid("c"), valid("d")}) {
    ASSERT_TRUE(writer->write(&sample));
  }
  ASSERT_TRUE(afford::test::eventually(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return served.size() >= 4;
      },
      std::chrono::seconds(20)))
      << served.size() << " served, " << reader.counters().undecodable << " undecodable, "
      << reader.counters().samples << " samples";
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(served, (std::vector<std::string>{"a", "b", "c", "d"}));
  }
  EXPECT_EQ(reader.counters().undecodable, 3u);
  const auto counters = node.status_counters();
  EXPECT_EQ(counters.at("undecodable_samples"), 3u);
  EXPECT_EQ(counters.at(std::string("undecodable_samples ") + kTopic), 3u);
  EXPECT_EQ(node.counter("callback_errors"), 0u);
  // Reported once per take: the two bad samples in a row may be dropped by one take.
  EXPECT_GE(node.counter("errors"), 2u);
  EXPECT_LE(node.counter("errors"), 3u);
  peer.publisher().delete_datawriter(writer);
}
