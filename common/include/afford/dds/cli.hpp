// Command-line options every afford executable shares: DDS transport profile, domain, QoS
// file, log level, and running a main with errors reported once at the edge.
#pragma once

#include <functional>
#include <iostream>
#include <optional>
#include <string>

#include "afford/common/command_line.hpp"
#include "afford/common/config.hpp"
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
// log level, applies the real-time process settings, installs the shutdown handlers and runs `body`.
// InvalidInput and other exceptions are logged under `component` and turned into exit code 2 (bad input or
// configuration) or 1.
int run_main(afford::cli::App& app, CommonOptions& options, const std::string& component, int argc,
             char** argv, const std::function<int()>& body,
             const std::function<void(const std::string&)>& load_config = {});

// The whole of a component's main after its options: run_main with -c loaded into `params`, then
// `before` (the options that override parameters; an exit code to end with instead, e.g. after
// printing something), --print-config, or the Node made from `params` run until shutdown or
// `count` (Node(params, NodeOptions), Node::run(count)).
template <class Node, class Params>
int run_node(afford::cli::App& app, CommonOptions& options, const std::string& component, int argc,
             char** argv, Params& params, const bool& print_config, const std::uint64_t& count,
             const std::function<std::optional<int>()>& before = {}) {
  return run_main(
      app, options, component, argc, argv,
      [&]() -> int {
        if (before) {
          if (const auto exit_code = before()) return *exit_code;
        }
        if (print_config) {
          std::cout << config::to_yaml(params);
          return 0;
        }
        Node node(params, options.node);
        node.run(count);
        return 0;
      },
      [&](const std::string& path) { config::load_yaml_file(path, params); });
}

}  // namespace afford::dds
