// OutsizedInputs: buffers grown by one outsized input are released once the inputs are back to
// their usual size, and kept while inputs stay large or are all about the same size.
#include <gtest/gtest.h>

#include <vector>

#include "afford/common/memory.hpp"

namespace {
constexpr std::size_t MB = std::size_t(1) << 20;
}

TEST(OutsizedInputs, ReleasesAfterAnOutsizedInputAndKeepsSteadyOnes) {
  afford::OutsizedInputs guard(16, 2.0, 8 * MB);
  // A camera's steady 5 MB clouds: nothing to release, ever.
  for (int i = 0; i < 40; ++i) EXPECT_EQ(guard.release_after(5 * MB), 0u) << "frame " << i;
  // One 100 MB cloud: released right after it (the buffers hold 20x the median).
  EXPECT_EQ(guard.release_after(100 * MB), 100 * MB);
  EXPECT_EQ(guard.retained(), 0u);
  EXPECT_EQ(guard.release_after(5 * MB), 0u);
  EXPECT_EQ(guard.retained(), 5 * MB);
}

TEST(OutsizedInputs, AnOutsizedFirstInputIsReleasedByTheFirstUsualOne) {
  afford::OutsizedInputs guard(16, 2.0, 8 * MB);
  EXPECT_EQ(guard.release_after(62 * MB), 0u) << "with nothing to compare it with, a first input is usual";
  EXPECT_EQ(guard.release_after(5 * MB), 62 * MB)
      << "the buffers of the 62 MB input are 12x what a 5 MB one needs";
}

TEST(OutsizedInputs, LargeInputsThatAreTheUsualOnesAreKept) {
  afford::OutsizedInputs guard(16, 2.0, 8 * MB);
  // A high-resolution sensor: 60-80 MB clouds are its usual size; no release thrashes them.
  for (int i = 0; i < 40; ++i) EXPECT_EQ(guard.release_after((60 + (i % 3) * 10) * MB), 0u) << "frame " << i;
  // A resolution switch to a larger sensor mode: released while the window still remembers the
  // small clouds, then kept once the large ones are the usual.
  afford::OutsizedInputs small(4, 2.0, 1 * MB);
  for (int i = 0; i < 4; ++i) small.release_after(2 * MB);
  int released = 0;
  for (int i = 0; i < 10; ++i) released += small.release_after(20 * MB) > 0 ? 1 : 0;
  EXPECT_GE(released, 1);
  EXPECT_LE(released, 2) << "a lasting change of size must stop releasing once the window has seen it";
}

TEST(OutsizedInputs, SmallBuffersAreNotWorthReleasing) {
  afford::OutsizedInputs guard(16, 2.0, 8 * MB);
  for (int i = 0; i < 10; ++i) guard.release_after(100 * 1024);
  EXPECT_EQ(guard.release_after(6 * MB), 0u) << "6 MB is within twice the 8 MB floor";
}

TEST(Release, GivesAContainersStorageBack) {
  std::vector<double> v(1000000, 1.0);
  v.clear();
  EXPECT_GE(v.capacity(), 1000000u);
  afford::release(v);
  EXPECT_EQ(v.capacity(), 0u);
}
