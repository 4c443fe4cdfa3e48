// afford_reachability: whole-body stability maps (build, inspect, cut, query) and the node that
// scores fused hypotheses with them (whole-body paper III-B to III-D).
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/reachability/map_builder.hpp"
#include "afford/reachability/map_render.hpp"
#include "afford/reachability/reachability_node.hpp"

namespace ra = afford::reachability;

namespace {

// The humanoid's end effectors: tool link and support by name, so `--end-effector left_hand` is
// enough for it. Other robots give --tip-link and --support.
void apply_end_effector_defaults(ra::MapBuildParams& p, const std::string& tip, const std::string& support) {
  struct Default {
    const char *name, *tip, *support;
  };
  static const Default defaults[] = {{"left_hand", "l_hand_tcp", "both_feet"},
                                     {"right_hand", "r_hand_tcp", "both_feet"},
                                     {"left_foot", "l_sole", "right_foot"},
                                     {"right_foot", "r_sole", "left_foot"}};
  bool known = false;
  for (const auto& d : defaults) {
    if (p.end_effector == d.name) {
      p.tip_link = d.tip;
      p.support = d.support;
      known = true;
    }
  }
  afford::require_input(
      known || !tip.empty(),
      "--end-effector '" + p.end_effector +
          "' has no default tool link (the humanoid's are left_hand, right_hand, left_foot, "
          "right_foot); give --tip-link LINK and --support");
  if (!tip.empty()) p.tip_link = tip;
  if (!support.empty()) p.support = support;
}

std::string duration(double seconds) {
  char text[32];
  if (seconds >= 60) {
    std::snprintf(text, sizeof(text), "%dm%02ds", static_cast<int>(seconds / 60),
                  static_cast<int>(seconds) % 60);
  } else {
    std::snprintf(text, sizeof(text), "%.0fs", seconds);
  }
  return text;
}

void print_info(const ra::StabilityMap& map, const std::string& path) {
  const ra::MapHeader& h = map.header();
  const std::size_t voxels = map.stability_cells().size() / h.orientation_count();
  const double voxel_volume = std::pow(h.position_resolution, 3);
  std::printf("%s\n  robot %s (hash %016llx), end effector %s (link %s), support %s\n", path.c_str(),
              h.robot_name.c_str(), static_cast<unsigned long long>(h.robot_hash), h.end_effector.c_str(),
              h.tip_link.c_str(), h.support.c_str());
  std::printf("  resolution %.3f m, %.3f rad; cells %d x %d x %d positions x %d x %d x %d orientations\n",
              h.position_resolution, h.orientation_resolution, h.position_cells[0], h.position_cells[1],
              h.position_cells[2], h.orientation_cells[0], h.orientation_cells[1], h.orientation_cells[2]);
  std::printf("  bounds [%.2f %.2f %.2f] .. [%.2f %.2f %.2f] m\n", h.min.x(), h.min.y(), h.min.z(),
              h.max().x(), h.max().y(), h.max().z());
  std::printf("  samples %llu, valid %llu (%.1f %%), seed %llu\n", static_cast<unsigned long long>(h.samples),
              static_cast<unsigned long long>(h.valid_samples),
              h.samples ? 100.0 * h.valid_samples / h.samples : 0.0, static_cast<unsigned long long>(h.seed));
  std::printf(
      "  coverage: %zu of %zu voxels reached (%.3f m^3 reachable volume), %zu of %zu cells (%.2f %%)\n",
      map.filled_voxels(), voxels, map.filled_voxels() * voxel_volume, map.filled_cells(),
      map.stability_cells().size(), 100.0 * map.filled_cells() / map.stability_cells().size());
}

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

  // build-map
  auto* build = app.add_subcommand("build-map",
                                   "sample whole-body configurations into a stability map file; an "
                                   "existing --out file is resumed or refined up to --samples");
  ra::MapBuildParams map_params;
  std::string robot_path, out_path, tip_link, support, map_config;
  build->add_option("--robot", robot_path, "robot URDF (default: robots/afford_humanoid.urdf)");
  build
      ->add_option(
          "--end-effector", map_params.end_effector,
          "end effector name; left_hand, right_hand, left_foot and right_foot have defaults for the humanoid")
      ->required();
  build->add_option("--tip-link", tip_link, "URDF link of the end effector's tool frame");
  build->add_option("--support", support, "both_feet | left_foot | right_foot");
  build->add_option("--samples", map_params.samples, "configurations to draw in total (default 1000000)");
  build->add_option("--seed", map_params.seed, "random seed (default 1)");
  build->add_option("--threads", map_params.threads, "worker threads (default: all cores)");
  build->add_option("--position-resolution", map_params.position_resolution, "voxel size [m] (default 0.06)");
  build->add_option("--orientation-resolution", map_params.orientation_resolution,
                    "orientation bin [rad] (0.75)");
  build->add_option("--params", map_config, "YAML file of map parameters (pelvis sampling, stance, ...)");
  build->add_option("--out", out_path, "map file to write")->required();
  bool print_map_config = false, replace_stale = false;
  build->add_flag(
      "--replace-stale", replace_stale,
      "rebuild an existing --out map of another robot, end effector, tool link or support instead of "
      "refusing it");
  build->add_flag("--print-config", print_map_config, "print the map parameters as YAML and exit");

  auto* info = app.add_subcommand("info", "print a map's header and coverage");
  std::string info_path;
  info->add_option("map", info_path, "map file")->required();

  auto* slice =
      app.add_subcommand("slice", "write eq. 11 on a plane through a map as a PNG (the paper's Fig. 8)");
  std::string slice_path, png_path, axis = "y";
  double at = 0.0;
  int pixels = 12;
  slice->add_option("map", slice_path, "map file")->required();
  slice->add_option("--axis", axis, "normal of the cut: x, y or z (default y)");
  slice->add_option("--at", at, "coordinate of the cut in the base frame [m] (default 0)");
  slice->add_option("--pixels", pixels, "pixels per voxel (default 12)");
  slice->add_option("--png", png_path, "PNG file to write")->required();

  auto* query = app.add_subcommand("query", "S_e(x, R) of a pose in the base frame");
  std::string query_path;
  std::vector<double> pose;
  query->add_option("map", query_path, "map file")->required();
  query->add_option("pose", pose, "x y z roll pitch yaw (m, rad)")->expected(6)->required();

  // The shared options (--domain, --log-level, ...) may also follow a subcommand.
  for (auto* sub : {build, info, slice, query}) sub->fallthrough();

  return afford::dds::run_main(
      app, common, "reachability", argc, argv,
      [&]() -> int {
        if (*build) {
          if (robot_path.empty()) robot_path = afford::robot::default_robot_path();
          if (!map_config.empty()) afford::config::load_yaml_file(map_config, map_params);
          apply_end_effector_defaults(map_params, tip_link, support);
          if (print_map_config) {
            std::cout << afford::config::to_yaml(map_params);
            return 0;
          }
          auto log = afford::log::get("reachability");
          const auto model = afford::robot::RobotModel::from_urdf_file(robot_path);
          ra::MapBuilder builder(model, map_params);
          const int threads =
              map_params.threads > 0 ? map_params.threads : int(std::thread::hardware_concurrency());
          // Ctrl-C stops the build after the current round (the map is saved and can be resumed). The
          // watcher is joined however the build ends, an exception included.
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
          double last = -10.0;
          const auto progress = [&](const ra::BuildProgress& p) {
            if (p.seconds - last < 2.0 && p.samples < p.target) return;
            last = p.seconds;
            const double rate = p.seconds > 0 ? (p.samples) / p.seconds : 0.0;
            const double pct = 100.0 * p.samples / std::max<std::uint64_t>(1, p.target);
            const auto share = [&](std::uint64_t n) {
              return 100.0 * n / std::max<std::uint64_t>(1, p.samples);
            };
            log->info(
                "{}: {:.0f}% {}/{} samples, {} valid ({:.0f}%; rejected: ik {:.0f}%, collision {:.0f}%, "
                "ground "
                "{:.0f}%, unstable {:.0f}%), {:.0f} samples/s, ETA {}",
                map_params.end_effector, pct, p.samples, p.target, p.valid, share(p.valid),
                share(p.ik_failed), share(p.self_collision), share(p.ground), share(p.unstable), rate,
                duration(rate > 0 ? (p.target - std::min(p.target, p.samples)) / rate : 0.0));
          };
          ra::StabilityMap map;
          const auto start = std::chrono::steady_clock::now();
          bool resume = std::filesystem::exists(out_path);
          if (resume && replace_stale) {
            try {
              const auto existing = ra::StabilityMap::load(out_path);
              ra::require_compatible(existing.header(), model->description_hash(), model->name(),
                                     map_params.end_effector, out_path);
              afford::require_input(existing.header().tip_link == map_params.tip_link &&
                                        existing.header().support == map_params.support,
                                    "map file '" + out_path + "' maps link '" + existing.header().tip_link +
                                        "' on " + existing.header().support + ", not '" +
                                        map_params.tip_link + "' on " + map_params.support);
            } catch (const afford::InvalidInput& e) {
              log->warn("{}; building it again", e.what());
              resume = false;
            }
          }
          if (resume) {
            map = ra::StabilityMap::load(out_path);
            ra::require_compatible(map.header(), model->description_hash(), model->name(),
                                   map_params.end_effector, out_path);
            log->info("{}: resuming {} at {} samples, up to {}", map_params.end_effector, out_path,
                      map.header().samples, map_params.samples);
            builder.extend(map, map_params.samples, progress, &stop);
          } else {
            log->info("{}: building {} (link {}, support {}) from {} with {} samples on {} threads, seed {}",
                      map_params.end_effector, out_path, map_params.tip_link, map_params.support, robot_path,
                      map_params.samples, threads, map_params.seed);
            map = builder.build(progress, &stop);
          }
          const bool interrupted = stop.load();
          if (const auto dir = std::filesystem::path(out_path).parent_path(); !dir.empty())
            std::filesystem::create_directories(dir);
          map.save(out_path);
          const double seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          log->info("{}: wrote {} ({} samples, {} valid) in {}{}", map_params.end_effector, out_path,
                    map.header().samples, map.header().valid_samples, duration(seconds),
                    interrupted ? "; interrupted: run the same command again to resume" : "");
          print_info(map, out_path);
          return interrupted ? 130 : 0;
        }
        if (*info) {
          print_info(ra::StabilityMap::load(info_path), info_path);
          return 0;
        }
        if (*slice) {
          const auto map = ra::StabilityMap::load(slice_path);
          afford::require_input(axis.size() == 1, "--axis must be x, y or z, got '" + axis + "'");
          ra::write_slice_png(map, {axis[0], at, pixels}, nullptr, png_path);
          std::printf("%s\n", png_path.c_str());
          return 0;
        }
        if (*query) {
          const auto map = ra::StabilityMap::load(query_path);
          const Eigen::Vector3d p(pose[0], pose[1], pose[2]);
          const Eigen::Matrix3d R = ra::rotation_from_rpy(pose[3], pose[4], pose[5]);
          std::printf("stability %.4f  manipulability %.5f  projected (eq. 11) %.4f  best in voxel %.4f\n",
                      map.stability(p, R), map.manipulability(p, R), map.projected(p), map.voxel_best(p));
          return 0;
        }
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
