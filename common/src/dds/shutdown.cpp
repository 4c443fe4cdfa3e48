#include "afford/dds/shutdown.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <thread>

namespace afford::dds {
namespace {
// Lock-free, so it may be written from a signal handler.
std::atomic<bool> g_shutdown{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the shutdown flag must be lock-free");

extern "C" void on_signal(int) { g_shutdown.store(true); }
}  // namespace

void install_shutdown_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool shutdown_requested() { return g_shutdown.load(); }

void request_shutdown() { g_shutdown.store(true); }

bool wait_for_shutdown(std::chrono::steady_clock::duration timeout) {
  // Polling at 20 Hz: a signal handler cannot notify a condition variable safely.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!g_shutdown.load()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    std::this_thread::sleep_for(
        std::min<std::chrono::steady_clock::duration>(deadline - now, std::chrono::milliseconds(50)));
  }
  return true;
}

}  // namespace afford::dds
