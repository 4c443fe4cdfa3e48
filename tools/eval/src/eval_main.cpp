// afford_eval: measures components against ground truth: `afford_eval perception` and
// `afford_eval affordances` (affordance_eval.cpp).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "afford/common/command_line.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "affordance_eval.hpp"
#include "demonstration_eval.hpp"
#include "fusion_eval.hpp"
#include "perception_eval.hpp"
#include "planning_eval.hpp"

namespace {

// Every subcommand's options, and the run of the one parsed.
struct Commands {
  void add(afford::cli::App& app) {
    add_perception(app);
    add_affordances(app);
    add_fusion(app);
    add_planning(app);
    add_demonstration(app);
  }

  void add_perception(afford::cli::App& app) {
    perception = app.add_subcommand("perception",
                                    "primitives against labelled frames: per-category table, then one "
                                    "JSON line (frames, frames_rejected and why, "
                                    "mean_purity, pixel_purity (weighted by size), objects_covered_80, "
                                    "table_found, table_normal_err_deg_median, cylinders_found, "
                                    "cylinder_radius_err_mm_median, cylinder_precision, "
                                    "spurious_cylinders_per_frame, the same for spheres, "
                                    "ms_per_frame_median)");
    perception->add_option("--mosd", mosd_dir,
                           "directory of mOSD-format labelled PCDs (label decades = objects, 1-9 = table)");
    perception->add_flag("--synthetic", synthetic,
                         "the built-in synthetic scenes against their ground truth");
    perception_options.categories_file =
        std::string(AFFORD_SOURCE_DIR) + "/tools/eval/data/mosd_learn_categories.txt";
    perception->add_option(
        "--debug-dir", perception_options.debug_dir,
        "write a PNG per frame here: green covered, red uncovered object pixels, blue impure");
    perception->add_option(
        "--categories", perception_options.categories_file,
        "'frame category' per line (boxes, stacked, occluded, cylindrical, or your own); frames not "
        "listed count in every figure but the shape ones (default: the mOSD learn split's file)");
    perception->add_option(
        "--min-curved-pixels", perception_options.min_curved_pixels,
        "curved primitives of at least this many pixels count for cylinder and sphere precision (200)");
    perception->add_option(
        "--unorganize", unorganize_seed,
        "first make each organized frame unorganized: invalid points dropped, the rest shuffled by this seed "
        "(perception organizes it again; ms includes that)");
    perception->fallthrough();
  }

  void add_affordances(afford::cli::App& app) {
    affordances = app.add_subcommand(
        "affordances",
        "the affordance hierarchy on perceived primitives: --synthetic prints per-label precision and "
        "recall, "
        "--mosd support on the table and grasps on the objects that fit the hand; then one JSON line "
        "(precision, "
        "recall or support_on_table, graspable_objects_with_grasp; ms_per_frame_median)");
    affordances->add_option("--mosd", affordance_mosd, "directory of mOSD-format labelled PCDs");
    affordances->add_flag("--synthetic", affordance_synthetic,
                          "the built-in scenes against their expected affordances");
    affordances->add_option("--embodiment", affordance_options.embodiment,
                            "human, armar3, armar4 or a YAML file");
    affordances->add_option("--threshold", affordance_options.threshold,
                            "score poses with certainty >= this");
    affordance_options.categories_file = perception_options.categories_file;
    affordances->add_option(
        "--categories", affordance_options.categories_file,
        "mOSD: 'frame category' per line; box-only categories' prismatic grasps are also tallied "
        "apart (default: the mOSD learn split's file)");
    affordances->fallthrough();
  }

  void add_fusion(afford::cli::App& app) {
    fusion = app.add_subcommand("fusion",
                                "hypothesis fusion: --synthetic a simulated moving-camera sequence with "
                                "known action poses, sensor noise, "
                                "dropouts, clutter and an object removed half way; --sequence DIR "
                                "consecutive PCD frames through perception, "
                                "the hierarchy and the patch heuristics; then one JSON line "
                                "(single_frame_pos_err_mm, fused_pos_err_mm, "
                                "single_frame_rot_err_deg, fused_rot_err_deg, "
                                "removed_object_frames_to_vanish, id_switches; or ids kept and "
                                "pose jitter)");
    fusion->add_flag("--synthetic", fusion_synthetic,
                     "the built-in simulated sequence against its ground truth");
    fusion->add_option("--sequence", fusion_sequence,
                       "a directory of consecutive organized PCD frames (e.g. grabber_sequences/pcd)");
    fusion->add_option("--seeds", fusion_options.seeds, "synthetic: runs averaged (default 10)");
    fusion->add_option("--frames", fusion_options.frames, "synthetic: frames per run (default 40)");
    fusion->fallthrough();
  }

  void add_planning(afford::cli::App& app) {
    planning = app.add_subcommand("planning",
                                  "reach planning: --scenarios runs the built-in scenarios (valve turn, "
                                  "ladder rung, box lift, wall lean, "
                                  "handrail) x frames x start configurations through perception, the "
                                  "hierarchy, reachability, selection and the "
                                  "reach planner, and re-checks every plan densely (1 cm / 1 deg)");
    planning->add_flag("--scenarios", planning_scenarios, "the built-in scenarios")->required();
    planning->add_option("--maps", planning_options.maps_dir,
                         "directory of left_hand.map and right_hand.map (build/maps)");
    planning->add_option("--seeds", planning_options.seeds,
                         "frames per scenario, also the IK seeds (default 3)");
    planning->add_option("--starts", planning_options.starts, "start configurations, 1-4 (default 3)");
    planning->add_option("--planner", planning_options.planner, "OMPL planner (default RRTConnect)");
    planning->add_option("--planning-time", planning_options.planning_time,
                         "budget per plan [s] (default 1)");
    planning->add_option("--only", planning_options.only, "one scenario by name");
    planning
        ->add_option("--base-pose", planning_options.base_pose,
                     "X_WB x y z qx qy qz qw for the scenarios run")
        ->expected(7);
    planning->add_option("--frames", planning_options.frames,
                         "frames pooled per run, as fusion would (default 5)");
    planning->fallthrough();
  }

  void add_demonstration(afford::cli::App& app) {
    demonstration = app.add_subcommand(
        "demonstration",
        "grasp affordances from demonstration: --synthetic trains on demonstrated objects of the synthetic "
        "grasping world "
        "(three families, planted shared affordances), proposes 6 grasps per novel object, judges them with "
        "the grasp "
        "oracle beside the paper's naive model; then one JSON line (ari, learned_success, naive_success, "
        "heldout_loglik, baseline_loglik)");
    demonstration->add_flag("--synthetic", demonstration_synthetic, "the synthetic grasping world")
        ->required();
    demonstration->add_option("--seeds", demonstration_options.seeds, "worlds averaged (default 5)");
    demonstration->fallthrough();
  }

  // Throws InvalidInput for options that do not go together.
  int run() {
    if (planning->parsed()) return afford::eval::evaluate_planning_scenarios(planning_options);
    if (demonstration->parsed()) return afford::eval::evaluate_demonstration_synthetic(demonstration_options);
    if (fusion->parsed()) {
      if (fusion_sequence.empty() == !fusion_synthetic) {
        throw afford::InvalidInput("fusion: give exactly one of --synthetic or --sequence DIR");
      }
      return fusion_synthetic ? afford::eval::evaluate_fusion_synthetic(fusion_options)
                              : afford::eval::evaluate_fusion_sequence(fusion_sequence, fusion_options);
    }
    if (affordances->parsed()) {
      if (affordance_mosd.empty() == !affordance_synthetic) {
        throw afford::InvalidInput("affordances: give exactly one of --mosd DIR or --synthetic");
      }
      return affordance_synthetic
                 ? afford::eval::evaluate_affordances_synthetic(affordance_options)
                 : afford::eval::evaluate_affordances_mosd(affordance_mosd, affordance_options);
    }
    if (mosd_dir.empty() == !synthetic)
      throw afford::InvalidInput("perception: give exactly one of --mosd DIR or --synthetic");
    if (perception->count("--unorganize") > 0) {
      if (synthetic)
        throw afford::InvalidInput("perception: --unorganize applies to --mosd files, not to --synthetic");
      perception_options.unorganize_seed = unorganize_seed;
    }
    return synthetic ? afford::eval::evaluate_perception_synthetic(perception_options)
                     : afford::eval::evaluate_perception_mosd(mosd_dir, perception_options);
  }

  afford::cli::App *perception = nullptr, *affordances = nullptr, *fusion = nullptr, *planning = nullptr,
                   *demonstration = nullptr;
  std::string mosd_dir;
  bool synthetic = false;
  afford::eval::PerceptionEvalOptions perception_options;
  std::uint64_t unorganize_seed = 0;
  std::string affordance_mosd;
  bool affordance_synthetic = false;
  afford::eval::AffordanceEvalOptions affordance_options;
  bool fusion_synthetic = false;
  std::string fusion_sequence;
  afford::eval::FusionEvalOptions fusion_options;
  bool planning_scenarios = false;
  afford::eval::PlanningEvalOptions planning_options;
  bool demonstration_synthetic = false;
  afford::eval::DemonstrationEvalOptions demonstration_options;
};

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{"afford_eval: measures afford's components against ground truth."};
  app.require_subcommand(1);
  Commands commands;
  commands.add(app);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  app.fallthrough();
  if (const auto exit_code = app.parse(argc, argv)) return *exit_code;
  auto log = afford::log::get("eval");
  try {
    afford::log::set_level(log_level);
    return commands.run();
  } catch (const afford::InvalidInput& e) {
    log->error("{}", e.what());
    return 2;
  }
}
