// afford_scene_source: publishes RGB-D clouds from files or built-in synthetic scenes.
#include <iostream>

#include "afford/common/config.hpp"
#include "afford/dds/cli.hpp"
#include "afford/scene_source/scene_source_node.hpp"
#include "afford/scene_source/readers.hpp"

int main(int argc, char** argv) {

  CLI::App app{
      "afford_scene_source: publishes sensor_msgs/PointCloud2 on /afford/camera/points (and Imu gravity on "
      "/afford/camera/imu) from PCD/PLY files, depth images with intrinsics, directories of frames, or a "
      "built-in synthetic scene rendered through a structured-light noise model.\n"
      "Examples:\n"
      "  afford_scene_source                                  # synthetic table scene at 10 Hz\n"
      "  afford_scene_source --scene valve --ground-truth gt.json --count 30\n"
      "  afford_scene_source -i ../shared/data/mosd/learn --rate 5\n"
      "  afford_scene_source -i depth.png --fx 535.4 --fy 539.2 --cx 320.1 --cy 247.6 --depth-scale 0.0002"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::scene_source::SceneSourceParams params;
  std::string config_file, intrinsics_xml;
  bool once = false, print_config = false, list_scenes = false;
  std::vector<double> camera_position, camera_target;
  afford::dds::add_config_option(app, config_file);
  app.add_option("-i,--input", params.inputs, "PCD/PLY/depth image files or directories, in order");
  app.add_option("--scene", params.scene, "synthetic scene when there is no input: table, staircase, ladder, valve, wall");
  app.add_option("--rate", params.rate_hz, "frames per second");
  app.add_option("--count", params.count, "stop after this many frames (0: no limit)");
  app.add_flag("--once", once, "publish the inputs once (synthetic: a single frame) instead of looping");
  app.add_option("--seed", params.seed, "noise seed of synthetic frames");
  app.add_option("--camera-position", camera_position, "synthetic camera position x y z [m] (world, z up)")->expected(3);
  app.add_option("--camera-target", camera_target, "synthetic camera look-at target x y z [m]")->expected(3);
  app.add_flag("--no-noise", [&](std::int64_t) { params.sensor.noise = false; }, "synthetic: exact depths");
  app.add_option("--ground-truth", params.ground_truth_file, "write the synthetic scene's ground truth JSON here");
  app.add_option("--save", params.save_directory,
                 "also write every published frame to this directory as binary PCD (VIEWPOINT = camera pose)");
  app.add_option("--fx", params.intrinsics.fx, "depth images: focal length x [px]");
  app.add_option("--fy", params.intrinsics.fy, "depth images: focal length y [px]");
  app.add_option("--cx", params.intrinsics.cx, "depth images: principal point x [px]");
  app.add_option("--cy", params.intrinsics.cy, "depth images: principal point y [px]");
  app.add_option("--intrinsics-xml", intrinsics_xml, "depth images: PCL grabber intrinsics XML (sets fx fy cx cy and scale)");
  app.add_option("--depth-scale", params.depth.scale, "depth images: metres per raw unit (TUM 0.0002, mm 0.001)");
  app.add_option("--depth-encoding", params.depth.kind,
                 "depth images: scale, or kinect_disparity (NYU: z = 351.3 / (1092.5 - raw))");
  app.add_option("--depth-swap-bytes", params.depth.swap_bytes, "depth images: 16-bit byte order: auto, true, false");
  app.add_option("--imu-file", params.imu_file, "stair-perception IMU text file: gravity for every frame");
  app.add_option("--frame-id", params.frame_id, "frame_id of the published clouds");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");
  app.add_flag("--list-scenes", list_scenes, "list the synthetic scenes and exit");

  return afford::dds::run_main(app, common, "scene_source", argc, argv, [&]() -> int {
    if (once) params.loop = false;
    if (!camera_position.empty()) params.camera_position = camera_position;
    if (!camera_target.empty()) params.camera_target = camera_target;
    if (!intrinsics_xml.empty()) {
      params.intrinsics = afford::scene_source::read_grabber_intrinsics(intrinsics_xml);
      params.depth.scale = afford::scene_source::read_grabber_depth_scale(intrinsics_xml);
    }
    if (list_scenes) {
      for (const auto& name : afford::scene_source::scene_names()) std::cout << name << "\n";
      return 0;
    }
    if (print_config) {
      std::cout << afford::config::to_yaml(params);
      return 0;
    }
    afford::scene_source::SceneSourceNode node(params, common.node);
    node.run();
    return 0;
  }, [&](const std::string& path) { afford::config::load_yaml_file(path, params); });
}
