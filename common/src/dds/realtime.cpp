#include "afford/dds/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"

namespace afford::dds {
namespace {
std::mutex status_mutex;
RealtimeStatus last_status;

std::uint64_t current_cpu_mask() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return 0;
  std::uint64_t mask = 0;
  for (int cpu = 0; cpu < 64; ++cpu)
    if (CPU_ISSET(cpu, &set)) mask |= std::uint64_t{1} << cpu;
  return mask;
}
}  // namespace

std::uint64_t parse_cpu_list(const std::string& cpus) {
  std::uint64_t mask = 0;
  std::stringstream list(cpus);
  std::string item;
  while (std::getline(list, item, ',')) {
    const auto bad = [&](const std::string& why) {
      return InvalidInput("cpu list '" + cpus + "': '" + item + "' " + why + " (expected e.g. 1 or 0,2-3)");
    };
    if (item.empty()) throw bad("is empty");
    const auto dash = item.find('-');
    int first = 0, last = 0;
    try {
      std::size_t used = 0;
      first = std::stoi(item.substr(0, dash), &used);
      if (used != (dash == std::string::npos ? item.size() : dash)) throw bad("is not a number");
      last = first;
      if (dash != std::string::npos) {
        last = std::stoi(item.substr(dash + 1), &used);
        if (used != item.size() - dash - 1) throw bad("is not a range");
      }
    } catch (const std::logic_error&) {
      throw bad("is not a CPU number or range");
    }
    if (first < 0 || last < first || last > 63) throw bad("is outside 0..63 or reversed");
    for (int cpu = first; cpu <= last; ++cpu) mask |= std::uint64_t{1} << cpu;
  }
  if (mask == 0) throw InvalidInput("cpu list '" + cpus + "' names no CPU");
  return mask;
}

RealtimeStatus apply_realtime(const RealtimeOptions& options, spdlog::logger& log) {
  if (options.priority < 0 || options.priority > 99) {
    throw InvalidInput("rt priority " + std::to_string(options.priority) +
                       " is outside 0..99 (SCHED_FIFO: 1..99)");
  }
  RealtimeStatus status;
  status.requested = options.priority > 0 || !options.cpus.empty() || options.lock_memory;
  if (!options.cpus.empty()) {
    const std::uint64_t wanted = parse_cpu_list(options.cpus);
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu = 0; cpu < 64; ++cpu)
      if (wanted & (std::uint64_t{1} << cpu)) CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) {
      log.warn(
          "cpu affinity {} not applied ({}): the CPUs may not exist or not be allowed to this process "
          "(see `nproc`, cgroup cpusets); running on any CPU",
          options.cpus, std::strerror(errno));
    } else {
      log.info("cpu affinity: CPUs {}", options.cpus);
    }
  }
  if (options.priority > 0) {
    sched_param param{};
    param.sched_priority = options.priority;
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (error != 0) {
      log.warn(
          "SCHED_FIFO priority {} not applied ({}): needs CAP_SYS_NICE or an rtprio limit "
          "(`ulimit -r {}`, or rtprio in /etc/security/limits.conf); running with normal scheduling",
          options.priority, std::strerror(error), options.priority);
    } else {
      status.priority = options.priority;
      log.info("scheduling: SCHED_FIFO priority {}", options.priority);
    }
  }
  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      log.warn(
          "mlockall not applied ({}): needs CAP_IPC_LOCK or a memlock limit above the process size "
          "(`ulimit -l unlimited`); memory may page",
          std::strerror(errno));
    } else {
      status.memory_locked = true;
      log.info("memory: locked (mlockall current and future)");
    }
  }
  status.cpu_mask = current_cpu_mask();
  std::lock_guard<std::mutex> lock(status_mutex);
  last_status = status;
  return status;
}

RealtimeStatus realtime_status() {
  std::lock_guard<std::mutex> lock(status_mutex);
  return last_status;
}

}  // namespace afford::dds
