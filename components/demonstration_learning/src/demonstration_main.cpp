// afford_demonstration_learning: shared grasp affordances learned from demonstration
// (demonstration paper): train a model from demonstration files, record demonstrations from DDS,
// and the node that proposes grasps for novel objects on /afford/learned_grasps.
#include <iostream>
#include <optional>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/cli.hpp"
#include "afford/demonstration_learning/demonstration_node.hpp"
#include "afford/demonstration_learning/model_tools.hpp"

namespace dl = afford::demonstration_learning;

namespace {

// The model tools' subcommands (train, synthesize) and record: their options and, but for
// record (a DDS node), their run.
struct ModelCommands {
  void add(afford::cli::App& app) {
    train = app.add_subcommand("train", "fit the model to demonstration files and write it");
    train->add_option("--demonstrations", demonstration_files, "demonstration files (one line per grasp)")
        ->required();
    train->add_option("--out", model_out, "model file to write (JSON)")->required();
    train->add_option("--params", model_config, "YAML file of model parameters (see --print-params)");
    train->add_option("--affordances", model_params.affordances, "A, shared affordances (default 10)");
    train->add_option("--seed", model_params.seed, "random seed (default 1)");
    train->add_flag("--print-params", print_params, "print the model parameters as YAML and exit");

    record =
        app.add_subcommand("record", "append demonstrations from /afford/grasp_demonstrations to a file");
    record->add_option("--out", record_out, "demonstration file (appended to)")->required();
    record->add_option("--count", record_count, "stop after this many demonstrations (0: no limit)");

    synthesize = app.add_subcommand(
        "synthesize",
        "write the training demonstrations of the synthetic grasping world (afford_eval demonstration's) "
        "to a file, to try train and the node without a robot");
    synthesize->add_option("--out", synthesize_out, "demonstration file to write")->required();
    synthesize->add_option("--seed", synthesize_seed, "world seed (default 1)");
    // The shared options (--domain, --log-level, ...) may also follow a subcommand.
    for (auto* sub : {train, record, synthesize}) sub->fallthrough();
  }

  // The exit status of train or synthesize when given, else nullopt.
  std::optional<int> run() {
    if (*train) {
      if (!model_config.empty()) afford::config::load_yaml_file(model_config, model_params);
      if (print_params) {
        std::cout << afford::config::to_yaml(model_params);
        return 0;
      }
      dl::train_model_files(demonstration_files, model_params, model_out);
      return 0;
    }
    if (*synthesize) {
      dl::write_synthetic_demonstrations(synthesize_out, synthesize_seed);
      return 0;
    }
    return std::nullopt;
  }

  afford::cli::App *train = nullptr, *record = nullptr, *synthesize = nullptr;
  std::vector<std::string> demonstration_files;
  std::string model_out, model_config;
  dl::ModelParams model_params;
  bool print_params = false;
  std::string record_out;
  std::uint64_t record_count = 0;
  std::string synthesize_out;
  std::uint64_t synthesize_seed = 1;
};

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_demonstration_learning: the demonstration paper's topic model of grasp affordances shared "
      "among "
      "objects. `train` fits it to demonstration files (canonical orientations by Dimroth-Watson EM, "
      "affordances "
      "by collapsed Gibbs sampling, eqs. 10-15); `record` writes demonstrations arriving on "
      "/afford/grasp_demonstrations to a file; without a subcommand it runs the node that turns perception's "
      "object primitives into blob features and publishes grasp candidates (eqs. 16-18) on "
      "/afford/learned_grasps.\n"
      "Examples:\n"
      "  afford_demonstration_learning record --out demos.txt\n"
      "  afford_demonstration_learning train --demonstrations demos.txt --out grasp_model.json\n"
      "  afford_demonstration_learning --model grasp_model.json --camera-pose -1.1 0 1.45 0.616 -0.616 0.346 "
      "-0.346"};
  app.require_subcommand(0, 1);
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  std::string config_file;
  afford::dds::add_config_option(app, config_file);

  dl::LearnedGraspParams node_params;
  bool print_config = false;
  std::uint64_t count = 0;
  app.add_option("--model", node_params.model, "trained model file (from `train`)");
  app.add_option("--camera-pose", node_params.camera_pose,
                 "X_WC x y z qx qy qz qw when none is published on /afford/camera/pose")
      ->expected(7);
  app.add_option("--candidates", node_params.candidates, "grasps per object (default 6)");
  app.add_option("--count", count, "stop after this many primitive frames (0: no limit)");
  app.add_flag("--print-config", print_config, "print the node's effective parameters as YAML and exit");

  ModelCommands tools;
  tools.add(app);

  return afford::dds::run_main(
      app, common, "demonstration_learning", argc, argv,
      [&]() -> int {
        auto log = afford::log::get("demonstration_learning");
        if (const auto status = tools.run()) return *status;
        if (*tools.record) {
          dl::DemonstrationRecorder recorder(tools.record_out, common.node);
          const auto n = recorder.run(tools.record_count);
          log->info("recorded {} demonstrations into {}", n, tools.record_out);
          return 0;
        }
        if (print_config) {
          std::cout << afford::config::to_yaml(node_params);
          return 0;
        }
        afford::require_input(!node_params.model.empty(),
                              "--model: give a trained model file (see `train --help`)");
        dl::LearnedGraspNode node(node_params, common.node);
        node.run(count);
        return 0;
      },
      [&](const std::string& path) { afford::config::load_yaml_file(path, node_params); });
}
