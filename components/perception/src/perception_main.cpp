// afford_perception: environmental primitives, surface patches and occupancy from RGB-D clouds.
#include "afford/dds/cli.hpp"
#include "afford/perception/perception_node.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_perception: turns organized RGB-D clouds from /afford/camera/points into environmental "
      "primitives "
      "(planes, cylinders, spheres with shape scores, boundary polygons and up-vector) on "
      "/afford/primitives, "
      "supervoxel surface patches with their Local Curvature Frames on /afford/patches, and an OctoMap of "
      "occupied and free space on /afford/occupancy, all in the world frame given by /afford/camera/pose or "
      "--camera-pose.\n"
      "Examples:\n"
      "  afford_perception\n"
      "  afford_perception --camera-pose 0 0 1.2 0 0 0 1 --up 0 0 1\n"
      "  afford_perception -c perception.yaml --print-config"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::perception::PerceptionParams params;
  std::string config_file;
  bool print_config = false, no_patches = false;
  std::uint64_t count = 0;
  std::vector<double> camera_pose, up;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--camera-pose", camera_pose,
                 "X_WC x y z qx qy qz qw when none arrives on /afford/camera/pose")
      ->expected(7);
  app.add_option("--up", up, "up-vector x y z in the world frame when there is no IMU")->expected(3);
  app.add_option("--count", count, "stop after this many frames (0: no limit)");
  app.add_flag("--no-patches", no_patches, "skip the surface patches");
  app.add_option("--occupancy-every", params.occupancy_every,
                 "update the occupancy map every n-th frame (0: never)");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");

  return afford::dds::run_node<afford::perception::PerceptionNode>(
      app, common, "perception", argc, argv, params, print_config, count, [&]() -> std::optional<int> {
        if (!camera_pose.empty()) params.camera_pose = camera_pose;
        if (!up.empty()) params.up = up;
        if (no_patches) params.find_patches = false;
        return std::nullopt;
      });
}
