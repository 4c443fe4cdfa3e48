// afford_pipeline: every component's node in one process (their samples go through the
// transports, see below), a task sent once the pipeline has reachable hypotheses, and a readable
// summary of what came out — primitives, affordances, fused and reachable hypotheses, the
// selected target and the plan — with PNG renders of the scene's affordances and of the chosen
// poses with the hands' paths.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "afford/affordance_hierarchy/hierarchy.hpp"
#include "afford/affordance_hierarchy/hierarchy_node.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/demonstration_learning/demonstration_node.hpp"
#include "afford/execution_planning/execution_planning_node.hpp"
#include "afford/hypothesis_fusion/fusion_node.hpp"
#include "afford/perception/perception_node.hpp"
#include "afford/pipeline/scenarios.hpp"
#include "afford/reach_planner/reach_planner_node.hpp"
#include "afford/reachability/reachability_messages.hpp"
#include "afford/reachability/reachability_node.hpp"
#include "afford/reachability/stance.hpp"
#include "afford/scene_source/options.hpp"
#include "afford/scene_source/scene_source_node.hpp"
#include "afford/sim_controller/sim_controller_node.hpp"
#include "afford/visualizer/markers.hpp"
#include "afford/visualizer/pictures.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace {

namespace ep = afford::execution_planning;
namespace rp = afford::reach_planner;
namespace viz = afford::visualizer;
using Clock = std::chrono::steady_clock;

struct Options {
  afford::scene_source::SceneSourceParams source;
  bool no_source = false;
  bool observe = false;  // no nodes: the components run as their own processes
  bool serve = false;    // no task of its own: serve other publishers of /afford/task
  bool stay = false;     // after the answer, keep the nodes running until --seconds or a signal
  bool execute = false;  // the simulated controller executes the plan; the task is then asked again
  std::string task = "Bi-Tn";
  std::string task_id;  // empty: pipeline-<task>
  std::vector<std::string> end_effectors;
  std::vector<double> region;
  std::vector<double> base_pose{0.45, 0, 0, 0, 0, 0, 1};
  std::vector<std::string> base_pose_text;  // as given: 7 numbers, x y yaw-degrees, or "auto"
  std::string scenario;                     // a built-in planning scenario's scene, task and stance
  bool auto_stance = false;
  std::string left_map, right_map, grasp_model, out = "build/run";
  double task_delay = 4.0, seconds = 90.0, planning_time = 0.0, task_timeout = 20.0, scene_wait = 3.0;
  double handshake_wait = 20.0;
  double action_radius = 2.5;  // the hierarchy's full-resolution radius around a given base pose
  std::string planner;
};

// What the pipeline published, as the summary needs it.
struct Seen {
  std::mutex mutex;
  std::optional<sensor_msgs::msg::PointCloud2> cloud;
  std::optional<afford::geometry::Pose3> X_WC;
  afford_msgs::msg::PrimitiveArray primitives;
  afford_msgs::msg::AffordanceArray affordances;
  std::size_t hypotheses = 0, reachable = 0, hotspots = 0, reachable_arrays = 0;
  std::optional<afford_msgs::msg::ReachPlan> plan;
  std::optional<ep::TaskOutcome> outcome;
  // --execute: the latest joint state, and the first task's executed plan once the task is asked
  // again (plan is then the second's).
  std::optional<sensor_msgs::msg::JointState> joint_state;
  std::optional<afford_msgs::msg::ReachPlan> executed;
  std::map<std::string, double> joints_after_first;  // the joint state once the first plan ran
  std::optional<afford_msgs::msg::ReachPlan> again;  // the second plan, when the run ends
  // --base-pose auto: the latest fused hypotheses that afford the task, most certain first.
  std::vector<afford::reachability::Candidate> task_candidates;
  std::size_t hypothesis_arrays = 0;
  std::set<std::string> labels_fused;
};

std::string fixed(double v, int digits = 2) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}
std::string point(const Eigen::Vector3d& p) {
  return "(" + fixed(p.x()) + ", " + fixed(p.y()) + ", " + fixed(p.z()) + ")";
}

// --base-pose as given: x y z qx qy qz qw, or x y yaw with the yaw in degrees about the vertical.
std::vector<double> parse_base_pose(const std::vector<std::string>& text) {
  afford::require_input(
      text.size() == 7 || text.size() == 3,
      "--base-pose takes 7 numbers (x y z qx qy qz qw), 3 (x y yaw-degrees) or 'auto', got " +
          std::to_string(text.size()) + " value(s)");
  std::vector<double> v;
  for (const auto& t : text) {
    char* end = nullptr;
    v.push_back(std::strtod(t.c_str(), &end));
    afford::require_input(end != t.c_str() && *end == '\0' && std::isfinite(v.back()),
                          "--base-pose: '" + afford::printable(t, 32) + "' is not a number");
  }
  if (v.size() == 3) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(v[2] * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
    v = {v[0], v[1], 0.0, q.x(), q.y(), q.z(), q.w()};
  }
  afford::geometry::pose_from_vector(v, "--base-pose");  // validates
  return v;
}

// What the run looked at, for headings and titles: the scene, the file(s) or the topic.
std::string input_name(const Options& o) {
  if (o.no_source || o.observe) return "the clouds of /afford/camera/points";
  if (o.source.inputs.empty()) return "the " + o.source.scene + " scene";
  return std::filesystem::path(o.source.inputs.front()).filename().string() +
         (o.source.inputs.size() > 1 ? " and " + std::to_string(o.source.inputs.size() - 1) + " more" : "");
}

const char* execution_name(std::uint8_t e) {
  static const char* names[] = {"NOT_SENT", "SENT",     "SUCCEEDED", "REJECTED",
                                "ABORTED",  "CANCELED", "TIMED_OUT", "NO_CONTROLLER"};
  return e < sizeof(names) / sizeof(names[0]) ? names[e] : "UNKNOWN";
}

// The largest |q - q_ref| over the trajectory's joints, q from `positions` by name.
double largest_difference(const trajectory_msgs::msg::JointTrajectory& t,
                          const trajectory_msgs::msg::JointTrajectoryPoint& ref,
                          const std::map<std::string, double>& positions) {
  double worst = 0.0;
  for (std::size_t k = 0; k < t.joint_names().size(); ++k) {
    const auto it = positions.find(t.joint_names()[k]);
    worst = std::max(worst, it == positions.end() ? INFINITY : std::abs(it->second - ref.positions()[k]));
  }
  return worst;
}

std::map<std::string, double> by_name(const sensor_msgs::msg::JointState& m) {
  std::map<std::string, double> out;
  for (std::size_t k = 0; k < m.name().size() && k < m.position().size(); ++k)
    out[m.name()[k]] = m.position()[k];
  return out;
}

// --execute: what the simulated controller made of the plan, where the robot ended, and the
// plan of the task asked again from there.
void print_execution(const Seen& seen) {
  const auto& plan = *seen.plan;
  const auto& t = plan.trajectory();
  std::printf("execution:          %s on the simulated controller in %.2f s%s%s\n",
              execution_name(plan.execution()), plan.execution_time(),
              plan.execution_reason().empty() ? "" : ": ", plan.execution_reason().c_str());
  if (!seen.executed) return;
  std::printf(
      "                    joint state after it: max |q - q_goal| = %.1e rad over the plan's %zu joints\n",
      largest_difference(t, t.points().back(), seen.joints_after_first), t.joint_names().size());
  if (!seen.again) {
    std::printf("next task:          no answer within the run\n");
  } else if (seen.again->status() != 0) {
    std::printf("next task:          %s: %s\n", rp::to_string(rp::PlanStatus(seen.again->status())),
                seen.again->reason().c_str());
  } else {
    const auto& u = seen.again->trajectory();
    std::printf(
        "next task:          %s again: SUCCESS, %zu waypoints, starting where the robot stands (max |q_start "
        "- q| = "
        "%.1e rad); executed: %s\n",
        seen.again->request_id().c_str(), u.points().size(),
        largest_difference(u, u.points().front(), seen.joints_after_first),
        execution_name(seen.again->execution()));
  }
}

void print_summary(Seen& seen, const Options& o) {
  std::lock_guard<std::mutex> lock(seen.mutex);
  std::map<int, int> types;
  for (const auto& p : seen.primitives.primitives()) types[p.type()]++;
  std::printf("\n=== afford pipeline: task %s on %s ===\n", o.task.c_str(), input_name(o).c_str());
  std::printf("primitives found:   %zu (%d planes, %d cylinders, %d spheres, %d rings)\n",
              seen.primitives.primitives().size(), types[0], types[1], types[2], types[3]);
  std::map<std::string, std::pair<std::size_t, double>> labels;
  for (const auto& a : seen.affordances.affordances()) {
    auto& l = labels[a.label()];
    ++l.first;
    l.second = std::max(l.second, a.certainty());
  }
  std::vector<std::pair<std::size_t, std::string>> order;
  for (const auto& [label, l] : labels) order.emplace_back(l.first, label);
  std::sort(order.rbegin(), order.rend());
  std::string top;
  for (std::size_t k = 0; k < order.size() && k < 10; ++k) {
    top += (top.empty() ? "" : ", ") + order[k].second + " " + std::to_string(order[k].first) + " (max " +
           fixed(labels[order[k].second].second) + ")";
  }
  std::printf("top affordances:    %zu in the last frame: %s\n", seen.affordances.affordances().size(),
              top.c_str());
  std::printf("fused hypotheses:   %zu, of them reachable (eq. 13) %zu with %zu hotspots (eq. 14)\n",
              seen.hypotheses, seen.reachable, seen.hotspots);
  if (seen.outcome && seen.outcome->selection.status == ep::SelectionStatus::Selected) {
    const auto& s = seen.outcome->selection;
    const std::string body = s.body < 1.0 ? " x body height " + fixed(s.body) : "";
    std::printf(
        "selected target:    hypothesis %llu, score %.3f = certainty %.2f x existence %.2f x stability "
        "%.2f%s "
        "(%zu candidates, attempt %d)\n",
        static_cast<unsigned long long>(s.hypothesis_id), s.score, s.certainty, s.existence, s.stability,
        body.c_str(), s.candidates, seen.outcome->attempts);
    for (const auto& t : s.targets) {
      std::printf("                    %s: grasp at %s, pre-grasp at %s\n", t.end_effector.c_str(),
                  point(t.grasp.translation()).c_str(), point(t.pre_grasp.translation()).c_str());
    }
  }
  if (seen.plan && seen.plan->status() == 0) {
    const auto& t = seen.plan->trajectory();
    const auto& last = t.points().back().time_from_start();
    std::string joints;
    for (const auto& j : t.joint_names()) joints += (joints.empty() ? "" : " ") + j;
    std::printf("plan:               SUCCESS by %s in %.1f ms: %zu waypoints, %.2f s long\n",
                seen.plan->planner().c_str(), seen.plan->planning_time() * 1000.0, t.points().size(),
                last.sec() + 1e-9 * last.nanosec());
    std::printf("                    joints (%zu): %s\n", t.joint_names().size(), joints.c_str());
    if (o.execute) print_execution(seen);
  } else if (seen.plan) {
    std::printf("plan:               %s: %s\n", rp::to_string(rp::PlanStatus(seen.plan->status())),
                seen.plan->reason().c_str());
  } else {
    std::printf("plan:               none within %.0f s\n", o.seconds);
  }
  if ((!seen.plan || seen.plan->status() != 0) && seen.hypotheses > 0 && seen.reachable == 0) {
    std::printf(
        "                    nothing of the %zu fused hypotheses is within reach from the base pose (%.2f, "
        "%.2f, "
        "%.2f)%s\n",
        seen.hypotheses, o.base_pose[0], o.base_pose[1], o.base_pose[2],
        o.auto_stance ? "" : ": --base-pose auto finds where to stand");
  }
}

// The robot and its hands along the trajectory, by forward kinematics at the time samples.
viz::PlanPicture plan_picture(const Seen& seen, const Options& o, const rp::ReachPlanner& planner,
                              const std::string& result) {
  const auto& t = seen.plan->trajectory();
  rp::TimedPath path;
  for (const auto& p : t.points()) {
    path.positions.push_back(Eigen::Map<const Eigen::VectorXd>(p.positions().data(), p.positions().size()));
    path.velocities.push_back(
        Eigen::Map<const Eigen::VectorXd>(p.velocities().data(), p.velocities().size()));
    path.times.push_back(p.time_from_start().sec() + 1e-9 * p.time_from_start().nanosec());
  }
  const Eigen::Isometry3d X_WB = afford::geometry::pose_from_vector(o.base_pose, "base_pose").isometry();
  auto configuration_at = [&](double fraction) {
    Eigen::VectorXd q, v;
    rp::evaluate(path, path.duration() * fraction, q, v);
    Eigen::VectorXd full = planner.current_configuration();
    for (std::size_t j = 0; j < t.joint_names().size(); ++j)
      full(planner.model().joint_index(t.joint_names()[j])) = q(j);
    return full;
  };
  viz::PlanPicture picture;
  picture.title = input_name(o) + "  |  task " + o.task + "  |  " + result + " (" + seen.plan->planner() +
                  ", " + fixed(path.duration(), 1) + " s)";
  viz::DrawnRobot robot;
  robot.model = planner.model_ptr();
  robot.X_WR = X_WB * planner.root_pose_in_base();
  robot.configuration = configuration_at(1.0);
  for (const double f : {0.0, 0.35, 0.7}) robot.ghosts.push_back(configuration_at(f));
  picture.robot = robot;
  for (const auto& target : seen.outcome->selection.targets) {
    const bool left = target.end_effector == "left_hand";
    const std::string hand = left                                  ? "left"
                             : target.end_effector == "right_hand" ? "right"
                                                                   : target.end_effector;
    viz::DrawnPath trace;
    trace.color = left ? 0x1E64FF : 0xFF8C00;
    for (int k = 0; k <= 60; ++k) {
      trace.points.push_back(
          planner.tool_pose(target.end_effector, configuration_at(k / 60.0), X_WB).translation());
    }
    picture.paths.push_back(trace);
    picture.path_names.push_back(hand + " hand's path");
    picture.targets.push_back({hand + " pre-grasp", target.pre_grasp, 0xFFC800, true});
    picture.targets.push_back({hand + " grasp", target.grasp, 0x00B400, false});
  }
  return picture;
}

// The two pictures: the last frame's affordances by label; the robot carrying out the plan.
void render(Seen& seen, const Options& o, const rp::ReachPlanner& planner, spdlog::logger& log) {
  std::lock_guard<std::mutex> lock(seen.mutex);
  if (!seen.cloud || !seen.X_WC) {
    log.warn("no cloud with a camera pose arrived: no pictures");
    return;
  }
  afford::cloud::CloudMessage message;
  afford::dds::to_cloud_message(*seen.cloud, message);
  const afford::cloud::Cloud cloud = afford::cloud::decode(message);
  std::vector<viz::DrawnAffordance> drawn;
  try {
    drawn = viz::from_msg(seen.affordances);
  } catch (const afford::InvalidInput& e) {
    log.warn("the affordances cannot be drawn: {}", e.what());
  }
  const std::string result = seen.plan ? rp::to_string(rp::PlanStatus(seen.plan->status())) : "no plan";
  const bool planned = seen.plan && seen.plan->status() == 0 && seen.outcome;
  std::filesystem::create_directories(o.out);

  viz::AffordancePicture affordances;
  affordances.title = input_name(o) + "  |  the last frame's affordances  |  task " + o.task;
  affordances.top_label = o.task;
  if (planned) {
    for (const auto& target : seen.outcome->selection.targets) affordances.ringed.push_back(target.grasp);
  }
  const std::string scene_png = o.out + "/scene_affordances.png";
  viz::render_affordances_png(cloud, *seen.X_WC, drawn, affordances, scene_png);
  std::printf(
      "picture:            %s (the last frame's affordances, one colour per label, brighter = more "
      "certain%s)\n",
      scene_png.c_str(), planned ? "; the chosen target ringed" : "");
  if (!planned) return;
  const std::string plan_png = o.out + "/plan.png";
  viz::render_plan_png(cloud, *seen.X_WC, plan_picture(seen, o, planner, result), plan_png);
  std::printf(
      "picture:            %s (the robot at its stance carrying out the plan, seen from the camera and from "
      "above; the legend names the rest)\n",
      plan_png.c_str());
}

void add_options(afford::cli::App& app, Options& o, afford::scene_source::FileOptions& file_options) {
  o.source.rate_hz = 10.0;
  app.add_option("--scene", o.source.scene,
                 "built-in synthetic scene: table, staircase, ladder, valve, wall, clutter (valve)");
  app.add_option("--input", o.source.inputs,
                 "PCD/PLY/depth files or directories instead of a synthetic scene");
  app.add_option("--camera-position", o.source.camera_position, "synthetic camera position [m]")->expected(3);
  app.add_option("--camera-target", o.source.camera_target, "synthetic camera look-at target [m]")
      ->expected(3);
  afford::scene_source::add_file_options(app, o.source, file_options);
  app.add_option("--rate", o.source.rate_hz, "frames per second (10)");
  app.add_flag("--no-source", o.no_source, "no scene_source: clouds come from another publisher");
  app.add_flag(
      "--observe", o.observe,
      "run no node: send the task to, and summarize, a pipeline running as one process per component");
  app.add_flag("--serve", o.serve,
               "send no task: serve the tasks other nodes publish on /afford/task until --seconds or Ctrl-C")
      ->excludes("--observe");
  app.add_flag(
      "--stay", o.stay,
      "once the task is answered, keep every node running (for observers that join late) until --seconds "
      "or SIGTERM/Ctrl-C; the exit status is still the task's");
  app.add_flag(
      "--execute", o.execute,
      "execute the plan on a simulated joint_trajectory_controller in this process (afford_sim_controller, "
      "its FollowJointTrajectory action and /joint_states), then ask the task again: the second plan starts "
      "where the first left the robot");
  app.add_option("--task", o.task, "affordance label of the task (Bi-Tn: turn with both hands)");
  app.add_option("--task-id", o.task_id,
                 "request id of the task (default pipeline-<task>; unique per request)");
  app.add_option("--end-effector", o.end_effectors, "end effectors to use (repeatable; default any)");
  app.add_option("--region", o.region, "region of interest x0 y0 z0 x1 y1 z1 [m], world frame")->expected(6);
  app.add_option(
         "--base-pose", o.base_pose_text,
         "X_WB as x y z qx qy qz qw, or x y yaw (yaw in degrees, on the floor), or auto: stand where the "
         "stability maps best reach the task's candidates, clear of what the camera sees (default 0.45 0 0 "
         "0 0 0 1; with --input auto)")
      ->expected(1, 7);
  app.add_option(
      "--scenario", o.scenario,
      "a planning scenario of afford_eval planning: its scene, task, region and stance, each unless given "
      "(valve_turn, ladder_rung, box_lift, wall_lean, handrail)");
  app.add_option("--left-hand-map", o.left_map, "left hand stability map (required unless --observe)");
  app.add_option("--right-hand-map", o.right_map, "right hand stability map (required unless --observe)");
  app.add_option("--grasp-model", o.grasp_model, "learned grasp model (afford_demonstration_learning train)");
  app.add_option(
      "--action-radius", o.action_radius,
      "with a base pose given (not auto): the hierarchy samples at full resolution only this far from the "
      "base, its reach plus a walking radius [m] (2.5; 0: everywhere)");
  app.add_option("--task-delay", o.task_delay,
                 "send the task this long after the first reachable hypotheses [s] (4)");
  app.add_option("--seconds", o.seconds, "give up after this long [s] (90)");
  app.add_option("--task-timeout", o.task_timeout,
                 "execution planning waits this long for a reachable hypothesis that fits the task [s] (20)");
  app.add_option(
      "--scene-wait", o.scene_wait,
      "a reach request waits this long for the planner's first primitives [s] (3); it ends when they arrive");
  app.add_option(
      "--handshake-wait", o.handshake_wait,
      "secured (--transport secure): a node whose handshakes with the nodes started before it have not "
      "completed after this long is started again with a new participant, up to 3 times [s] (20)");
  app.add_option("--planner", o.planner, "OMPL planner (default RRTConnect)");
  app.add_option("--planning-time", o.planning_time, "planning budget [s] (default 1)");
  app.add_option("--out", o.out, "directory of the pictures (build/run)");
  o.source.scene = "valve";
}

// A scenario gives the scene, task, stance and region that the options do not; the base pose is
// parsed or left to the stance search; a task no component produces is refused now, not after
// the whole run; pictures of an earlier run are removed (they would pass for this run's).
void resolve_options(const afford::cli::App& app, Options& o, spdlog::logger& log) {
  std::optional<afford::pipeline::Scenario> scenario;
  if (!o.scenario.empty()) {
    scenario = afford::pipeline::builtin_scenario(o.scenario);
    if (app.count("--scene") == 0) o.source.scene = scenario->scene;
    if (app.count("--task") == 0) o.task = scenario->task.label;
    if (app.count("--region") == 0 && scenario->task.use_region) {
      const auto &lo = scenario->task.region_min, &hi = scenario->task.region_max;
      o.region = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
    }
    log.info("scenario {}: scene {}, task {}{}", o.scenario, o.source.scene, o.task,
             app.count("--base-pose") ? "" : ", its stance");
  }
  // On files the world's origin is below the camera (a configured pose or VIEWPOINT aside, where
  // it is the user's): the robot stands there unless told otherwise.
  if (o.base_pose_text.size() == 1 && o.base_pose_text[0] == "auto") {
    o.auto_stance = true;
  } else if (!o.base_pose_text.empty()) {
    o.base_pose = parse_base_pose(o.base_pose_text);
  } else if (scenario) {
    const auto& p = scenario->X_WB;
    o.base_pose = {p.translation().x(), p.translation().y(), p.translation().z(), p.rotation().x(),
                   p.rotation().y(),    p.rotation().z(),    p.rotation().w()};
  } else if (!o.source.inputs.empty() && !o.no_source) {
    o.auto_stance = true;  // a file's world has no robot in it: find where it stands
  }
  if (o.auto_stance) {
    afford::require_input(!o.serve && !o.observe,
                          "--base-pose auto needs the task of this run (not --serve or --observe)");
    // Until the stance is chosen the robot waits at the origin, below an estimated camera.
    o.base_pose = {0, 0, 0, 0, 0, 0, 1};
  }
  if (!o.serve) {
    const auto labels = afford::affordance_hierarchy::Hierarchy::paper().labels();
    if (std::find(labels.begin(), labels.end(), o.task) == labels.end()) {
      std::string known;
      for (const auto& l : labels) known += (known.empty() ? "" : ", ") + l;
      throw afford::InvalidInput("--task '" + afford::printable(o.task, 40) +
                                 "' is no affordance label of the hierarchy; known labels: " + known);
    }
    for (const char* name : {"scene_affordances.png", "plan.png"}) {
      std::error_code ec;
      if (std::filesystem::remove(std::filesystem::path(o.out) / name, ec))
        log.info("removed the earlier {}/{}", o.out, name);
    }
  }
  afford::require_input(
      o.observe || (!o.left_map.empty() && !o.right_map.empty()),
      "--left-hand-map and --right-hand-map are required (build them with afford_reachability "
      "build-map)");
}

// The observer: the task client and the summary's eyes, a Node (with a node() like the
// components', so that it starts as they do).
struct Observer {
  afford::dds::Node n;
  explicit Observer(const afford::dds::NodeOptions& options) : n("pipeline", options) {}
  afford::dds::Node& node() { return n; }
};

// Every node in this process, in pipeline order (none with --observe), each on a thread of its own.
class Nodes {
 public:
  Nodes(const Options& o, const afford::dds::NodeOptions& node, spdlog::logger& log)
      : o_(o), node_(node), log_(log) {
    if (o.execute) planner_params.controller_action = controller_params_.action;
    planner_params.base_pose = o.base_pose;
    if (!o.planner.empty()) planner_params.planner.planner = o.planner;
    if (o.planning_time > 0) planner_params.planner.planning_time = o.planning_time;
    planner_params.scene_wait = o.scene_wait;
  }
  ~Nodes() { stop(); }

  void start_components() {
    if (!o_.no_source) start(source, "scene_source", o_.source, node_);
    start(perception, "perception", afford::perception::PerceptionParams{}, node_);
    // Where the robot stands is known (not --base-pose auto, which chooses it from the candidates
    // everywhere): affordances are computed at full resolution only around it.
    afford::affordance_hierarchy::HierarchyNodeParams hierarchy_params;
    if (!o_.auto_stance) {
      hierarchy_params.extraction.action_radius = o_.action_radius;
      hierarchy_params.base_pose = o_.base_pose;
    }
    start(hierarchy, "affordance_hierarchy", hierarchy_params, node_);
    start(fusion, "hypothesis_fusion", afford::hypothesis_fusion::FusionNodeParams{}, node_);
    if (!o_.grasp_model.empty()) {
      afford::demonstration_learning::LearnedGraspParams lp;
      lp.model = o_.grasp_model;
      start(learned, "demonstration_learning", lp, node_);
    }
    afford::reachability::ReachabilityNodeParams rp_params;
    rp_params.base_pose = o_.base_pose;
    rp_params.left_hand.map = o_.left_map;
    rp_params.right_hand.map = o_.right_map;
    start(reachability, "reachability", rp_params, node_);
    if (o_.execute) {
      // The robot stands where plans start without a joint state.
      controller_params_.initial_joints = planner_params.planner.ready_joints;
      controller_params_.initial_positions = planner_params.planner.ready_positions;
      start(controller, "sim_controller", controller_params_, node_);
    }
    start(planner, "reach_planner", planner_params, node_);
    ep::ExecutionPlanningNodeParams ep_params;
    ep_params.base_pose = o_.base_pose;
    ep_params.task_timeout = o_.task_timeout;
    start(executive, "execution_planning", ep_params, node_);
  }

  // Under DDS Security the participants of this process start one at a time, each once it and
  // every one started before it have authenticated each other. Fast DDS 2.9.1 leaves the odd
  // pair of secured participants that start together without a completed handshake for good
  // (seen in about 1 run in 5: both sides discovered, neither authorized, no refusal), and then
  // one topic between them stays silent. A node whose handshakes are not all done within
  // --handshake-wait is made again: a new participant is a new handshake.
  template <class Component, class... Args>
  void start(std::optional<Component>& component, const std::string& name, Args&&... args) {
    for (int attempt = 1;; ++attempt) {
      component.emplace(args...);
      afford::dds::Participant& p = component->node().participant();
      if (!p.secure()) break;
      const std::string missing = handshakes_missing(p, name);
      if (missing.empty()) break;
      if (attempt == 3) {
        log_.warn("no completed handshake between {} after {} attempts; going on", missing, attempt);
        break;
      }
      log_.warn("no completed handshake between {} within {:.0f} s: starting {} again with a new participant",
                missing, o_.handshake_wait, name);
      component.reset();
    }
    started_participants_.push_back(&component->node().participant());
    started_names_.push_back(name);
  }

  // The in-process nodes, for the connectivity lines of the progress log.
  std::vector<afford::dds::Node*> nodes() {
    std::vector<afford::dds::Node*> out;
    const auto add = [&](auto& component) {
      if (component) out.push_back(&component->node());
    };
    add(source), add(perception), add(hierarchy), add(fusion), add(learned), add(reachability),
        add(controller), add(planner), add(executive);
    return out;
  }

  void run_all() {
    if (source) {
      threads_.emplace_back([&] {
        if (source->run() == 0 && !afford::dds::shutdown_requested()) source_gave_up = true;
      });
    }
    const auto run = [&](auto& component) {
      if (component) threads_.emplace_back([&component] { component->run(); });
    };
    run(perception), run(hierarchy), run(fusion), run(learned), run(reachability), run(planner),
        run(executive), run(controller);
  }

  void stop() {
    afford::dds::request_shutdown();
    for (auto& t : threads_) t.join();
    threads_.clear();
  }

  std::optional<afford::scene_source::SceneSourceNode> source;
  std::optional<afford::perception::PerceptionNode> perception;
  std::optional<afford::affordance_hierarchy::HierarchyNode> hierarchy;
  std::optional<afford::hypothesis_fusion::FusionNode> fusion;
  std::optional<afford::demonstration_learning::LearnedGraspNode> learned;
  std::optional<afford::reachability::ReachabilityNode> reachability;
  std::optional<rp::ReachPlannerNode> planner;
  std::optional<ep::ExecutionPlanningNode> executive;
  std::optional<afford::sim_controller::SimControllerNode> controller;
  rp::ReachPlannerNodeParams planner_params;
  std::atomic<bool> source_gave_up{false};

 private:
  // "" once `p` and every participant started before it have authenticated each other, else
  // after --handshake-wait the pairs that have not.
  std::string handshakes_missing(afford::dds::Participant& p, const std::string& name) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(o_.handshake_wait);
    std::vector<std::string> missing;
    do {
      missing.clear();
      for (std::size_t i = 0; i < started_participants_.size(); ++i) {
        const auto* q = started_participants_[i];
        if (!p.authenticated(*q) || !q->authenticated(p)) missing.push_back(started_names_[i]);
      }
      if (missing.empty()) return std::string();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (Clock::now() < deadline);
    std::string out = name + " and ";
    for (std::size_t i = 0; i < missing.size(); ++i) out += (i ? ", " : "") + missing[i];
    return out;
  }

  const Options& o_;
  const afford::dds::NodeOptions& node_;
  spdlog::logger& log_;
  afford::sim_controller::SimControllerParams controller_params_;
  std::vector<afford::dds::Participant*> started_participants_;
  std::vector<std::string> started_names_;
  std::vector<std::thread> threads_;
};

// Fused hypotheses that afford `task`, each sample a place a stance may serve, most certain first.
std::vector<afford::reachability::Candidate> task_candidates(const afford_msgs::msg::HypothesisArray& m,
                                                             const std::string& task,
                                                             std::set<std::string>& labels_fused) {
  std::vector<std::pair<double, afford::reachability::Candidate>> found;
  for (const auto& h : m.hypotheses()) {
    for (const auto& b : h.affordances()) {
      labels_fused.insert(b.label());
      if (b.label() != task) continue;
      try {
        afford::reachability::Candidate c = afford::reachability::candidate_of(afford::dds::from_msg(h));
        c.label = task;
        if (c.samples.empty()) {
          found.emplace_back(b.certainty() * b.existence(), std::move(c));
          continue;
        }
        for (std::size_t k = 0; k < c.samples.size(); ++k) {
          afford::reachability::Candidate place{c.id, std::move(c.samples[k]), c.primitive, c.label};
          found.emplace_back(h.samples()[k].certainty() * b.existence(), std::move(place));
        }
      } catch (const afford::InvalidInput&) {
        // reachability reports bad hypotheses; the stance search skips them
      }
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<afford::reachability::Candidate> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

// One run: the nodes, the observer's readers and the task client, from the first frame to the
// task's answer (or --seconds).
class PipelineRun {
 public:
  PipelineRun(Options& o, const afford::dds::NodeOptions& node, spdlog::logger& log)
      : o_(o),
        log_(log),
        nodes_(o, node, log),
        kinematics_(afford::robot::RobotModel::from_urdf_file(afford::robot::default_robot_path()),
                    nodes_.planner_params.planner),  // the planner's model, for the hands' paths
        first_task_id_(o.task_id.empty() ? "pipeline-" + o.task : o.task_id),
        task_id_(first_task_id_) {
    if (!o.observe) nodes_.start_components();
    if (nodes_.executive) {
      nodes_.executive->on_outcome([this](const ep::TaskOutcome& outcome) {
        std::lock_guard<std::mutex> lock(seen_.mutex);
        seen_.outcome = outcome;
      });
    }
    nodes_.start(observer_slot_, "the observer", [&] {
      auto n = node;
      n.status_period = 0.0;
      return n;
    }());
    open_topics(observer_slot_->node());
  }

  // Until the task is answered, the run gives up, --seconds pass or a signal.
  void run() {
    nodes_.run_all();
    started_ = Clock::now();
    log_.info("waiting for reachable hypotheses (fusion and reachability warming up)");
    while (!afford::dds::shutdown_requested() && elapsed() < o_.seconds && !answered_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (inputs_failed()) break;
      std::unique_lock<std::mutex> lock(seen_.mutex);
      if (o_.auto_stance && !stance_chosen_) {
        if (!choose_stance(lock)) break;
        continue;
      }
      if (first_reachable_ < 0 && seen_.reachable_arrays > reachable_before_stance_)
        first_reachable_ = elapsed();
      send_task();
      answered_ = seen_.plan.has_value() && (seen_.outcome.has_value() || o_.observe);
      if (!execution_ended()) continue;
      next_stance_after_failure();
      log_progress();
    }
    if (o_.stay && answered_ && gave_up_.empty()) {
      log_.info("task answered after {:.1f} s (plan status {}); staying up until {:.0f} s or a signal",
                elapsed(), seen_.plan->status(), o_.seconds);
      while (!afford::dds::shutdown_requested() && elapsed() < o_.seconds) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    nodes_.stop();
  }

  // The summary, the pictures and the exit status. Leaves without destroying the participants:
  // tearing down the nine in-process participants deadlocked once in Fast DDS 2.9 (a writer's
  // destructor waiting for its event thread, which was blocked delivering a liveliness assertion
  // intra-process). Everything is written.
  [[noreturn]] void finish() {
    if (seen_.executed) {  // the summary and pictures are the first plan's; the second is its sequel
      seen_.again = std::move(seen_.plan);
      seen_.plan = seen_.executed;
    }
    if (!gave_up_.empty()) {
      log_.error("stopped after {:.0f} s: {}", elapsed(), gave_up_);
      std::fflush(stdout);
      std::fflush(stderr);
      std::_Exit(3);
    }
    if (o_.serve) {
      log_.info("served for {:.0f} s", elapsed());
    } else {
      print_summary(seen_, o_);
      try {
        render(seen_, o_, kinematics_, log_);
      } catch (const afford::InvalidInput& e) {
        // A cloud that cannot be drawn from its camera (not organized) or an unwritable folder
        // costs the pictures, not the run's result.
        log_.warn("no pictures: {}", e.what());
      }
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const bool executed =
        !o_.execute ||
        (seen_.plan && seen_.plan->execution() == afford_msgs::msg::ReachPlan_Constants::EXECUTION_SUCCEEDED);
    std::_Exit(o_.serve || (seen_.plan && seen_.plan->status() == 0 && executed) ? 0 : 3);
  }

 private:
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  template <class Field>
  auto keep(Field& field) {
    return [this, &field](auto& m, const auto&) {
      std::lock_guard<std::mutex> lock(seen_.mutex);
      field = m;
    };
  }

  void open_topics(afford::dds::Node& observer) {
    auto& participant = observer.participant();
    const auto errors = observer.error_handler();
    namespace ports = afford::dds::ports;
    clouds_.emplace(participant, ports::kCameraPoints, keep(seen_.cloud), errors);
    camera_.emplace(
        participant, ports::kCameraPose,
        [this](geometry_msgs::msg::PoseStamped& m, const auto&) {
          std::lock_guard<std::mutex> lock(seen_.mutex);
          seen_.X_WC = afford::dds::from_msg(m.pose());
        },
        errors);
    primitives_.emplace(participant, ports::kPrimitives, keep(seen_.primitives), errors);
    affordances_.emplace(participant, ports::kAffordances, keep(seen_.affordances), errors);
    hypotheses_.emplace(
        participant, ports::kHypotheses,
        [this](afford_msgs::msg::HypothesisArray& m, const auto&) {
          std::lock_guard<std::mutex> lock(seen_.mutex);
          seen_.hypotheses = m.hypotheses().size();
          ++seen_.hypothesis_arrays;
          if (o_.auto_stance && !stance_chosen_)
            seen_.task_candidates = task_candidates(m, o_.task, seen_.labels_fused);
        },
        errors);
    reachable_.emplace(
        participant, ports::kReachable,
        [this](afford_msgs::msg::HypothesisArray& m, const auto&) {
          std::lock_guard<std::mutex> lock(seen_.mutex);
          seen_.reachable = m.hypotheses().size();
          seen_.hotspots = std::count_if(m.hypotheses().begin(), m.hypotheses().end(),
                                         [](const auto& h) { return h.hotspot(); });
          ++seen_.reachable_arrays;
        },
        errors);
    plans_.emplace(
        participant, ports::kReachPlan,
        [this](afford_msgs::msg::ReachPlan& m, const auto&) {
          std::lock_guard<std::mutex> lock(seen_.mutex);
          // The task's final answer: the plan of an attempt ("<id>#k"), or the task's answer ("<id>").
          // The answer repeats its successful attempt's plan as it was when planned, while the
          // attempt's own samples (the reach planner's) carry its execution as it goes on; the two
          // come from different writers, so an answer resent late over UDP can arrive after the
          // attempt's "executed". It then must not replace the attempt, whose execution is newer.
          const bool attempt = m.request_id().rfind(task_id_ + "#", 0) == 0 && m.status() == 0;
          const bool holding_attempt =
              seen_.plan && seen_.plan->request_id() != task_id_ && seen_.plan->status() == 0;
          if (attempt || (m.request_id() == task_id_ && !holding_attempt)) seen_.plan = m;
        },
        errors);
    tasks_.emplace(participant, ports::kTask);
    if (o_.execute)
      joint_states_.emplace(participant, "/joint_states", "sensor_stream", keep(seen_.joint_state), errors);
    if (o_.auto_stance) base_pose_writer_.emplace(participant, ports::kBasePose);
  }

  // Files that cannot be read, or that give no world frame, end the run at once.
  bool inputs_failed() {
    if (nodes_.source_gave_up) {
      gave_up_ = "none of the inputs could be read (see the errors above)";
      return true;
    }
    auto& source = nodes_.source;
    if (source && !o_.source.inputs.empty() && source->node().counter("camera_poses_published") == 0 &&
        source->node().counter("frames_without_pose") >= source->frame_source().items().size()) {
      gave_up_ = "no input has a camera pose (see the warnings above): give --camera-pose x y z qx qy qz qw";
      return true;
    }
    return false;
  }

  // The points the camera sees, in the world frame (every 4th), as the stance search's obstacles.
  static std::vector<Eigen::Vector3d> world_points(sensor_msgs::msg::PointCloud2& cloud_message,
                                                   const afford::geometry::Pose3& X_WC) {
    std::vector<Eigen::Vector3d> obstacles;
    afford::cloud::CloudMessage message;
    afford::dds::to_cloud_message(cloud_message, message);
    const afford::cloud::Cloud cloud = afford::cloud::decode(message);
    for (std::size_t i = 0; i < cloud.points.size(); i += 4) {
      const auto& q = cloud.points[i];
      if (std::isfinite(q.z)) obstacles.push_back(X_WC * Eigen::Vector3d(q.x, q.y, q.z));
    }
    return obstacles;
  }

  // --base-pose auto: once fusion has gathered a few frames, where to stand for the task's
  // candidates, published on /afford/robot/base_pose. False when there is none (gave_up_ says
  // why); `lock` (seen_.mutex) is released during the search and held again on return.
  bool choose_stance(std::unique_lock<std::mutex>& lock) {
    if (seen_.hypothesis_arrays == 0) return true;
    if (!first_hypotheses_) first_hypotheses_ = elapsed();
    if (elapsed() - *first_hypotheses_ < o_.task_delay) return true;
    if (seen_.task_candidates.empty()) {
      if (elapsed() - *first_hypotheses_ < o_.task_delay + 10.0) return true;
      std::string labels;
      for (const auto& l : seen_.labels_fused) labels += (labels.empty() ? "" : ", ") + l;
      gave_up_ = "no fused hypothesis affords '" + o_.task +
                 "' (the scene affords: " + (labels.empty() ? "nothing" : labels) + ")";
      return false;
    }
    const auto candidates = seen_.task_candidates;
    auto cloud_message = seen_.cloud;
    const auto X_WC = seen_.X_WC;
    lock.unlock();  // the search takes a second or two; the readers go on meanwhile
    const std::vector<Eigen::Vector3d> obstacles =
        cloud_message && X_WC ? world_points(*cloud_message, *X_WC) : std::vector<Eigen::Vector3d>{};
    log_.info("choosing where to stand for {} among {} candidate(s) ...", o_.task, candidates.size());
    if (!stance_scorer_) {  // loaded once, for every stance tried
      const auto load = [](const std::string& path) {
        return std::make_shared<const afford::reachability::StabilityMap>(
            afford::reachability::StabilityMap::load(path));
      };
      stance_scorer_.emplace(
          std::vector<afford::reachability::EndEffectorMap>{{"left_hand", load(o_.left_map), {"*"}},
                                                            {"right_hand", load(o_.right_map), {"*"}}},
          afford::reachability::ReachabilityParams{});
    }
    // The footprint: the body, and each hand where the reach starts from (the planner's start
    // configuration), so that no stance begins with a hand inside the table.
    afford::reachability::StanceSearch search;
    search.excluded = stances_tried_;
    std::optional<afford::reachability::SeenFrom> seen_from;
    if (X_WC) seen_from.emplace(obstacles, *X_WC);
    search.seen_from = seen_from ? &*seen_from : nullptr;
    for (const char* hand : {"left_hand", "right_hand"}) {
      const Eigen::Vector3d p =
          kinematics_.tool_pose(hand, kinematics_.current_configuration(), Eigen::Isometry3d::Identity())
              .translation();
      search.footprint.emplace_back(p.x(), p.y(), 0.2);  // the hand and the planner's clearance around it
    }
    const afford::reachability::Stance stance =
        afford::reachability::choose_stance(*stance_scorer_, candidates, obstacles, search);
    if (stance.reachable == 0) {
      lock.lock();
      gave_up_ = "no base pose on the floor near the " + std::to_string(candidates.size()) + " '" + o_.task +
                 "' candidate(s) reaches one (" + stance.describe() + ")";
      return false;
    }
    const auto& t = stance.X_WB.translation();
    const auto& q = stance.X_WB.rotation();
    o_.base_pose = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
    geometry_msgs::msg::PoseStamped pose;
    pose.header().frame_id("world");
    afford::dds::set_stamp(pose.header().stamp(), std::chrono::system_clock::now());
    afford::dds::to_msg(stance.X_WB, pose.pose());
    base_pose_writer_->write(pose);
    log_.info("stance for {}: {}; --base-pose {:.3f} {:.3f} 0 0 0 {:.4f} {:.4f} repeats it", o_.task,
              stance.describe(), t.x(), t.y(), q.z(), q.w());
    stance_chosen_ = true;
    lock.lock();
    reachable_before_stance_ = seen_.reachable_arrays;
    return true;
  }

  afford_msgs::msg::TaskRequest task_request() const {
    afford_msgs::msg::TaskRequest task;
    task.header().frame_id("world");
    afford::dds::set_stamp(task.header().stamp(), std::chrono::system_clock::now());
    task.request_id(task_id_);
    task.affordance_label(o_.task);
    task.end_effectors(o_.end_effectors);
    if (o_.region.size() == 6) {
      task.use_region(true);
      task.region_min().x(o_.region[0]), task.region_min().y(o_.region[1]), task.region_min().z(o_.region[2]);
      task.region_max().x(o_.region[3]), task.region_max().y(o_.region[4]), task.region_max().z(o_.region[5]);
    }
    return task;
  }

  // The task goes out once execution planning's task reader and a plan writer have matched:
  // /afford/task is volatile, so a request written before discovery completes reaches no one. For
  // the same reason an unanswered task is written again, under the same id, every kResendPeriod
  // seconds; execution planning takes a repeat of a task it holds pending for the same task.
  void send_task() {
    constexpr double kResendPeriod = 10.0;
    constexpr int kMaxResends = 5;
    const bool matched = tasks_->matched_readers() > 0 && plans_->matched_writers() > 0;
    if (!sent_ && !o_.serve && first_reachable_ >= 0 && !matched && elapsed() - last_progress_ >= 5.0) {
      log_.info(
          "waiting for execution planning to match /afford/task ({} reader(s) matched) and the reach planner "
          "/afford/reach_plan ({} writer(s) matched)",
          tasks_->matched_readers(), plans_->matched_writers());
    }
    if (!sent_ && !o_.serve && first_reachable_ >= 0 && matched &&
        elapsed() - first_reachable_ >= o_.task_delay) {
      task_sent_ = task_request();
      tasks_->write(task_sent_);
      sent_ = true;
      sent_at_ = elapsed();
      resends_ = 0;
      log_.info("task '{}' sent: {} ({} fused hypotheses, {} reachable)", task_id_, o_.task, seen_.hypotheses,
                seen_.reachable);
    } else if (sent_ && !seen_.plan && !seen_.outcome && resends_ < kMaxResends &&
               elapsed() - sent_at_ >= kResendPeriod) {
      tasks_->write(task_sent_);
      sent_at_ = elapsed();
      ++resends_;
      log_.info("task '{}' unanswered after {:.0f} s: sent again ({} of {}; {} task reader(s) matched)",
                task_id_, kResendPeriod, resends_, kMaxResends, tasks_->matched_readers());
    }
  }

  // --execute: a successful plan is answered once its execution has ended; the first one
  // executed, the task is asked again from where the robot now stands. False while the
  // controller's joint state does not yet hold the plan's end.
  bool execution_ended() {
    if (!answered_ || !o_.execute || seen_.plan->status() != 0) return true;
    answered_ = seen_.plan->execution() != afford_msgs::msg::ReachPlan_Constants::EXECUTION_SENT;
    if (!answered_ || seen_.executed ||
        seen_.plan->execution() != afford_msgs::msg::ReachPlan_Constants::EXECUTION_SUCCEEDED) {
      return true;
    }
    // The controller's last state, once it holds the plan's end (it publishes at 100 Hz).
    const auto& t = seen_.plan->trajectory();
    if (!seen_.joint_state || largest_difference(t, t.points().back(), by_name(*seen_.joint_state)) > 1e-6) {
      answered_ = false;
      return false;
    }
    seen_.executed = seen_.plan;
    seen_.joints_after_first = by_name(*seen_.joint_state);
    log_.info("plan '{}' executed in {:.2f} s; asking for '{}' again from where the robot stands",
              seen_.plan->request_id(), seen_.plan->execution_time(), o_.task);
    seen_.plan.reset();
    seen_.outcome.reset();
    answered_ = sent_ = false;
    task_id_ = first_task_id_ + "-again";
    first_reachable_ = elapsed() - o_.task_delay;  // fusion has converged: send it at once
    return true;
  }

  // A stance from which every attempt failed (the maps are coarser than inverse kinematics and
  // collision checks): the next best stance, away from those tried.
  void next_stance_after_failure() {
    constexpr std::size_t kMaxStances = 2;  // further stances after the first
    if (!answered_ || !o_.auto_stance || seen_.plan->status() == 0 || stances_tried_.size() >= kMaxStances)
      return;
    stances_tried_.emplace_back(o_.base_pose[0], o_.base_pose[1]);
    log_.warn("the task failed from stance {} ({}); trying stance {} of at most {}", stances_tried_.size(),
              seen_.plan->reason(), stances_tried_.size() + 1, kMaxStances + 1);
    seen_.plan.reset();
    seen_.outcome.reset();
    answered_ = sent_ = false;
    stance_chosen_ = false;
    first_reachable_ = -1.0;
    task_id_ = first_task_id_ + "-stance" + std::to_string(stances_tried_.size() + 1);
  }

  // Every 5 s what has arrived; every 30 s without an answer how each participant is connected,
  // which names the pair that never matched when data stops at one stage.
  void log_progress() {
    if (elapsed() - last_progress_ < 5.0) return;
    last_progress_ = elapsed();
    if (!answered_ && static_cast<int>(last_progress_) / 5 % 6 == 0) {
      for (afford::dds::Node* n : nodes_.nodes()) log_.info("  {}", n->connectivity());
      log_.info("  {}", observer_slot_->node().connectivity());
    }
    log_.info("{:.0f} s: {} primitives, {} affordances, {} hypotheses, {} reachable{}", elapsed(),
              seen_.primitives.primitives().size(), seen_.affordances.affordances().size(), seen_.hypotheses,
              seen_.reachable, sent_ ? ", task sent, waiting for the plan" : "");
  }

  Options& o_;
  spdlog::logger& log_;
  Nodes nodes_;
  const rp::ReachPlanner kinematics_;
  Seen seen_;
  std::optional<Observer> observer_slot_;
  std::optional<afford::dds::Reader<sensor_msgs::msg::PointCloud2PubSubType>> clouds_;
  std::optional<afford::dds::Reader<geometry_msgs::msg::PoseStampedPubSubType>> camera_;
  std::optional<afford::dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType>> primitives_;
  std::optional<afford::dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType>> affordances_;
  std::optional<afford::dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType>> hypotheses_, reachable_;
  std::optional<afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType>> plans_;
  std::optional<afford::dds::Writer<afford_msgs::msg::TaskRequestPubSubType>> tasks_;
  std::optional<afford::dds::Reader<sensor_msgs::msg::JointStatePubSubType>> joint_states_;
  std::optional<afford::dds::Writer<geometry_msgs::msg::PoseStampedPubSubType>> base_pose_writer_;

  // The request id; with --base-pose auto each further stance tried sends the task anew as
  // <id>-stance<k> (a request id answers once).
  const std::string first_task_id_;
  std::string task_id_;
  Clock::time_point started_ = Clock::now();  // of run()
  std::atomic<bool> stance_chosen_{false};
  double first_reachable_ = -1.0;  // when the first reachable hypotheses arrived [s]; < 0: not yet
  bool sent_ = false, answered_ = false;
  double last_progress_ = 0.0, sent_at_ = 0.0;
  int resends_ = 0;
  afford_msgs::msg::TaskRequest task_sent_;
  std::string gave_up_;  // why the run cannot produce a plan, when it cannot
  std::optional<double> first_hypotheses_;
  std::size_t reachable_before_stance_ = 0;  // reachable arrays scored from the stance before it
  std::vector<Eigen::Vector2d> stances_tried_;
  std::optional<afford::reachability::ReachabilityScorer> stance_scorer_;  // --base-pose auto
};

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_pipeline: the whole pipeline in one process — scene_source, perception, affordance_hierarchy, "
      "hypothesis_fusion, demonstration_learning (with --grasp-model), reachability, execution_planning and "
      "reach_planner — then one task, a summary and two pictures.\n"
      "Examples:\n"
      "  afford_pipeline --scene valve --task Bi-Tn --left-hand-map build/maps/left_hand.map "
      "--right-hand-map "
      "build/maps/right_hand.map\n"
      "  afford_pipeline --input scan.pcd --task G-Pr ...   (camera pose estimated, the robot stands where "
      "it reaches)\n"
      "  afford_pipeline --input depth.png --fx 535.4 --fy 539.2 --cx 320.1 --cy 247.6 --depth-scale 0.0002 "
      "--task G-Pr ...\n"
      "  afford_pipeline --no-source --task Sp ...   (clouds from another publisher of "
      "/afford/camera/points)"};
  afford::dds::CommonOptions common;
  afford::dds::add_common_options(app, common);
  Options o;
  afford::scene_source::FileOptions file_options;
  add_options(app, o, file_options);
  return afford::dds::run_main(app, common, "pipeline", argc, argv, [&]() -> int {
    auto log = afford::log::get("pipeline");
    afford::scene_source::apply_file_options(file_options, o.source);
    resolve_options(app, o, *log);
    // No intra-process delivery between the nodes: in Fast DDS 2.9.1 it deadlocks the writer
    // liveliness protocol of two participants of one process (each participant's event thread,
    // asserting liveliness, holds its WLP lock while delivering to the other's WLP reader, whose
    // listener waits for the other's WLP lock; seen on a loaded machine in 1 of 4 runs of
    // Interop.Ros2PeerOnCycloneDds, after which no sample reached any node).
    common.node.participant.intraprocess = false;
    // Made once and never destroyed: finish() leaves without tearing the participants down.
    auto* run = new PipelineRun(o, common.node, *log);
    run->run();
    run->finish();
  });
}
