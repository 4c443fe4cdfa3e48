// afford_monitor: listens to afford's topics and prints what arrives — topic, DDS type name,
// points (decoded and validated like any consumer would), rate. With --count it is also the
// check that frames arrive: exit 0 once N clouds came, 3 on timeout; --until TOPIC=N waits the
// same way for any topic (what the fault test waits on after each restart).
#include <fstream>
#include <iostream>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/cli.hpp"
#include "afford/monitor/monitor_node.hpp"
#include "afford/monitor/snapshot.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_monitor: subscribes to /afford/camera/points, /afford/camera/imu, /afford/primitives, "
      "/afford/patches, /afford/occupancy, /afford/affordances, /afford/hypotheses, /afford/reachable and "
      "/afford/status and prints what arrives (topic, DDS type, points, primitives, rate). Clouds are "
      "decoded "
      "and validated as a consumer would."};
  afford::dds::CommonOptions common;
  common.node.status_period = 0.0;  // a listener, not a component: no heartbeat of its own
  afford::dds::add_common_options(app, common);
  afford::monitor::MonitorParams params;
  std::string json_file, snapshot_file;
  std::vector<std::string> until_args;
  app.add_option("--duration", params.duration, "stop after this many seconds (0: until Ctrl-C)");
  app.add_option("--count", params.clouds, "stop with exit 0 once this many valid clouds arrived");
  app.add_option("--until", until_args,
                 "stop with exit 0 once TOPIC (points, imu, primitives, patches, occupancy, affordances, "
                 "hypotheses, reachable, status) received N messages; TOPIC=N, repeatable (all must hold)");
  app.add_option("--timeout", params.timeout,
                 "with --count or --until: give up after this many seconds (exit 3)");
  app.add_option("--json", json_file, "write a summary (counts, rates, last cloud) as JSON here");
  app.add_flag("-q,--quiet", params.quiet, "print only the summary");
  app.add_option("--snapshot", snapshot_file,
                 "write the last organized cloud as a PNG here: colours left, depth right (near = bright)");

  return afford::dds::run_main(app, common, "monitor", argc, argv, [&]() -> int {
    for (const auto& arg : until_args) params.until.push_back(afford::monitor::parse_until(arg));
    afford::monitor::MonitorNode monitor(params, common.node.participant);
    const int exit_code = monitor.run();
    afford::cloud::Cloud last;
    if (!snapshot_file.empty() && monitor.last_cloud(last)) {
      afford::monitor::write_snapshot(last, snapshot_file);
      std::cout << "snapshot of the last cloud written to " << snapshot_file << std::endl;
    }
    std::cout << "summary: " << monitor.summary_line() << std::endl;
    if (!json_file.empty()) {
      std::ofstream out(json_file);
      if (!out) throw afford::InvalidInput(json_file + ": cannot open for writing");
      out << monitor.summary().dump(2) << "\n";
    }
    return exit_code;
  });
}
