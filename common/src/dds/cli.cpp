#include "afford/dds/cli.hpp"

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/shutdown.hpp"

namespace afford::dds {

void add_common_options(afford::cli::App& app, CommonOptions& options) {
  app.add_option("--transport", options.node.participant.transport,
                 "DDS participant profile: shm_udp, loopback, cross_host, discovery_client, secure")
      ->capture_default_str();
  app.add_option("--keystore", options.node.participant.keystore,
                 "DDS Security keystore for --transport secure (default: ROS_SECURITY_KEYSTORE; "
                 "launch_scripts/security.sh create DIR makes one)");
  app.add_option("--enclave", options.node.participant.enclave,
                 "enclave in the keystore (default: ROS_SECURITY_ENCLAVE, else /afford/<component>)");
  app.add_option("--domain", options.node.participant.domain_id, "DDS domain id (-1: ROS_DOMAIN_ID, else 0)")
      ->capture_default_str();
  app.add_option("--qos-file", options.node.participant.qos_file,
                 "Fast DDS XML profiles (default: AFFORD_QOS_FILE, FASTRTPS_DEFAULT_PROFILES_FILE, "
                 "or the built-in qos/afford_qos.xml)");
  app.add_option("--status-period", options.node.status_period,
                 "ComponentStatus heartbeat period on /afford/status [s] (0: off)")
      ->capture_default_str();
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error, off")
      ->capture_default_str();
  app.add_flag(
      "--realtime", options.node.participant.realtime,
      "real-time QoS: participant profile 'realtime' (shared memory only) and the realtime.* endpoint "
      "profiles (deadlines, liveliness, preallocated history); replaces --transport");
  app.add_option("--rt-priority", options.realtime.priority,
                 "SCHED_FIFO priority 1..99 of the component's threads (0: normal scheduling; a warning if "
                 "not permitted)")
      ->capture_default_str();
  app.add_option("--cpu-affinity", options.realtime.cpus, "CPUs to run on, e.g. 1 or 0,2-3 (default: any)");
  app.add_flag("--mlockall", options.realtime.lock_memory,
               "lock the process's memory (mlockall; a warning if the memlock limit refuses)");
}

void add_config_option(afford::cli::App& app, std::string& config_file) {
  app.add_option("-c,--config", config_file,
                 "YAML parameter file (see --print-config); command-line options override it");
}

int run_main(afford::cli::App& app, CommonOptions& options, const std::string& component, int argc,
             char** argv, const std::function<int()>& body,
             const std::function<void(const std::string&)>& load_config) {
  auto log = afford::log::get(component);
  const std::string config_file = afford::cli::config_argument(argc, argv);
  if (!config_file.empty() && load_config) {
    try {
      load_config(config_file);
    } catch (const std::exception& e) {
      log->error("{}", e.what());
      return 2;
    }
  }
  if (const auto exit_code = app.parse(argc, argv)) return *exit_code;
  try {
    afford::log::set_level(options.log_level);
    apply_realtime(options.realtime, *log);
    install_shutdown_handlers();
    return body();
  } catch (const InvalidInput& e) {
    log->error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    log->error("fatal: {}", e.what());
    return 1;
  }
}

}  // namespace afford::dds
