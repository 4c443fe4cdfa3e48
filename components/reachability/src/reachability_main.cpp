// afford_reachability: whole-body stability maps (build, inspect, cut, query) and the node that
// scores fused hypotheses with them (whole-body paper III-B to III-D).
#include <atomic>
#include <iostream>
#include <optional>
#include <thread>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/reachability/map_render.hpp"
#include "afford/reachability/map_tools.hpp"
#include "afford/reachability/reachability_node.hpp"

namespace ra = afford::reachability;

namespace {

// Runs build-map, ending the build after the current round on Ctrl-C (the map is saved and can be
// resumed). The watcher is joined however the build ends, an exception included.
int build_map(const ra::MapFileJob& job) {
  std::atomic<bool> stop{false}, done{false};
  struct Watcher {
    std::atomic<bool>& done;
    std::thread thread;
    ~Watcher() {
      done = true;
      thread.join();
    }
  } watcher{done, std::thread([&] {
              while (!done && !stop) {
                if (afford::dds::wait_for_shutdown(std::chrono::milliseconds(200))) stop = true;
              }
            })};
  const ra::MapFileResult result = ra::build_map_file(job, &stop);
  std::cout << ra::map_info(result.map, job.out_path);
  return result.interrupted ? 130 : 0;
}

// The map tools' subcommands (build-map, info, slice, query): their options and their run.
struct MapCommands {
  void add(afford::cli::App& app) {
    add_build(app);
    add_inspection(app);
    // The shared options (--domain, --log-level, ...) may also follow a subcommand.
    for (auto* sub : {build, info, slice, query}) sub->fallthrough();
  }

  void add_build(afford::cli::App& app) {
    build = app.add_subcommand("build-map",
                               "sample whole-body configurations into a stability map file; an "
                               "existing --out file is resumed or refined up to --samples");
    build->add_option("--robot", job.robot_path, "robot URDF (default: robots/afford_humanoid.urdf)");
    build
        ->add_option("--end-effector", job.params.end_effector,
                     "end effector name; left_hand, right_hand, left_foot and right_foot have defaults for "
                     "the humanoid")
        ->required();
    build->add_option("--tip-link", tip_link, "URDF link of the end effector's tool frame");
    build->add_option("--support", support, "both_feet | left_foot | right_foot");
    build->add_option("--samples", job.params.samples, "configurations to draw in total (default 1000000)");
    build->add_option("--seed", job.params.seed, "random seed (default 1)");
    build->add_option("--threads", job.params.threads, "worker threads (default: all cores)");
    build->add_option("--position-resolution", job.params.position_resolution,
                      "voxel size [m] (default 0.06)");
    build->add_option("--orientation-resolution", job.params.orientation_resolution,
                      "orientation bin [rad] (0.75)");
    build->add_option("--params", map_config, "YAML file of map parameters (pelvis sampling, stance, ...)");
    build->add_option("--out", job.out_path, "map file to write")->required();
    build->add_flag(
        "--replace-stale", job.replace_stale,
        "rebuild an existing --out map of another robot, end effector, tool link or support instead of "
        "refusing it");
    build->add_flag("--print-config", print_map_config, "print the map parameters as YAML and exit");
  }

  void add_inspection(afford::cli::App& app) {
    info = app.add_subcommand("info", "print a map's header and coverage");
    info->add_option("map", info_path, "map file")->required();

    slice =
        app.add_subcommand("slice", "write eq. 11 on a plane through a map as a PNG (the paper's Fig. 8)");
    slice->add_option("map", slice_path, "map file")->required();
    slice->add_option("--axis", axis, "normal of the cut: x, y or z (default y)");
    slice->add_option("--at", at, "coordinate of the cut in the base frame [m] (default 0)");
    slice->add_option("--pixels", pixels, "pixels per voxel (default 12)");
    slice->add_option("--png", png_path, "PNG file to write")->required();

    query = app.add_subcommand("query", "S_e(x, R) of a pose in the base frame");
    query->add_option("map", query_path, "map file")->required();
    query->add_option("pose", pose, "x y z roll pitch yaw (m, rad)")->expected(6)->required();
  }

  // The exit status of the subcommand given, or nullopt when none was (the node runs).
  std::optional<int> run() {
    if (*build) {
      if (job.robot_path.empty()) job.robot_path = afford::robot::default_robot_path();
      if (!map_config.empty()) afford::config::load_yaml_file(map_config, job.params);
      ra::apply_end_effector_defaults(job.params, tip_link, support);
      if (print_map_config) {
        std::cout << afford::config::to_yaml(job.params);
        return 0;
      }
      return build_map(job);
    }
    if (*info) {
      std::cout << ra::map_info(ra::StabilityMap::load(info_path), info_path);
      return 0;
    }
    if (*slice) {
      const auto map = ra::StabilityMap::load(slice_path);
      afford::require_input(axis.size() == 1, "--axis must be x, y or z, got '" + axis + "'");
      ra::write_slice_png(map, {axis[0], at, pixels}, nullptr, png_path);
      std::cout << png_path << "\n";
      return 0;
    }
    if (*query) {
      std::cout << ra::query_map(ra::StabilityMap::load(query_path), {pose[0], pose[1], pose[2]},
                                 {pose[3], pose[4], pose[5]});
      return 0;
    }
    return std::nullopt;
  }

  afford::cli::App *build = nullptr, *info = nullptr, *slice = nullptr, *query = nullptr;
  ra::MapFileJob job;
  std::string tip_link, support, map_config;
  bool print_map_config = false;
  std::string info_path, slice_path, png_path, axis = "y", query_path;
  double at = 0.0;
  int pixels = 12;
  std::vector<double> pose;
};

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_reachability: whole-body stability maps (whole-body paper III-B, eqs. 8-11) and the node that "
      "keeps "
      "the reachable hypotheses (eqs. 12-14). Without a subcommand it runs the node: it scores "
      "/afford/hypotheses "
      "for the robot's base pose (/afford/robot/base_pose or --base-pose) and publishes /afford/reachable.\n"
      "Examples:\n"
      "  afford_reachability build-map --end-effector left_hand --samples 2000000 --out "
      "build/maps/left_hand.map\n"
      "  afford_reachability info build/maps/left_hand.map\n"
      "  afford_reachability slice build/maps/left_hand.map --axis y --at 0.2 --png left_hand_y.png\n"
      "  afford_reachability query build/maps/left_hand.map 0.4 0.2 1.0 0 0 0\n"
      "  afford_reachability --left-hand-map build/maps/left_hand.map --right-hand-map "
      "build/maps/right_hand.map"};
  app.require_subcommand(0, 1);
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  std::string config_file;
  afford::dds::add_config_option(app, config_file);

  // The node's options.
  ra::ReachabilityNodeParams node_params;
  bool print_config = false;
  std::uint64_t count = 0;
  std::vector<double> base_pose;
  app.add_option("--robot", node_params.robot, "robot URDF (default: robots/afford_humanoid.urdf)");
  app.add_option("--left-hand-map", node_params.left_hand.map, "stability map of the left hand");
  app.add_option("--right-hand-map", node_params.right_hand.map, "stability map of the right hand");
  app.add_option("--left-foot-map", node_params.left_foot.map, "stability map of the left foot");
  app.add_option("--right-foot-map", node_params.right_foot.map, "stability map of the right foot");
  app.add_option("--base-pose", base_pose,
                 "X_WB x y z qx qy qz qw until /afford/robot/base_pose is published")
      ->expected(7);
  app.add_option("--sigma", node_params.reachability.stability_threshold, "stability threshold of eq. 13");
  app.add_flag("--publish-unreachable", node_params.publish_unreachable,
               "publish hypotheses outside H_R too");
  app.add_option("--count", count, "stop after this many publications (0: no limit)");
  app.add_flag("--print-config", print_config, "print the node's effective parameters as YAML and exit");

  MapCommands maps;
  maps.add(app);

  return afford::dds::run_main(
      app, common, "reachability", argc, argv,
      [&]() -> int {
        if (const auto status = maps.run()) return *status;
        if (!base_pose.empty()) node_params.base_pose = base_pose;
        if (print_config) {
          std::cout << afford::config::to_yaml(node_params);
          return 0;
        }
        ra::ReachabilityNode node(node_params, common.node);
        node.run(count);
        return 0;
      },
      [&](const std::string& path) { afford::config::load_yaml_file(path, node_params); });
}
