// Graceful shutdown on SIGINT and SIGTERM: the handlers only set a flag; loops poll it.
#pragma once

#include <chrono>

namespace afford::dds {

// Installs the SIGINT/SIGTERM handlers (idempotent).
void install_shutdown_handlers();
bool shutdown_requested();
// Asks every loop of this process to stop, as a signal would.
void request_shutdown();
// Sleeps until shutdown is requested or `timeout` passes; true when shutdown was requested.
bool wait_for_shutdown(std::chrono::steady_clock::duration timeout);

}  // namespace afford::dds
