// Command-line options every afford executable shares: DDS transport profile, domain, QoS
// file, log level, and running a main with errors reported once at the edge.
#pragma once

#include <functional>
#include <string>

#include "afford/common/command_line.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/realtime.hpp"

namespace afford::dds {

struct CommonOptions {
  NodeOptions node;
  std::string log_level = "info";
  RealtimeOptions realtime;
};

// Adds --transport, --domain, --qos-file, --status-period, --log-level and the real-time options
// --realtime (QoS), --rt-priority, --cpu-affinity and --mlockall (process settings).
void add_common_options(afford::cli::App& app, CommonOptions& options);

// Adds -c/--config FILE. run_main() loads it through `load_config` *before* parsing the other
// options, so values given on the command line override the file's.
void add_config_option(afford::cli::App& app, std::string& config_file);

// Loads the YAML file named by -c/--config (if any) with `load_config`, parses argv, applies the
// log level, applies the real-time process settings, installs the shutdown handlers and runs `body`. InvalidInput and other exceptions
// are logged under `component` and turned into exit code 2 (bad input or configuration) or 1.
int run_main(afford::cli::App& app, CommonOptions& options, const std::string& component, int argc, char** argv,
             const std::function<int()>& body,
             const std::function<void(const std::string&)>& load_config = {});

}  // namespace afford::dds
