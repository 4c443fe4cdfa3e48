// carries_participant_removal: what the removal guard drops. An SPDP DATA saying disposed or
// unregistered, in either endianness, alone or after other submessages; not an announcement, not
// another writer's DATA, and nothing read past a truncated or lying message.
#include <gtest/gtest.h>

#include <random>

#include "afford/dds/removal_guard.hpp"
#include "rtps_spoof.hpp"

using afford::dds::carries_participant_removal;

namespace {
const std::array<std::uint8_t, 12> kPeer = {1, 15, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8};
bool removal(const std::vector<std::uint8_t>& m) { return carries_participant_removal(m.data(), m.size()); }
}  // namespace

TEST(RemovalGuard, RecognisesSpdpDisposalsInEitherEndianness) {
  EXPECT_TRUE(removal(afford::test::spdp_removal(kPeer, 1, true)));
  EXPECT_TRUE(removal(afford::test::spdp_removal(kPeer, 1, false)));
  EXPECT_TRUE(removal(afford::test::spdp_removal(kPeer, 7, true, 0x01))) << "disposed only";
  EXPECT_TRUE(removal(afford::test::spdp_removal(kPeer, 7, true, 0x02))) << "unregistered only";
}

TEST(RemovalGuard, PassesAnnouncementsAndOtherWritersData) {
  EXPECT_FALSE(removal(afford::test::spdp_removal(kPeer, 1, true, 0x00)))
      << "status info without removal flags";
  auto other_writer = afford::test::spdp_removal(kPeer);
  other_writer[20 + 4 + 8 + 3] = 0x03;  // writerId 0x00010003: a user writer's DATA with a status info
  EXPECT_FALSE(removal(other_writer));
  auto no_inline_qos = afford::test::spdp_removal(kPeer);
  no_inline_qos[21] = 0x01;  // Q flag cleared
  EXPECT_FALSE(removal(no_inline_qos));
  auto not_rtps = afford::test::spdp_removal(kPeer);
  not_rtps[0] = 'X';
  EXPECT_FALSE(removal(not_rtps));
}

TEST(RemovalGuard, FindsTheDisposalAfterOtherSubmessages) {
  const auto spoof = afford::test::spdp_removal(kPeer);
  // RTPS header, then INFO_TS (0x09, E, 8 octets), then the DATA.
  std::vector<std::uint8_t> m(spoof.begin(), spoof.begin() + 20);
  for (std::uint8_t b : {0x09, 0x01, 0x08, 0x00, 1, 2, 3, 4, 5, 6, 7, 8}) m.push_back(b);
  m.insert(m.end(), spoof.begin() + 20, spoof.end());
  EXPECT_TRUE(removal(m));
}

TEST(RemovalGuard, NeverReadsPastTheMessage) {
  const auto spoof = afford::test::spdp_removal(kPeer);
  // Every truncation: a submessage longer than what is left is no removal (Fast DDS drops such a
  // message too), and nothing is read past the end (the sanitizers would say so).
  for (std::size_t n = 0; n < spoof.size(); ++n) {
    std::vector<std::uint8_t> cut(spoof.begin(), spoof.begin() + std::ptrdiff_t(n));
    EXPECT_FALSE(carries_participant_removal(cut.data(), cut.size())) << "cut at " << n;
  }
  EXPECT_FALSE(carries_participant_removal(nullptr, 0));
  // A submessage length past the end.
  auto lying = spoof;
  lying[22] = 0xff, lying[23] = 0xff;
  EXPECT_FALSE(removal(lying));
  // Random bytes behind a valid header.
  std::mt19937 rng(5);
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> m(spoof.begin(), spoof.begin() + 20);
    m.resize(20 + rng() % 200);
    for (std::size_t k = 20; k < m.size(); ++k) m[k] = std::uint8_t(rng());
    carries_participant_removal(m.data(), m.size());
  }
}
