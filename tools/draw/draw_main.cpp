// afford_draw: affordances drawn as the hierarchy paper's Figs. 10-12 to a PNG, from a built-in
// scene or a cloud file through perception and the hierarchy in-process (no DDS). The node that
// draws what runs live, as rviz2 markers, is afford_visualizer.
#include <algorithm>
#include <iostream>
#include <map>

#include "afford/common/command_line.hpp"
#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/tools/offline_affordances.hpp"
#include "afford/visualizer/render.hpp"

namespace viz = afford::visualizer;

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_draw: draws affordances as the hierarchy paper's Figs. 10-12 (each end-effector pose a short "
      "line from red, certainty 0, to green, 1; bimanual hands joined by a line) over a view, to a PNG: a "
      "built-in scene (--scene) or a cloud file (--cloud) through perception and the hierarchy in-process.\n"
      "Examples:\n"
      "  afford_draw --scene valve --labels Bi-Tn --png valve_bi_tn.png\n"
      "  afford_draw --scene staircase --labels G-Pr G-Pl --png staircase.png\n"
      "  afford_draw --scene table --labels G-Pl Lf Sp --panels --spacing 0.05 --scale 1 --png table.png\n"
      "  afford_draw --cloud ../shared/data/mosd/learn/learn0.pcd --labels Sp G-Pr --png learn0.png"};
  afford::tools::OfflineView view;
  viz::RenderParams render;
  std::string png, config_file, log_level = "info";
  bool print_config = false;
  app.add_option("--png", png, "the PNG file to write (needed unless --print-config)");
  app.add_option("--scene", view.scene, "a built-in scene (table, staircase, ladder, valve, wall, clutter)");
  app.add_option("--cloud", view.cloud_file, "an organized cloud file (PCD, PLY, depth image)");
  app.add_option("--camera-pose", view.camera_pose, "with --cloud: X_WC x y z qx qy qz qw")->expected(7);
  app.add_option("--embodiment", view.embodiment, "human, armar3, armar4 or a YAML file (default armar3)");
  app.add_option("-c,--config", config_file, "a YAML file of drawing parameters (--print-config shows them)");
  app.add_option("--labels", render.labels, "draw only these labels (default: all)");
  app.add_option("--min-certainty", render.min_certainty, "omit certainties below this (default 0.05)");
  app.add_option("--spacing", render.spacing,
                 "draw one pose per label and cube of this side [m], the most certain (default 0: all)");
  app.add_flag(
      "--panels", render.panels,
      "one panel per label (those of --labels, else those found), side by side, as the paper's figures "
      "show one certainty function each");
  app.add_option("--scale", render.scale, "PNG pixels per cloud pixel (default 2)");
  app.add_flag("--crop", render.crop,
               "show only the part of the view around the affordances drawn (the same in every panel)");
  app.add_flag("--print-config", print_config, "print the drawing parameters as YAML and exit");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  auto log = afford::log::get("draw");
  // The config file first, so that the command line's options override what it sets.
  try {
    if (const std::string file = afford::cli::config_argument(argc, argv); !file.empty()) {
      afford::config::load_yaml_file(file, render);
    }
  } catch (const afford::InvalidInput& e) {
    log->error("{}", e.what());
    return 2;
  }
  if (const auto exit_code = app.parse(argc, argv)) return *exit_code;
  if (print_config) {
    std::cout << afford::config::to_yaml(render);
    return 0;
  }
  try {
    afford::log::set_level(log_level);
    if (png.empty()) throw afford::InvalidInput("--png: give the PNG file to write");
    if (view.scene.empty() == view.cloud_file.empty())
      throw afford::InvalidInput("give exactly one of --scene or --cloud");
    const auto drawn =
        afford::tools::offline_affordances(view, render.labels, std::max(render.min_certainty, 1e-3));
    const std::size_t n = viz::render_png(drawn.cloud, drawn.X_WC, drawn.affordances, render, png);
    log->info("{}: {} primitives, {} affordances drawn", png, drawn.primitives.size(), n);
    for (const auto& p : drawn.primitives) {
      log->debug(
          "primitive {}: type {}, area {:.3f} m2, circular {:.2f}, {} boundary edges at ({:.2f} {:.2f} "
          "{:.2f})",
          p.id, int(p.type), p.area, p.circular, p.boundary.size(), p.pose.translation().x(),
          p.pose.translation().y(), p.pose.translation().z());
    }
    std::map<std::string, std::size_t> per_label;
    for (const auto& a : drawn.affordances) per_label[a.label]++;
    for (const auto& [label, count] : per_label) log->info("  {}: {}", label, count);
    return 0;
  } catch (const afford::InvalidInput& e) {
    log->error("{}", e.what());
    return 2;
  }
}
