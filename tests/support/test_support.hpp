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

namespace afford::test {

// The shared real-data folder: $AFFORD_DATA_DIR, else ../shared/data beside the source tree.
inline std::filesystem::path data_dir() {
  const char* env = std::getenv("AFFORD_DATA_DIR");
  if (env != nullptr && env[0] != '\0') return env;
  return std::filesystem::path(AFFORD_SOURCE_DIR) / ".." / "shared" / "data";
}

// Polls `done()` every 10 ms until it holds or `timeout` passes; returns its last value.
template <class F>
bool eventually(F done, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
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
#define AFFORD_REQUIRE_DATA(relative)                                                          \
  const std::filesystem::path data_path = ::afford::test::data_dir() / (relative);            \
  if (!std::filesystem::exists(data_path)) {                                                   \
    GTEST_SKIP() << "real data not found at " << data_path                                     \
                 << " (set AFFORD_DATA_DIR to the shared data folder to run this test)";       \
  }
