// afford_visualizer: affordances drawn as the hierarchy paper's Figs. 10-12 — to a PNG from a
// scene or a cloud file (perception and the hierarchy run in-process), or as a MarkerArray on
// /afford/markers for every AffordanceArray on /afford/affordances.
#include <iostream>
#include <map>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/cli.hpp"
#include "afford/tools/offline_affordances.hpp"
#include "afford/visualizer/render.hpp"
#include "afford/visualizer/visualizer_node.hpp"

namespace {

namespace viz = afford::visualizer;

struct Options {
  afford::tools::OfflineView view;
  std::string png;
  std::uint64_t count = 0;
  viz::RenderParams render;
};

// A scene or a cloud file through perception and the hierarchy, drawn to a PNG.
int render_offline(const Options& o, spdlog::logger& log) {
  const auto view = afford::tools::offline_affordances(o.view, o.render.labels, std::max(o.render.min_certainty, 1e-3));
  const std::size_t n = viz::render_png(view.cloud, view.X_WC, view.affordances, o.render, o.png);
  log.info("{}: {} primitives, {} affordances drawn", o.png, view.primitives.size(), n);
  for (const auto& p : view.primitives) {
    log.debug("primitive {}: type {}, area {:.3f} m2, circular {:.2f}, {} boundary edges at ({:.2f} {:.2f} {:.2f})", p.id,
              int(p.type), p.area, p.circular, p.boundary.size(), p.pose.translation().x(), p.pose.translation().y(),
              p.pose.translation().z());
  }
  std::map<std::string, std::size_t> per_label;
  for (const auto& a : view.affordances) per_label[a.label]++;
  for (const auto& [label, count] : per_label) log.info("  {}: {}", label, count);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_visualizer: draws affordances as the hierarchy paper's Figs. 10-12 (each end-effector pose a short "
      "line from red, certainty 0, to green, 1; bimanual hands joined by a line). With --png: a built-in scene "
      "(--scene) or a cloud file (--cloud) through perception and the hierarchy in-process, to a PNG. Without: a "
      "node that turns every AffordanceArray on /afford/affordances into a visualization_msgs/MarkerArray on "
      "/afford/markers (one LINE_LIST per label) for rviz2.\n"
      "Examples:\n"
      "  afford_visualizer --scene valve --labels Bi-Tn --png valve_bi_tn.png\n"
      "  afford_visualizer --scene staircase --labels G-Pr G-Pl --png staircase.png\n"
      "  afford_visualizer --scene table --labels G-Pl Lf Sp --panels --spacing 0.05 --scale 1 --png table.png\n"
      "  afford_visualizer --cloud ../shared/data/mosd/learn/learn0.pcd --labels Sp G-Pr --png learn0.png\n"
      "  afford_visualizer --min-certainty 0.7"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  Options o;
  std::string config_file;
  bool print_config = false;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--png", o.png, "render to this PNG file instead of running as a node");
  app.add_option("--scene", o.view.scene, "with --png: a built-in scene (table, staircase, ladder, valve, wall, clutter)");
  app.add_option("--cloud", o.view.cloud_file, "with --png: an organized cloud file (PCD, PLY, depth image)");
  app.add_option("--camera-pose", o.view.camera_pose, "with --cloud: X_WC x y z qx qy qz qw")->expected(7);
  app.add_option("--embodiment", o.view.embodiment, "with --png: human, armar3, armar4 or a YAML file");
  app.add_option("--labels", o.render.labels, "draw only these labels (default: all)");
  app.add_option("--min-certainty", o.render.min_certainty, "omit certainties below this (default 0.05)");
  app.add_option("--spacing", o.render.spacing,
                 "draw one pose per label and cube of this side [m], the most certain (default 0: all)");
  app.add_flag("--panels", o.render.panels,
               "with --png: one panel per label (those of --labels, else those found), side by side, as the paper's "
               "figures show one certainty function each");
  app.add_option("--scale", o.render.scale, "with --png: PNG pixels per cloud pixel (default 2)");
  app.add_flag("--crop", o.render.crop,
               "with --png: show only the part of the view around the affordances drawn (the same in every panel)");
  app.add_option("--count", o.count, "node: stop after this many AffordanceArrays (0: no limit)");
  app.add_flag("--print-config", print_config, "print the drawing parameters as YAML and exit");

  return afford::dds::run_main(app, common, "visualizer", argc, argv, [&]() -> int {
    if (print_config) {
      std::cout << afford::config::to_yaml(o.render);
      return 0;
    }
    auto log = afford::log::get("visualizer");
    if (!o.png.empty()) {
      if (o.view.scene.empty() == o.view.cloud_file.empty()) throw afford::InvalidInput("--png needs exactly one of --scene or --cloud");
      return render_offline(o, *log);
    }
    if (!o.view.scene.empty() || !o.view.cloud_file.empty()) throw afford::InvalidInput("--scene and --cloud need --png");
    viz::VisualizerNode node(o.render, common.node);
    node.run(o.count);
    return 0;
  }, [&](const std::string& path) { afford::config::load_yaml_file(path, o.render); });
}
