// Logging: one spdlog logger per component, to stderr, level from AFFORD_LOG_LEVEL or --log-level
// (trace, debug, info, warn, error, off). Lines read "[time] [component] [level] message".
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace afford::log {

// The logger named `component`, created on first use with the process-wide level.
std::shared_ptr<spdlog::logger> get(const std::string& component);

// Sets the level of every logger, present and future. Throws InvalidInput for an unknown name.
void set_level(const std::string& level);

}  // namespace afford::log
