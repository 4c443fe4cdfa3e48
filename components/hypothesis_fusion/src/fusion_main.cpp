// afford_hypothesis_fusion: fuses the affordances of every frame into tracked hypotheses (UKF on
// manifolds for the pose, a 2-state HMM per affordance for its existence).
#include "afford/dds/cli.hpp"
#include "afford/hypothesis_fusion/fusion_node.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_hypothesis_fusion: fuses the action observations of /afford/affordances, "
      "/afford/learned_grasps and "
      "/afford/patches over time into hypotheses with a mean pose, a 6x6 covariance (unscented Kalman filter "
      "on "
      "R^3 x SO(3)) and an existence certainty per affordance (2-state HMM), following the fusion paper "
      "III-C, and "
      "publishes them with stable ids on /afford/hypotheses.\n"
      "Examples:\n"
      "  afford_hypothesis_fusion\n"
      "  afford_hypothesis_fusion --inputs affordances --camera-pose -1.2 0 1.5 0 0 0 1\n"
      "  afford_hypothesis_fusion -c fusion.yaml --print-config"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::hypothesis_fusion::FusionNodeParams params;
  std::string config_file;
  bool print_config = false;
  std::uint64_t count = 0;
  std::vector<std::string> inputs;
  std::vector<double> camera_pose;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--inputs", inputs, "affordances, learned_grasps, patches (default all three)");
  app.add_option("--camera-pose", camera_pose,
                 "X_WC x y z qx qy qz qw when none is published on /afford/camera/pose")
      ->expected(7);
  app.add_option("--world-frame", params.world_frame, "frame_id of the world (default world)");
  app.add_option("--snapshot", params.snapshot_file,
                 "save the fused hypotheses to this file (every --snapshot-period s and at exit) and restore "
                 "them at start");
  app.add_option("--snapshot-period", params.snapshot_period, "snapshot period [s] (default 5)");
  app.add_option("--count", count, "stop after this many input frames (0: no limit)");
  app.add_flag("--print-config", print_config, "print the effective parameters as YAML and exit");

  return afford::dds::run_node<afford::hypothesis_fusion::FusionNode>(
      app, common, "hypothesis_fusion", argc, argv, params, print_config, count, [&]() -> std::optional<int> {
        if (!inputs.empty()) params.inputs = inputs;
        if (!camera_pose.empty()) params.camera_pose = camera_pose;
        return std::nullopt;
      });
}
