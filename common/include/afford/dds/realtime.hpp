// Real-time process settings for a component: SCHED_FIFO priority, CPU affinity and locked memory.
// Applied once, before the participant exists, so Fast DDS's threads inherit the policy and the
// affinity. Each one that the system refuses (no CAP_SYS_NICE, an rtprio or memlock limit) is
// logged as a warning naming the setting and the fix, and the component runs on without it.
#pragma once

#include <cstdint>
#include <string>

namespace spdlog {
class logger;
}

namespace afford::dds {

struct RealtimeOptions {
  int priority = 0;          // SCHED_FIFO priority 1..99; 0 = normal scheduling
  std::string cpus;          // CPU list such as "1" or "0,2-3"; empty = any CPU
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE): no page faults once running
};

struct RealtimeStatus {
  bool requested = false;
  int priority = 0;  // the SCHED_FIFO priority in effect, 0 if none
  bool memory_locked = false;
  std::uint64_t cpu_mask = 0;  // the CPUs the process may run on (bit i = CPU i, first 64)
};

// The CPUs of a list like "0,2-3"; throws InvalidInput naming the list and the bad item.
std::uint64_t parse_cpu_list(const std::string& cpus);

// Applies `options` to the calling thread (and so to every thread it creates afterwards) and
// records what took effect. Throws InvalidInput only for malformed options (priority outside
// 0..99, a bad CPU list); refusals by the system are warnings.
RealtimeStatus apply_realtime(const RealtimeOptions& options, spdlog::logger& log);

// What the last apply_realtime() achieved (requested = false if it never ran).
RealtimeStatus realtime_status();

}  // namespace afford::dds
