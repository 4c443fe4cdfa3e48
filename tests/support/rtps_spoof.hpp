// A spoofed SPDP participant removal, as an attacker on the domain sends it: one unsigned RTPS
// message that claims to come from the victim's peer (its GUID prefix, read from its clear-text
// SPDP announcements, in the header: Fast DDS takes a removal only from a writer it matched, the
// peer's own SPDP writer) holding a DATA submessage of the SPDP builtin writer whose inline QoS
// names that peer (PID_KEY_HASH) and says disposed | unregistered (PID_STATUS_INFO). RTPS 2.3, 8.3.3, 9.4.5.3
// and 9.6.3; built by hand for the tests of the removal guard (removal_guard.hpp) and of what it defends
// against.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace afford::test {

// `peer_guid_prefix`: the 12-octet GUID prefix of the participant the victims are to drop.
// `little_endian`: the submessage's endianness flag. `status_flags`: 0x03 disposed|unregistered.
inline std::vector<std::uint8_t> spdp_removal(const std::array<std::uint8_t, 12>& peer_guid_prefix,
                                              std::uint32_t sequence = 1, bool little_endian = true,
                                              std::uint8_t status_flags = 0x03) {
  std::vector<std::uint8_t> m = {'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0f};
  m.insert(m.end(), peer_guid_prefix.begin(), peer_guid_prefix.end());  // "from the peer"
  auto put16 = [&](std::uint16_t v) {
    if (little_endian) {
      m.push_back(std::uint8_t(v & 0xff)), m.push_back(std::uint8_t(v >> 8));
    } else {
      m.push_back(std::uint8_t(v >> 8)), m.push_back(std::uint8_t(v & 0xff));
    }
  };
  auto put32 = [&](std::uint32_t v) {
    if (little_endian) {
      for (int i = 0; i < 4; ++i) m.push_back(std::uint8_t(v >> (8 * i)));
    } else {
      for (int i = 3; i >= 0; --i) m.push_back(std::uint8_t(v >> (8 * i)));
    }
  };
  m.push_back(0x15);                                                // DATA
  m.push_back(std::uint8_t((little_endian ? 0x01 : 0x00) | 0x02));  // E, Q (inline QoS), no payload
  const std::size_t length_at = m.size();
  put16(0);                                                        // octetsToNextHeader, below
  put16(0);                                                        // extraFlags
  put16(16);                                                       // octetsToInlineQos
  for (std::uint8_t b : {0x00, 0x01, 0x00, 0xc7}) m.push_back(b);  // SPDP builtin reader
  for (std::uint8_t b : {0x00, 0x01, 0x00, 0xc2}) m.push_back(b);  // SPDP builtin writer
  put32(0);                                                        // sequence number, high
  put32(sequence);                                                 // sequence number, low
  put16(0x0070);                                                   // PID_KEY_HASH: the peer's GUID
  put16(16);
  m.insert(m.end(), peer_guid_prefix.begin(), peer_guid_prefix.end());
  for (std::uint8_t b : {0x00, 0x00, 0x01, 0xc1}) m.push_back(b);  // ENTITYID_RTPSParticipant
  put16(0x0071);                                                   // PID_STATUS_INFO
  put16(4);
  for (std::uint8_t b : {std::uint8_t(0), std::uint8_t(0), std::uint8_t(0), status_flags}) m.push_back(b);
  put16(0x0001);  // PID_SENTINEL
  put16(0);
  const std::uint16_t length = std::uint16_t(m.size() - length_at - 2);
  if (little_endian) {
    m[length_at] = std::uint8_t(length & 0xff), m[length_at + 1] = std::uint8_t(length >> 8);
  } else {
    m[length_at] = std::uint8_t(length >> 8), m[length_at + 1] = std::uint8_t(length & 0xff);
  }
  return m;
}

// Sends `message` as one UDP datagram to 127.0.0.1 on the metatraffic unicast port of every
// participant id below `participant_ids` of `domain` (RTPS 9.6.1.1: 7400 + 250 d + 10 + 2 id), as
// an attacker that read the ports from clear-text SPDP would. Returns the datagrams sent.
inline int send_to_domain(const std::vector<std::uint8_t>& message, int domain, int participant_ids = 64) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return 0;
  int sent = 0;
  for (int id = 0; id < participant_ids; ++id) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(std::uint16_t(7400 + 250 * domain + 10 + 2 * id));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::sendto(fd, message.data(), message.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)) ==
        ssize_t(message.size()))
      ++sent;
  }
  ::close(fd);
  return sent;
}

}  // namespace afford::test
