// afford_visualizer: affordances drawn as the hierarchy paper's Figs. 10-12 — to a PNG from a
// scene or a cloud file (perception and the hierarchy run in-process), or as a MarkerArray on
// /afford/markers for every AffordanceArray on /afford/affordances.
#include <atomic>
#include <chrono>
#include <mutex>
#include <iostream>
#include <map>
#include <thread>

#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "afford/visualizer/render.hpp"
#include "afford/dds/ports.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

namespace {

namespace ah = afford::affordance_hierarchy;
namespace viz = afford::visualizer;

struct Options {
  std::string scene, cloud_file, png, embodiment = "armar3";
  std::vector<double> camera_pose;
  std::uint64_t count = 0;
  viz::RenderParams render;
};

// A scene or a cloud file through perception and the hierarchy, drawn to a PNG.
int render_offline(const Options& o, spdlog::logger& log) {
  afford::cloud::Cloud cloud;
  afford::geometry::Pose3 X_WC;
  afford::perception::PerceptionParams pp;
  if (!o.scene.empty()) {
    afford::scene_source::SceneSourceParams sp;
    sp.scene = o.scene;
    afford::scene_source::FrameSource source(sp);
    cloud = afford::cloud::decode(source.frame(0).cloud);
    X_WC = source.X_WC();
    pp.up = {0, 0, 1};
  } else {
    cloud = afford::cloud::decode(afford::scene_source::read_cloud_file(o.cloud_file));
    pp.camera_pose = o.camera_pose;
  }
  afford::perception::PerceptionPipeline pipeline(pp);
  if (o.scene.empty()) X_WC = pipeline.configured_camera_pose();
  afford::perception::PerceptionFrame frame;
  pipeline.process(cloud, std::nullopt, X_WC, frame);
  if (!frame.rejected.empty()) throw afford::InvalidInput("perception rejected the cloud: " + frame.rejected);
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  ah::ExtractionParams xp;
  xp.threshold = std::max(o.render.min_certainty, 1e-3);
  const ah::Extractor extractor(hierarchy, ah::load_embodiment(o.embodiment), xp);
  ah::Extraction out;
  extractor.extract(frame.primitives, out, o.render.labels);
  std::vector<viz::DrawnAffordance> drawn;
  std::map<std::string, std::size_t> per_label;
  for (const auto& a : out.affordances) {
    drawn.push_back({out.label(a), out.e1(a), a.bimanual() ? std::optional(out.e2(a)) : std::nullopt, a.certainty});
    per_label[out.label(a)]++;
  }
  const std::size_t n = viz::render_png(cloud, X_WC, drawn, o.render, o.png);
  log.info("{}: {} primitives, {} affordances drawn", o.png, frame.primitives.size(), n);
  for (const auto& p : frame.primitives) log.debug("primitive {}: type {}, area {:.3f} m2, circular {:.2f}, {} boundary edges at ({:.2f} {:.2f} {:.2f})", p.id, int(p.type), p.area, p.circular, p.boundary.size(), p.pose.translation().x(), p.pose.translation().y(), p.pose.translation().z());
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
  app.add_option("--scene", o.scene, "with --png: a built-in scene (table, staircase, ladder, valve, wall, clutter)");
  app.add_option("--cloud", o.cloud_file, "with --png: an organized cloud file (PCD, PLY, depth image)");
  app.add_option("--camera-pose", o.camera_pose, "with --cloud: X_WC x y z qx qy qz qw")->expected(7);
  app.add_option("--embodiment", o.embodiment, "with --png: human, armar3, armar4 or a YAML file");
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
      if (o.scene.empty() == o.cloud_file.empty()) throw afford::InvalidInput("--png needs exactly one of --scene or --cloud");
      return render_offline(o, *log);
    }
    if (!o.scene.empty() || !o.cloud_file.empty()) throw afford::InvalidInput("--scene and --cloud need --png");
    afford::dds::Node node("visualizer", common.node);
    afford::dds::Writer<visualization_msgs::msg::MarkerArrayPubSubType> markers(node.participant(), afford::dds::ports::kMarkers);
    std::atomic<std::uint64_t> received{0};
    visualization_msgs::msg::MarkerArray message;
    std::mutex mutex;
    afford::dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType> affordances(
        node.participant(), afford::dds::ports::kAffordances,
        [&](afford_msgs::msg::AffordanceArray& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex);
          try {
            viz::to_markers(viz::from_msg(m), o.render, m.header(), message);
          } catch (const afford::InvalidInput& e) {
            node.count("bad_inputs");
            node.report_error(std::string("/afford/affordances: ") + e.what() + "; message skipped");
            return;
          }
          markers.write(message);
          node.count("messages_drawn");
          ++received;
        },
        node.error_handler());
    node.set_state(afford::dds::NodeState::Running);
    log->info("drawing /afford/affordances on /afford/markers");
    while (!afford::dds::shutdown_requested() && (o.count == 0 || received < o.count)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    log->info("drew {} message(s)", received.load());
    return 0;
  }, [&](const std::string& path) { afford::config::load_yaml_file(path, o.render); });
}
