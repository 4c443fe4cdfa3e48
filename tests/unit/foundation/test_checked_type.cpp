// The type support every afford Writer and Reader registers (afford/dds/participant.hpp).
#include <gtest/gtest.h>

#include <vector>

#include "afford/dds/participant.hpp"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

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
  EXPECT_TRUE(checked.deserialize(&payload, &out));     // a valid one still reads
  EXPECT_TRUE(out.is_dense());
  EXPECT_EQ(out.header().frame_id(), "camera_optical");
}
