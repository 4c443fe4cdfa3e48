// A defence against spoofed participant removal for secured participants.
//
// SPDP, the announcement by which DDS participants find each other, is sent in the clear and
// unsigned even under DDS Security (the specification leaves it unprotected: it precedes the
// handshake). Fast DDS 2.9.1 removes a remote participant on any SPDP DATA whose status info says
// disposed or unregistered, whoever sent it; under DDS Security the removed peer is then
// rediscovered from its next announcement but never authenticated again, because the peer still
// holds the handshake as done and refuses a new one. Eight such datagrams, one per component,
// silenced a secured pipeline for good (the pattern of CVE-2023-50257, fixed upstream in 2.13,
// not in Debian 12's 2.9.1).
//
// RemovalGuard wraps a participant's UDP transport and drops every incoming RTPS message that
// carries such a removal. A participant that really leaves is then noticed when its lease
// expires (the participant profile's lease duration), as one that crashed is.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <fastdds/rtps/transport/TransportDescriptorInterface.h>

namespace afford::dds {

// Whether the RTPS message `data` of `size` bytes carries an SPDP participant removal: a DATA
// submessage from the SPDP builtin writer (ENTITYID_SPDP_BUILTIN_RTPSParticipant_WRITER) whose
// inline QoS holds PID_STATUS_INFO with the disposed or unregistered flag. Never reads past
// `size`; anything that is not a well-formed RTPS message is no removal (Fast DDS drops it).
bool carries_participant_removal(const std::uint8_t* data, std::size_t size);

// `transport` (a UDPv4 or UDPv6 descriptor) wrapped so that incoming messages carrying a
// participant removal are dropped and counted in `dropped` (which must outlive the participant).
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> guard_participant_removals(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> transport,
    std::shared_ptr<std::atomic<std::uint64_t>> dropped);

}  // namespace afford::dds
