#include "afford/dds/removal_guard.hpp"

#include <cstring>

#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>

#include "afford/common/log.hpp"

namespace afford::dds {
namespace {

// RTPS 2.3 (OMG formal/19-04-03), 8.3.3 and 9.4: the message header, submessage ids and flags,
// the SPDP writer's entity id (9.3.1.2) and the parameter ids of 9.6.3.
constexpr std::size_t kHeaderSize = 20;  // "RTPS", version, vendor id, GUID prefix
constexpr std::uint8_t kPad = 0x01, kInfoTs = 0x09, kData = 0x15, kDataFrag = 0x16;
constexpr std::uint8_t kEndiannessFlag = 0x01, kInlineQosFlag = 0x02;
constexpr std::uint8_t kSpdpWriter[4] = {0x00, 0x01, 0x00, 0xc2};
constexpr std::uint16_t kPidSentinel = 0x0001, kPidStatusInfo = 0x0071;
constexpr std::uint16_t kPidFlagBits = 0xc000;  // vendor-specific and must-understand bits
constexpr std::uint8_t kDisposed = 0x01, kUnregistered = 0x02;

std::uint16_t read16(const std::uint8_t* p, bool little_endian) {
  return little_endian ? std::uint16_t(p[0] | (p[1] << 8)) : std::uint16_t((p[0] << 8) | p[1]);
}

// Whether the inline QoS in [begin, end) holds a status info with a removal flag.
bool removal_in_inline_qos(const std::uint8_t* data, std::size_t begin, std::size_t end, bool little_endian) {
  std::size_t q = begin;
  while (q + 4 <= end) {
    const std::uint16_t pid = std::uint16_t(read16(data + q, little_endian) & ~kPidFlagBits);
    const std::uint16_t length = read16(data + q + 2, little_endian);
    if (pid == kPidSentinel) return false;
    if (q + 4 + length > end) return false;
    // Status info is four octets, the flags in the last one (9.6.3.9: an octet array).
    if (pid == kPidStatusInfo && length >= 4 && (data[q + 4 + 3] & (kDisposed | kUnregistered)) != 0)
      return true;
    q += 4 + length;
  }
  return false;
}

struct RemovalGuardDescriptor : public eprosima::fastdds::rtps::ChainingTransportDescriptor {
  RemovalGuardDescriptor(std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low,
                         std::shared_ptr<std::atomic<std::uint64_t>> dropped)
      : ChainingTransportDescriptor(std::move(low)), dropped(std::move(dropped)) {}
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override;
  std::shared_ptr<std::atomic<std::uint64_t>> dropped;
};

class RemovalGuardTransport : public eprosima::fastdds::rtps::ChainingTransport {
 public:
  explicit RemovalGuardTransport(const RemovalGuardDescriptor& descriptor)
      : ChainingTransport(descriptor), descriptor_(descriptor), dropped_(descriptor.dropped) {}

  eprosima::fastdds::rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low_sender_resource,
            const eprosima::fastrtps::rtps::octet* buffer, uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin,
            eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    return low_sender_resource->send(buffer, size, begin, end, timeout);
  }

  void receive(eprosima::fastdds::rtps::TransportReceiverInterface* next,
               const eprosima::fastrtps::rtps::octet* buffer, uint32_t size,
               const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    if (carries_participant_removal(buffer, size)) {
      // Logged for the first and then every 100th, so that a flood costs no log.
      if (dropped_->fetch_add(1) % 100 == 0) {
        log::get("dds")->warn(
            "dropped an unauthenticated participant removal (SPDP dispose) from {}.{}.{}.{}:{} ({} so far): "
            "under "
            "DDS Security a participant that leaves is noticed when its lease expires",
            int(remote.address[12]), int(remote.address[13]), int(remote.address[14]),
            int(remote.address[15]), remote.port, dropped_->load());
      }
      return;
    }
    next->OnDataReceived(buffer, size, local, remote);
  }

 private:
  RemovalGuardDescriptor descriptor_;
  std::shared_ptr<std::atomic<std::uint64_t>> dropped_;
};

eprosima::fastdds::rtps::TransportInterface* RemovalGuardDescriptor::create_transport() const {
  return new RemovalGuardTransport(*this);
}

}  // namespace

bool carries_participant_removal(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kHeaderSize || std::memcmp(data, "RTPS", 4) != 0) return false;
  std::size_t pos = kHeaderSize;
  while (pos + 4 <= size) {
    const std::uint8_t id = data[pos], flags = data[pos + 1];
    const bool little_endian = (flags & kEndiannessFlag) != 0;
    const std::uint16_t octets_to_next = read16(data + pos + 2, little_endian);
    const std::size_t body = pos + 4;
    // 0 means the submessage runs to the end of the message (but for PAD and INFO_TS, 9.4.5.1.3).
    const std::size_t end =
        (octets_to_next == 0 && id != kPad && id != kInfoTs) ? size : body + octets_to_next;
    if (end > size) return false;
    // DATA and DATA_FRAG: extraFlags (2), octetsToInlineQos (2), readerId (4), writerId (4), ...
    if ((id == kData || id == kDataFrag) && (flags & kInlineQosFlag) != 0 && body + 12 <= end &&
        std::memcmp(data + body + 8, kSpdpWriter, 4) == 0) {
      const std::size_t inline_qos = body + 4 + read16(data + body + 2, little_endian);
      if (removal_in_inline_qos(data, inline_qos, end, little_endian)) return true;
    }
    if (end == size) break;
    pos = end;
  }
  return false;
}

std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> guard_participant_removals(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> transport,
    std::shared_ptr<std::atomic<std::uint64_t>> dropped) {
  return std::make_shared<RemovalGuardDescriptor>(std::move(transport), std::move(dropped));
}

}  // namespace afford::dds
