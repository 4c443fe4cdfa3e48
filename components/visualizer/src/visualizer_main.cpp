// afford_visualizer: the node that draws every AffordanceArray on /afford/affordances as a
// MarkerArray on /afford/markers for rviz2 (afford_draw draws a view to a PNG).
#include "afford/dds/cli.hpp"
#include "afford/visualizer/visualizer_node.hpp"

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_visualizer: turns every AffordanceArray on /afford/affordances into a "
      "visualization_msgs/MarkerArray "
      "on /afford/markers for rviz2: one LINE_LIST per label, each end-effector pose a short line from red, "
      "certainty 0, to green, 1, bimanual hands joined by a line (the hierarchy paper's Figs. 10-12). To "
      "draw a "
      "scene or a cloud file to a PNG, use afford_draw.\n"
      "Examples:\n"
      "  afford_visualizer\n"
      "  afford_visualizer --labels Bi-Tn G-Pr --min-certainty 0.7\n"
      "  afford_visualizer -c markers.yaml --print-config"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  afford::visualizer::RenderParams render;
  std::string config_file;
  bool print_config = false;
  std::uint64_t count = 0;
  afford::dds::add_config_option(app, config_file);
  app.add_option("--labels", render.labels, "draw only these labels (default: all)");
  app.add_option("--min-certainty", render.min_certainty, "omit certainties below this (default 0.05)");
  app.add_option("--spacing", render.spacing,
                 "draw one pose per label and cube of this side [m], the most certain (default 0: all)");
  app.add_option("--count", count, "stop after this many AffordanceArrays (0: no limit)");
  app.add_flag("--print-config", print_config, "print the drawing parameters as YAML and exit");

  return afford::dds::run_node<afford::visualizer::VisualizerNode>(app, common, "visualizer", argc, argv,
                                                                   render, print_config, count);
}
