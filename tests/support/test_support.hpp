// Helpers shared by the tests and benchmarks: where the real data lives, and waiting for
// something asynchronous with a bound.
#pragma once

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "afford/common/error.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AFFORD_TEST_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) && !defined(AFFORD_TEST_UNDER_ASAN)
#define AFFORD_TEST_UNDER_ASAN 1
#endif

namespace afford::test {

// How many times slower code runs in this build, for the wall-clock planning budgets of tests; 1 in
// a normal build. The sanitizer build (launch_scripts/sanitize.sh) has ASan, UBSan and libFuzzer's
// coverage instrumentation together: ReachPlanner.OtherOmplPlannersBySelectedName measured inverse
// kinematics 6-30 times and the OMPL transits 15-60 times slower than in the normal build (KPIECE1
// 0.013-0.049 s there, 0.96-2.9 s here), and RRTstar once found no exact path in 2 s. 16 covers the
// typical slowdown; the budgets it scales are generous already.
#ifdef AFFORD_TEST_UNDER_ASAN
inline constexpr double kSlowdown = 16.0;
#else
inline constexpr double kSlowdown = 1.0;
#endif

// The shared real-data folder: $AFFORD_DATA_DIR, else ../shared/data beside the source tree.
inline std::filesystem::path data_dir() {
  const char* env = std::getenv("AFFORD_DATA_DIR");
  if (env != nullptr && env[0] != '\0') return env;
  return std::filesystem::path(AFFORD_SOURCE_DIR) / ".." / "shared" / "data";
}

// Polls `done()` every 10 ms until it holds or `timeout` passes; returns its last value. The
// default deadline is for an event that takes well under a second on a quiet machine (discovery
// on loopback, a sample's delivery, a node's answer) and may take tens of seconds on a loaded one
// or under the sanitizers: a passing wait returns at the event, so only a failure pays for it.
template <class F>
bool eventually(F done, std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

// The message of the InvalidInput that `f` throws, or "" when it throws none.
inline std::string invalid_input_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const afford::InvalidInput& e) {
    return e.what();
  }
  return "";
}

}  // namespace afford::test

// In a test body: `data_path` is data_dir()/relative; the test is skipped when it is absent.
#define AFFORD_REQUIRE_DATA(relative)                                                    \
  const std::filesystem::path data_path = ::afford::test::data_dir() / (relative);       \
  if (!std::filesystem::exists(data_path)) {                                             \
    GTEST_SKIP() << "real data not found at " << data_path                               \
                 << " (set AFFORD_DATA_DIR to the shared data folder to run this test)"; \
  }

// In a test body: skips the test in the sanitizer build (launch_scripts/sanitize.sh), whose stage
// is for code that reads outside input, when the test is long computation on inputs of its own
// making (a stability map built from the robot model takes minutes under ASan); `why` says so.
// The test runs in the normal build.
#ifdef AFFORD_TEST_UNDER_ASAN
#define AFFORD_SKIP_UNDER_SANITIZERS(why) GTEST_SKIP() << "not in the sanitizer stage: " << (why)
#else
#define AFFORD_SKIP_UNDER_SANITIZERS(why) static_cast<void>(0)
#endif
