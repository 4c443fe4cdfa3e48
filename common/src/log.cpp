#include "afford/common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <cstdlib>
#include <mutex>

#include "afford/common/error.hpp"

namespace afford::log {
namespace {

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

spdlog::level::level_enum parse_level(const std::string& name) {
  const auto level = spdlog::level::from_str(name);
  // from_str maps unknown names to "off"; only "off" itself should mean off.
  if (level == spdlog::level::off && name != "off") {
    throw InvalidInput("unknown log level '" + name +
                       "' (expected trace, debug, info, warn, error, critical or off)");
  }
  return level;
}

spdlog::level::level_enum level_from_environment() {
  return [] {
    const char* env = std::getenv("AFFORD_LOG_LEVEL");
    if (env == nullptr || env[0] == '\0') return spdlog::level::info;
    try {
      return parse_level(env);
    } catch (const InvalidInput&) {
      return spdlog::level::info;
    }
  }();
}

// The level for loggers created from now on; guarded by registry_mutex().
spdlog::level::level_enum& current_level() {
  static spdlog::level::level_enum level = level_from_environment();
  return level;
}

}  // namespace

std::shared_ptr<spdlog::logger> get(const std::string& component) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  if (auto existing = spdlog::get(component)) return existing;
  auto logger = spdlog::stderr_color_mt(component);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->set_level(current_level());
  return logger;
}

void set_level(const std::string& level) {
  const auto parsed = parse_level(level);
  std::lock_guard<std::mutex> lock(registry_mutex());
  current_level() = parsed;
  spdlog::set_level(parsed);  // every logger registered so far
}

}  // namespace afford::log
