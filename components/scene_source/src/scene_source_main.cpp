// afford_scene_source: publishes RGB-D clouds from files or built-in synthetic scenes.
#include <iostream>

#include "afford/common/config.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/scene_source/options.hpp"
#include "afford/scene_source/scene_source_node.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_scene_source: publishes sensor_msgs/PointCloud2 on /afford/camera/points (and Imu gravity on "
      "/afford/camera/imu) from PCD/PLY files, depth images with intrinsics, directories of frames, or a "
      "built-in synthetic scene rendered through a structured-light noise model.\n"
      "Examples:\n"
      "  afford_scene_source                                  # synthetic table scene at 10 Hz\n"
      "  afford_scene_source --scene valve --ground-truth gt.json --count 30\n"
      "  afford_scene_source -i ../shared/data/mosd/learn --rate 5\n"
      "  afford_scene_source -i depth.png --fx 535.4 --fy 539.2 --cx 320.1 --cy 247.6 --depth-scale 0.0002\n"
      "A file's camera pose (published on /afford/camera/pose with each frame) is --camera-pose, else a "
      "PCD's "
      "VIEWPOINT, else estimated from the support plane in view (world z up, the plane at z = "
      "--support-height)."};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::scene_source::SceneSourceParams params;
  std::string config_file;
  afford::scene_source::FileOptions file_options;
  bool once = false, no_noise = false, print_config = false, list_scenes = false;
  std::vector<double> camera_position, camera_target;
  afford::dds::add_config_option(app, config_file);
  app.add_option("-i,--input", params.inputs, "PCD/PLY/depth image files or directories, in order");
  app.add_option("--scene", params.scene,
                 "synthetic scene when there is no input: table, staircase, ladder, valve, wall, clutter");
  app.add_option("--rate", params.rate_hz, "frames per second");
  app.add_option("--count", params.count, "stop after this many frames (0: no limit)");
  app.add_flag("--once", once, "publish the inputs once (synthetic: a single frame) instead of looping");
  app.add_option("--seed", params.seed, "noise seed of synthetic frames");
  app.add_option("--camera-position", camera_position, "synthetic camera position x y z [m] (world, z up)")
      ->expected(3);
  app.add_option("--camera-target", camera_target, "synthetic camera look-at target x y z [m]")->expected(3);
  app.add_flag("--no-noise", no_noise, "synthetic: exact depths");
  app.add_option("--ground-truth", params.ground_truth_file,
                 "write the synthetic scene's ground truth JSON here");
  app.add_option(
      "--save", params.save_directory,
      "also write every published frame to this directory as binary PCD (VIEWPOINT = camera pose)");
  afford::scene_source::add_file_options(app, params, file_options);
  app.add_option("--frame-id", params.frame_id, "frame_id of the published clouds");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");
  app.add_flag("--list-scenes", list_scenes, "list the synthetic scenes and exit");

  return afford::dds::run_main(
      app, common, "scene_source", argc, argv,
      [&]() -> int {
        if (once) params.loop = false;
        if (no_noise) params.sensor.noise = false;
        if (!camera_position.empty()) params.camera_position = camera_position;
        if (!camera_target.empty()) params.camera_target = camera_target;
        afford::scene_source::apply_file_options(file_options, params);
        if (list_scenes) {
          for (const auto& name : afford::scene_source::scene_names()) std::cout << name << "\n";
          return 0;
        }
        if (print_config) {
          std::cout << afford::config::to_yaml(params);
          return 0;
        }
        afford::scene_source::SceneSourceNode node(params, common.node);
        if (node.run() == 0 && !afford::dds::shutdown_requested()) {
          node.node().log().error("no frame could be published");
          return 1;
        }
        return 0;
      },
      [&](const std::string& path) { afford::config::load_yaml_file(path, params); });
}
