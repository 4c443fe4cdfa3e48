// The reach planner: from end-effector targets to a collision-free joint trajectory.
//
// The robot stands at its base pose X_WB with the stance of the stability maps (B on the ground
// midway between the soles; legs and pelvis fixed, as in reachability's reference pose). A
// request's end effectors choose the planned joints: one hand plans the torso and that arm (the
// chain pelvis -> tool), two hands plan the torso and both arms jointly.
//
// 1. Goals: KDL numerical inverse kinematics (Levenberg-Marquardt, then damped least squares
//    kept inside the joint limits) for the pre-grasp pose from
//    several seeds — the start first, then seeded random configurations — then for the grasp
//    from the pre-grasp solution. The affordance's free rotation (reachability's Omega, eq. 12:
//    about z for contacts, about x for grasps) is searched too, least rotation first. Bimanual:
//    the torso is drawn (the start's first), then each arm solves from the torso. Goals must be
//    collision-free.
// 2. Transit: OMPL in joint space from the start to any goal (ompl::base::GoalStates), with the
//    chosen geometric planner (RRTConnect by default), then OMPL's path simplifier.
// 3. Approach: the straight joint-space segment from the pre-grasp to the grasp configuration,
//    checked with the hand excepted from the target's primitives (collision_environment.hpp).
// 4. Dense re-check of the whole path — joint steps of at most `dense_step_angle` and link
//    displacements of at most `dense_step_distance` (bounded by sum |dq_i| * reach_i) — then
//    time parameterization under the joint velocity limits (trajectory.hpp).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "afford/reach_planner/collision_environment.hpp"
#include "afford/reach_planner/trajectory.hpp"
#include "afford/robot/joint_state.hpp"
#include "afford/robot/robot_model.hpp"

namespace afford::reach_planner {

// ReachPlan's status codes (idl/afford_msgs/msg/ReachPlan.idl).
enum class PlanStatus : std::uint8_t {
  Success = 0,
  NoHypothesis = 1,
  NotReachable = 2,
  IkFailed = 3,
  PlanningFailed = 4,
  InvalidRequest = 5,
  Timeout = 6,
};
const char* to_string(PlanStatus status);

struct EndEffectorTargets {
  std::string end_effector;  // left_hand, right_hand
  Eigen::Isometry3d X_W_pre_grasp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_W_grasp = Eigen::Isometry3d::Identity();
};

struct ReachProblem {
  std::string request_id;
  std::string affordance_label;             // chooses the free rotation searched at the goal
  std::vector<EndEffectorTargets> targets;  // one or two
  // Start: these joints at these values over the current configuration (empty: current).
  std::vector<std::string> start_joint_names;
  std::vector<double> start_positions;
  std::vector<std::uint32_t> contact_primitive_ids;
  std::string planner;         // "" = the default
  double planning_time = 0.0;  // s; 0 = the default
};

struct ReachResult {
  PlanStatus status = PlanStatus::PlanningFailed;
  std::string reason;
  std::string planner;
  double planning_time = 0.0;  // wall time of plan() [s]
  double ik_time = 0.0, transit_time = 0.0, simplify_time = 0.0;
  std::vector<std::string> joint_names;  // the planned joints
  std::vector<int> joint_indices;        // their model indices
  TimedPath trajectory;                  // over joint_names
  std::size_t approach_start = 0;        // first waypoint of the approach (the pre-grasp)
  Eigen::VectorXd start;                 // the full start configuration
  std::uint64_t collision_checks = 0;
  // The full configuration at waypoint k.
  Eigen::VectorXd configuration(std::size_t k) const;
};

struct EndEffectorChain {
  std::string name;          // e.g. left_hand
  std::string tool_link;     // e.g. l_hand_tcp
  std::string hand_link;     // the hand's first link, excepted from its target at the contact
  std::string contact_link;  // contacts (support, lean, push): the forearm may touch the surface too
  template <class V>
  void visit(V& v) {
    v("name", name, "end-effector name in requests");
    v("tool_link", tool_link, "its tool frame (z into the grasp)");
    v("hand_link", hand_link, "the hand's first link: it and the links below it may touch a grasped target");
    v("contact_link", contact_link,
      "for contact labels (z_free_labels): it and the links below it may touch the surface (a palm flat on a "
      "wall brings the forearm within a few cm of it when the wrist bends at most 0.8 rad)");
  }
};

struct ReachPlannerParams {
  std::string planner = "RRTConnect";
  // OMPL planner parameters as name=value (e.g. range=0.5); each is checked against the planner.
  std::vector<std::string> planner_parameters;
  double planning_time = 1.0;  // default budget [s], goals and transit together
  // What one request may ask for: a budget of at most this (or planning_time when larger) [s],
  // and planners of this list or `planner` (the optimizing ones plan until their budget ends).
  double max_planning_time = 10.0;
  std::vector<std::string> request_planners{"RRTConnect", "RRT", "BiTRRT", "LazyRRT",
                                            "KPIECE1",    "PRM", "LazyPRM"};
  double simplify_time = 0.015;  // at most this of it simplifying [s] (one pass at least)
  // A transit search that has not connected within this is restarted with fresh trees while the
  // budget lasts [s]; 0: one search for the whole budget. Optimizing planners are not restarted.
  double transit_slice = 0.3;
  int ik_seeds = 24;        // configurations each IK starts from (at most)
  int ik_iterations = 100;  // Levenberg-Marquardt iterations per solve
  // Solves from each seed: the bounded solver's, then KDL's (KinematicChain::solve_inverse_kinematics).
  int ik_attempts = 2;
  int orientation_samples = 16;     // of the free rotation
  int max_goals = 4;                // goal configurations handed to OMPL
  double ik_time_share = 0.5;       // IK may use at most this share of the budget
  double goal_search_time = 0.005;  // s spent looking for more goals after the first
  // Inverse kinematics gives up after this many solutions, all in collision: a target the hand
  // cannot reach without touching something costs milliseconds, not the IK budget.
  int ik_collision_limit = 48;
  double validity_resolution = 0.01;       // OMPL motion checks every this share of the space's extent
  double dense_step_angle = M_PI / 180.0;  // dense re-check: joint step [rad]
  double dense_step_distance = 0.01;       // dense re-check: link displacement [m]
  double velocity_scale = 0.5;             // share of the joint velocity and acceleration limits
  double default_velocity = 1.0;           // rad/s for joints whose URDF gives none
  // URDF has no acceleration limits: every joint gets this one [rad/s^2 or m/s^2] (scaled by
  // velocity_scale like the velocity limits).
  double max_acceleration = 3.0;
  std::string torso_link = "torso";  // bimanual: both arms solve from here
  std::vector<std::string> torso_joints{"torso_yaw", "torso_pitch"};
  std::vector<std::string> z_free_labels{"Sp", "Ln", "Ps", "Bi-Sp", "Bi-Ln", "Bi-Ps"};
  EndEffectorChain left_hand{"left_hand", "l_hand_tcp", "l_hand", "l_forearm"};
  EndEffectorChain right_hand{"right_hand", "r_hand_tcp", "r_hand", "r_forearm"};
  std::vector<const EndEffectorChain*> end_effectors() const { return {&left_hand, &right_hand}; }
  std::string left_sole = "l_sole", right_sole = "r_sole";
  // Where plans start until a joint state is given: these joints at these values over the neutral
  // configuration. The default stands with the arms lowered beside the body, clear of a table or
  // wall in front (the neutral configuration holds the forearms out at table height).
  std::vector<std::string> ready_joints = robot::ready_positions().joints;
  std::vector<double> ready_positions = robot::ready_positions().positions;
  std::uint64_t seed = 1;
  EnvironmentParams environment;

  template <class V>
  void visit(V& v) {
    v("planner", planner,
      "OMPL geometric planner: RRTConnect, RRT, RRTstar, PRM, PRMstar, LazyPRM, KPIECE1, ...");
    v("planner_parameters", planner_parameters, "OMPL planner parameters, name=value");
    v("planning_time", planning_time, "time budget of a request without its own [s]");
    v("max_planning_time", max_planning_time,
      "largest budget a request may ask for [s] (planning_time when larger)");
    v("request_planners", request_planners, "planners a request may ask for (besides planner)");
    v("simplify_time", simplify_time, "at most this long simplifying the path [s]");
    v("transit_slice", transit_slice,
      "a transit search not connected after this long restarts with fresh trees [s]; 0: never");
    v("ik_seeds", ik_seeds, "starting configurations for inverse kinematics");
    v("ik_iterations", ik_iterations, "Levenberg-Marquardt iterations per inverse kinematics solve");
    v("ik_attempts", ik_attempts,
      "inverse kinematics solves from each seed (bounded Levenberg-Marquardt, then KDL's)");
    v("orientation_samples", orientation_samples, "samples of the affordance's free rotation at the goal");
    v("max_goals", max_goals, "goal configurations handed to OMPL");
    v("ik_time_share", ik_time_share, "share of the budget inverse kinematics may use");
    v("goal_search_time", goal_search_time, "time spent looking for more goals once one is found [s]");
    v("ik_collision_limit", ik_collision_limit,
      "inverse kinematics gives up after this many solutions all in collision");
    v("validity_resolution", validity_resolution, "OMPL motion check step, share of the space's extent");
    v("dense_step_angle", dense_step_angle, "final re-check: largest joint step [rad]");
    v("dense_step_distance", dense_step_distance, "final re-check: largest link displacement [m]");
    v("velocity_scale", velocity_scale, "share of the joint velocity limits the trajectory uses");
    v("default_velocity", default_velocity, "velocity limit of joints without one [rad/s]");
    v("max_acceleration", max_acceleration, "acceleration limit of every joint (URDF gives none) [rad/s^2]");
    v("torso_link", torso_link, "link both arms solve from in bimanual requests");
    v("torso_joints", torso_joints, "joints between the pelvis and torso_link");
    v("z_free_labels", z_free_labels, "labels free to turn about the end effector's z (else x)");
    v("left_hand", left_hand, "");
    v("right_hand", right_hand, "");
    v("ready_joints", ready_joints, "joints of the configuration plans start from (others neutral)");
    v("ready_positions", ready_positions, "... and their values [rad]");
    v("left_sole", left_sole, "left sole frame: the stance's B lies midway between the soles");
    v("right_sole", right_sole, "right sole frame");
    v("seed", seed, "random seed of the inverse kinematics' starting configurations");
    v("environment", environment, "");
  }
};

class ReachPlanner {
 public:
  // Throws InvalidInput for bad parameters, an unknown planner or parameter, or links missing.
  ReachPlanner(std::shared_ptr<const robot::RobotModel> model, ReachPlannerParams params);
  ~ReachPlanner();

  const robot::RobotModel& model() const { return *model_; }
  const std::shared_ptr<const robot::RobotModel>& model_ptr() const { return model_; }
  const ReachPlannerParams& params() const { return params_; }
  // The pelvis in B while standing (legs at the neutral configuration).
  const Eigen::Isometry3d& root_pose_in_base() const { return X_BR_; }
  // The current configuration: where plans start. The ready configuration until set; throws InvalidInput for
  // a wrong size, a non-finite value or a value outside the limits.
  void set_current_configuration(const Eigen::VectorXd& q);
  const Eigen::VectorXd& current_configuration() const { return current_; }

  // Plans one request with the robot's base at X_WB. Never throws for a bad request: the
  // status says what went wrong and the reason how.
  ReachResult plan(const ReachProblem& problem, const ObstacleScene& scene,
                   const Eigen::Isometry3d& X_WB) const;

  // Re-checks `result`'s waypoints and the straight segments between them at the dense steps
  // (the transit with the full environment, the approach with the hands at their contact).
  // Returns what collides and where, or nothing when it is collision-free.
  std::optional<std::string> verify(const ReachResult& result, const ReachProblem& problem,
                                    const ObstacleScene& scene, const Eigen::Isometry3d& X_WB,
                                    double step_angle, double step_distance) const;

  // The collision checks plan() makes for `problem` from `start` (a full configuration): the
  // request's moving links, its hands' contact, the self-filter at `start`, the robot's shapes
  // grown by `padding`. For benchmarks and tests; throws InvalidInput for a bad request.
  CollisionChecker collision_checker(const ReachProblem& problem, const ObstacleScene& scene,
                                     const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& start,
                                     double padding = 0.0) const;

  // The end effector's tool pose in W at a full configuration.
  Eigen::Isometry3d tool_pose(const std::string& end_effector, const Eigen::VectorXd& q,
                              const Eigen::Isometry3d& X_WB) const;
  // Seeds OMPL's random generators: the first call in a process counts, before any planning
  // (OMPL seeds every planner's generator from one process-wide sequence); later calls do
  // nothing. For reproducible evaluations.
  static void seed_random_generators(std::uint64_t seed);
  // OMPL geometric planners selectable by name.
  static std::vector<std::string> planner_names();

  struct Group;
  struct Planning;  // one plan() call

 private:
  Group group_for(const ReachProblem& problem) const;
  // The checker of one request; `reach`, when given, receives its moving links' reach bound.
  CollisionChecker checker_for(const Group& group, const ReachProblem& problem, const ObstacleScene& scene,
                               const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& start,
                               double* reach) const;
  std::optional<std::string> verify_trajectory(const ReachResult& result, CollisionChecker& checker,
                                               double reach, double step_angle, double step_distance) const;
  // The first link that may touch the target: the hand for grasps, contact_link for contacts.
  const std::string& contact_link(const EndEffectorChain& chain, const std::string& label) const;
  std::shared_ptr<const robot::RobotModel> model_;
  ReachPlannerParams params_;
  Eigen::Isometry3d X_BR_ = Eigen::Isometry3d::Identity();
  Eigen::VectorXd current_;
};

}  // namespace afford::reach_planner
