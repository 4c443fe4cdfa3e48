#include "afford/reach_planner/reach_planner.hpp"
#include "afford/robot/joint_state.hpp"

#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <random>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/robot/kinematic_chain.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace afford::reach_planner {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Success:
      return "SUCCESS";
    case PlanStatus::NoHypothesis:
      return "NO_HYPOTHESIS";
    case PlanStatus::NotReachable:
      return "NOT_REACHABLE";
    case PlanStatus::IkFailed:
      return "IK_FAILED";
    case PlanStatus::PlanningFailed:
      return "PLANNING_FAILED";
    case PlanStatus::InvalidRequest:
      return "INVALID_REQUEST";
    case PlanStatus::Timeout:
      return "TIMEOUT";
  }
  return "UNKNOWN";
}

Eigen::VectorXd ReachResult::configuration(std::size_t k) const {
  Eigen::VectorXd q = start;
  for (std::size_t j = 0; j < joint_indices.size(); ++j) q(joint_indices[j]) = trajectory.positions.at(k)(j);
  return q;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;
template <class P>
PlannerFactory make() {
  return [](const ob::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}
const std::map<std::string, PlannerFactory>& planners() {
  static const std::map<std::string, PlannerFactory> table{{"RRTConnect", make<og::RRTConnect>()},
                                                           {"RRT", make<og::RRT>()},
                                                           {"RRTstar", make<og::RRTstar>()},
                                                           {"LazyRRT", make<og::LazyRRT>()},
                                                           {"TRRT", make<og::TRRT>()},
                                                           {"BiTRRT", make<og::BiTRRT>()},
                                                           {"PRM", make<og::PRM>()},
                                                           {"PRMstar", make<og::PRMstar>()},
                                                           {"LazyPRM", make<og::LazyPRM>()},
                                                           {"LazyPRMstar", make<og::LazyPRMstar>()},
                                                           {"KPIECE1", make<og::KPIECE1>()},
                                                           {"BKPIECE1", make<og::BKPIECE1>()},
                                                           {"LBKPIECE1", make<og::LBKPIECE1>()},
                                                           {"EST", make<og::EST>()},
                                                           {"BiEST", make<og::BiEST>()},
                                                           {"SBL", make<og::SBL>()},
                                                           {"FMT", make<og::FMT>()},
                                                           {"BFMT", make<og::BFMT>()}};
  return table;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// Sets name=value parameters on a planner; throws InvalidInput naming the one at fault.
void apply_parameters(ob::Planner& planner, const std::vector<std::string>& parameters) {
  for (const auto& p : parameters) {
    const auto eq = p.find('=');
    require_input(eq != std::string::npos && eq > 0, "planner parameter '" + p + "' is not name=value");
    const std::string name = p.substr(0, eq), value = p.substr(eq + 1);
    if (!planner.params().hasParam(name)) {
      std::vector<std::string> names;
      planner.params().getParamNames(names);
      throw InvalidInput("planner " + planner.getName() + " has no parameter '" + name +
                         "' (it has: " + join(names) + ")");
    }
    require_input(
        planner.params().setParam(name, value),
        "planner " + planner.getName() + ": parameter " + name + " does not take the value '" + value + "'");
  }
}

// OMPL's informed planners sample through ompl::ProlateHyperspheroid, whose Eigen code Debian's
// libompl shares (as exported template instances) with liborocos-kdl, built for another
// alignment: with KDL loaded first (which KDL's IK needs, see CMakeLists.txt) they crash in
// Eigen (general protection fault, found with BITstar on the 16-joint bimanual valve turn).
bool informed(const std::string& name) {
  return name == "BITstar" || name == "ABITstar" || name == "AITstar" || name == "InformedRRTstar" ||
         name == "SORRTstar";
}

ob::PlannerPtr make_planner(const std::string& name, const ob::SpaceInformationPtr& si,
                            const std::vector<std::string>& parameters) {
  const auto it = planners().find(name);
  if (informed(name)) {
    throw InvalidInput(
        "OMPL planner '" + name + "' is not available here: Debian's libompl and liborocos-kdl " +
        "share Eigen instances built for different alignments, and informed sampling crashes in them "
        "(known: " +
        join(ReachPlanner::planner_names()) + ")");
  }
  if (it == planners().end()) {
    throw InvalidInput("unknown OMPL planner '" + name + "' (known: " + join(ReachPlanner::planner_names()) +
                       ")");
  }
  ob::PlannerPtr planner = it->second(si);
  apply_parameters(*planner, parameters);
  return planner;
}

bool finite(const Eigen::Isometry3d& X) {
  return X.matrix().allFinite() &&
         (X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-3;
}

// Angles of the free rotation, least first: 0, d, -d, 2d, ...
std::vector<double> free_angles(int samples) {
  std::vector<double> out{0.0};
  const double step = 2.0 * M_PI / std::max(samples, 1);
  for (int k = 1; static_cast<int>(out.size()) < samples; ++k) {
    out.push_back(k * step);
    if (static_cast<int>(out.size()) < samples) out.push_back(-k * step);
  }
  return out;
}

}  // namespace

// The joints one request plans, its end effectors and their chains' roots.
struct ReachPlanner::Group {
  std::vector<int> joints;                      // model joint indices, in state order
  std::vector<const EndEffectorChain*> chains;  // per target
  std::vector<int> tool_links;
  std::vector<int> torso_joints;  // bimanual only
};

void ReachPlanner::seed_random_generators(std::uint64_t seed) {
  static std::once_flag once;
  std::call_once(once, [seed] { ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed)); });
}

std::vector<std::string> ReachPlanner::planner_names() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : planners()) names.push_back(name);
  return names;
}

ReachPlanner::ReachPlanner(std::shared_ptr<const robot::RobotModel> model, ReachPlannerParams params)
    : model_(std::move(model)), params_(std::move(params)) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const auto& p = params_;
  require_input(p.planning_time > 0.0 && std::isfinite(p.planning_time),
                "reach planner: planning_time must be positive");
  require_input(p.max_planning_time > 0.0 && std::isfinite(p.max_planning_time),
                "reach planner: max_planning_time must be positive");
  require_input(p.simplify_time >= 0.0 && p.transit_slice >= 0.0 && std::isfinite(p.transit_slice),
                "reach planner: simplify_time and transit_slice must not be negative");
  require_input(
      p.ik_seeds >= 1 && p.orientation_samples >= 1 && p.max_goals >= 1 && p.ik_collision_limit >= 1,
      "reach planner: ik_seeds, orientation_samples, max_goals and ik_collision_limit must be at least 1");
  require_input(p.ik_time_share > 0.0 && p.ik_time_share < 1.0,
                "reach planner: ik_time_share must be in (0, 1)");
  require_input(p.validity_resolution > 0.0 && p.validity_resolution < 1.0,
                "reach planner: validity_resolution must be in (0, 1)");
  require_input(p.dense_step_angle > 0.0 && p.dense_step_distance > 0.0,
                "reach planner: dense_step_angle and dense_step_distance must be positive");
  require_input(
      p.velocity_scale > 0.0 && p.velocity_scale <= 1.0 && p.default_velocity > 0.0 &&
          p.max_acceleration > 0.0 && std::isfinite(p.max_acceleration),
      "reach planner: velocity_scale must be in (0, 1], default_velocity and max_acceleration positive");
  require_input(planners().count(p.planner) == 1, "reach planner: unknown OMPL planner '" + p.planner +
                                                      "' (known: " + join(planner_names()) + ")");
  {
    // The parameters are checked once here, on a throw-away planner.
    auto space = std::make_shared<ob::RealVectorStateSpace>(1);
    space->setBounds(0.0, 1.0);
    make_planner(p.planner, std::make_shared<ob::SpaceInformation>(space), p.planner_parameters);
  }
  for (const auto* e : p.end_effectors()) {
    model_->link_index(e->tool_link, "tool link of end effector '" + e->name + "'");
    model_->link_index(e->hand_link, "hand link of end effector '" + e->name + "'");
    model_->link_index(e->contact_link, "contact link of end effector '" + e->name + "'");
  }
  model_->link_index(p.torso_link, "the torso link (bimanual chains)");
  for (const auto& j : p.torso_joints) model_->joint_index(j);

  // The stance: B on the ground midway between the soles at the neutral configuration, as the
  // stability maps define it (reachability's map_builder).
  current_ = model_->neutral_configuration();
  robot::LinkPoses X_RL;
  model_->forward_kinematics(current_, X_RL);
  const int left = model_->link_index(p.left_sole, "the left sole"),
            right = model_->link_index(p.right_sole, "the right sole");
  X_BR_ = Eigen::Translation3d(-0.5 * (X_RL[left].translation() + X_RL[right].translation()));

  // The ready configuration (the stance's legs are the neutral ones).
  set_current_configuration(robot::with_positions(*model_, current_, {p.ready_joints, p.ready_positions},
                                                  "reach planner: ready_joints and ready_positions"));
}

ReachPlanner::~ReachPlanner() = default;

void ReachPlanner::set_current_configuration(const Eigen::VectorXd& q) {
  require_input(q.size() == static_cast<Eigen::Index>(model_->num_joints()),
                "joint state: " + std::to_string(q.size()) + " values for a robot of " +
                    std::to_string(model_->num_joints()) + " joints");
  require_input(q.allFinite(), "joint state: a value is not finite");
  for (std::size_t j = 0; j < model_->num_joints(); ++j) {
    const auto& joint = model_->joints()[j];
    require_input(q(j) >= joint.lower - 1e-6 && q(j) <= joint.upper + 1e-6,
                  "joint state: " + joint.name + " = " + std::to_string(q(j)) + " is outside [" +
                      std::to_string(joint.lower) + ", " + std::to_string(joint.upper) + "]");
  }
  current_ = model_->clamp(q);
}

Eigen::Isometry3d ReachPlanner::tool_pose(const std::string& end_effector, const Eigen::VectorXd& q,
                                          const Eigen::Isometry3d& X_WB) const {
  for (const auto* e : params_.end_effectors()) {
    if (e->name != end_effector) continue;
    robot::LinkPoses X_RL;
    model_->forward_kinematics(q, X_RL);
    return X_WB * X_BR_ * X_RL[model_->link_index(e->tool_link)];
  }
  throw InvalidInput("unknown end effector '" + end_effector + "'");
}

const std::string& ReachPlanner::contact_link(const EndEffectorChain& chain, const std::string& label) const {
  const bool contact = std::find(params_.z_free_labels.begin(), params_.z_free_labels.end(), label) !=
                       params_.z_free_labels.end();
  return contact ? chain.contact_link : chain.hand_link;
}

ReachPlanner::Group ReachPlanner::group_for(const ReachProblem& problem) const {
  Group g;
  require_input(problem.targets.size() == 1 || problem.targets.size() == 2,
                "a request needs one or two targets, got " + std::to_string(problem.targets.size()));
  for (const auto& t : problem.targets) {
    const EndEffectorChain* chain = nullptr;
    for (const auto* e : params_.end_effectors()) chain = e->name == t.end_effector ? e : chain;
    if (!chain) {
      std::vector<std::string> names;
      for (const auto* e : params_.end_effectors()) names.push_back(e->name);
      throw InvalidInput("unknown end effector '" + t.end_effector + "' (known: " + join(names) + ")");
    }
    for (const auto* c : g.chains)
      require_input(c != chain, "end effector '" + t.end_effector + "' is targeted twice");
    require_input(finite(t.X_W_grasp) && finite(t.X_W_pre_grasp),
                  "target of " + t.end_effector + ": pose not finite or rotation not orthonormal");
    g.chains.push_back(chain);
    g.tool_links.push_back(model_->link_index(chain->tool_link));
  }
  const std::string root = model_->links().front().name;
  if (g.chains.size() == 2) {
    for (const auto& j : params_.torso_joints) g.torso_joints.push_back(model_->joint_index(j));
    g.joints = g.torso_joints;
    for (const auto* c : g.chains) {
      robot::KinematicChain arm(model_, params_.torso_link, c->tool_link);
      g.joints.insert(g.joints.end(), arm.joint_indices().begin(), arm.joint_indices().end());
    }
  } else {
    robot::KinematicChain chain(model_, root, g.chains[0]->tool_link);
    g.joints = chain.joint_indices();
  }
  return g;
}

namespace {

// Self-collision over every checked pair, static links included (a CollisionChecker checks the
// pairs its motion changes).
std::optional<std::string> full_self_collision(const robot::RobotModel& model, const robot::LinkPoses& X_RL) {
  std::pair<int, int> pair;
  if (!model.in_self_collision(X_RL, &pair)) return std::nullopt;
  return "self-collision " + model.links()[pair.first].name + " vs " + model.links()[pair.second].name;
}

// Steps between a and b (full configurations over `joints`) so that no joint moves more than
// step_angle and no point of a moving link more than step_distance.
int dense_steps(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::vector<int>& joints,
                double reach, double step_angle, double step_distance) {
  double largest = 0.0, total = 0.0;
  for (int j : joints) {
    const double d = std::abs(b(j) - a(j));
    largest = std::max(largest, d);
    total += d;
  }
  return std::max(1,
                  static_cast<int>(std::ceil(std::max(largest / step_angle, total * reach / step_distance))));
}

}  // namespace

// One plan() call: the request's joint group and start, its collision checkers, the goals inverse
// kinematics finds, and the transit to one of them. Its stages are the plan's:
//   0. the request (prepare, check_start), 1. goals by inverse kinematics (find_goals),
//   2. transit with OMPL (transit), 3. the approach and 4. timing (time_path).
struct ReachPlanner::Planning {
  struct Goal {
    Eigen::VectorXd pre, grasp;
  };
  using Rotations = std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>>;

  Planning(const ReachPlanner& planner, const ReachProblem& problem, const ObstacleScene& scene,
           const Eigen::Isometry3d& X_WB)
      : self(planner), params(planner.params_), problem(problem), scene(scene), X_WB(X_WB) {
    result.planner = problem.planner.empty() ? params.planner : problem.planner;
    budget = problem.planning_time > 0.0 ? problem.planning_time : params.planning_time;
  }

  ReachResult run() {
    try {
      prepare();
    } catch (const std::exception& e) {
      return finish(PlanStatus::InvalidRequest, e.what());
    }
    if (auto refused = check_start()) return finish(PlanStatus::InvalidRequest, *refused);
    find_goals();
    if (goals.empty()) return no_goals();
    return transit();
  }

 private:
  ReachResult finish(PlanStatus status, std::string reason) {
    result.status = status;
    result.reason = std::move(reason);
    result.planning_time = seconds_since(started);
    return result;
  }

  std::vector<std::string> planner_parameters() const {
    return problem.planner.empty() ? params.planner_parameters : std::vector<std::string>{};
  }

  // The request: base pose, budget, joint group, start and planner, each checked; throws
  // InvalidInput naming what is wrong.
  void prepare() {
    const auto& model = *self.model_;
    require_input(finite(X_WB), "base pose is not finite");
    require_input(std::isfinite(budget) && budget > 0.0, "planning_time must be positive");
    const double limit = std::max(params.max_planning_time, params.planning_time);
    require_input(
        budget <= limit,
        fmt::format("planning_time {} s is more than this planner grants a request ({} s, max_planning_time)",
                    budget, limit));
    group = self.group_for(problem);
    start = self.current_;
    require_input(problem.start_joint_names.size() == problem.start_positions.size(),
                  fmt::format("start: {} joint names but {} positions", problem.start_joint_names.size(),
                              problem.start_positions.size()));
    for (std::size_t k = 0; k < problem.start_joint_names.size(); ++k) {
      const int j = model.joint_index(problem.start_joint_names[k]);
      const auto& joint = model.joints()[j];
      const double v = problem.start_positions[k];
      require_input(
          std::isfinite(v) && v >= joint.lower - 1e-6 && v <= joint.upper + 1e-6,
          fmt::format("start: {} = {} is outside [{}, {}]", joint.name, v, joint.lower, joint.upper));
      start(j) = std::clamp(v, joint.lower, joint.upper);
    }
    auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(group.joints.size()));
    ob::RealVectorBounds bounds(static_cast<unsigned>(group.joints.size()));
    for (std::size_t k = 0; k < group.joints.size(); ++k) {
      bounds.setLow(k, model.joints()[group.joints[k]].lower);
      bounds.setHigh(k, model.joints()[group.joints[k]].upper);
    }
    space->setBounds(bounds);
    si = std::make_shared<ob::SpaceInformation>(space);
    planner = make_planner(result.planner, si, planner_parameters());
    // After make_planner, so that an unknown name is named as such.
    require_input(
        result.planner == params.planner ||
            std::find(params.request_planners.begin(), params.request_planners.end(), result.planner) !=
                params.request_planners.end(),
        fmt::format("planner '{}' is not one a request may ask for here ({} or request_planners: {})",
                    result.planner, params.planner, join(params.request_planners)));
  }

  // The checkers; why the start cannot be planned from (it collides), if it cannot.
  std::optional<std::string> check_start() {
    result.start = start;
    result.joint_indices = group.joints;
    for (int j : group.joints) result.joint_names.push_back(self.model_->joints()[j].name);
    exact.emplace(self.checker_for(group, problem, scene, X_WB, start, &reach));
    std::string what;
    if (!exact->valid(start, &what)) return "the start configuration collides: " + what;
    if (const auto collision = full_self_collision(*self.model_, exact->link_poses()))
      return "the start configuration collides: " + *collision;
    // Plans keep the padding's clearance, unless the start itself is closer than that to something.
    double padding = scene.params().padding;
    if (padding > 0.0 && !CollisionChecker(*exact, padding).valid(start)) padding = 0.0;
    checker.emplace(*exact, padding);
    return std::nullopt;
  }

  bool segment_free(const Eigen::VectorXd& a, const Eigen::VectorXd& b, std::string* why) {
    const int n = dense_steps(a, b, group.joints, reach, params.dense_step_angle, params.dense_step_distance);
    for (int s = 1; s <= n; ++s) {
      if (!checker->valid(a + (b - a) * (static_cast<double>(s) / n), why)) return false;
    }
    return true;
  }

  // ---- 1. Goals by inverse kinematics ----

  Eigen::VectorXd random_over(Eigen::VectorXd q, const std::vector<int>& joints) {
    for (int j : joints) {
      std::uniform_real_distribution<double> u(self.model_->joints()[j].lower,
                                               self.model_->joints()[j].upper);
      q(j) = u(rng);
    }
    return q;
  }

  // The turns searched: about the free axis, least first; a grasp about x may also be taken with
  // the hand turned half a turn about its approach axis z (fingers the other way along the same
  // rod), which a bimanual grasp of one rim needs when the hands' fingers would meet.
  Rotations turns() const {
    const bool z_free = std::find(params.z_free_labels.begin(), params.z_free_labels.end(),
                                  problem.affordance_label) != params.z_free_labels.end();
    const Eigen::Vector3d axis = z_free ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    Rotations out;
    for (double a : free_angles(params.orientation_samples)) {
      out.push_back(Eigen::AngleAxisd(a, axis).toRotationMatrix());
      if (!z_free)
        out.push_back((Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a, axis))
                          .toRotationMatrix());
    }
    return out;
  }

  // Target t turned by `turn`, in the frame `X_WF`: (pre-grasp, grasp).
  std::pair<Eigen::Isometry3d, Eigen::Isometry3d> targets_in(std::size_t t, const Eigen::Matrix3d& turn,
                                                             const Eigen::Isometry3d& X_WF) const {
    const auto& target = problem.targets[t];
    Eigen::Isometry3d X_WG = target.X_W_grasp;
    X_WG.linear() = target.X_W_grasp.linear() * turn;
    const Eigen::Isometry3d X_WP = X_WG * (target.X_W_grasp.inverse() * target.X_W_pre_grasp);
    return std::make_pair(X_WF.inverse() * X_WP, X_WF.inverse() * X_WG);
  }

  bool accept(const Eigen::VectorXd& pre, const Eigen::VectorXd& grasp) {
    ++ik_converged;
    std::string why;
    if (!checker->valid(pre, &why) || !checker->valid(grasp, &why) || !segment_free(pre, grasp, &why)) {
      last_collision = why;
      return false;
    }
    goals.push_back({pre, grasp});
    return true;
  }

  // IK stops at its share of the budget, and once a goal is found after goal_search_time more.
  bool ik_time_left() {
    if (!goals.empty() && !first_goal) first_goal = Clock::now();
    if (first_goal && seconds_since(*first_goal) >= params.goal_search_time) return false;
    if (goals.empty() && static_cast<int>(ik_converged) >= params.ik_collision_limit) return false;
    return seconds_since(ik_start) < ik_budget;
  }

  // From each seed: our bounded solver (limits as bounds), then KDL's from the same seed when it
  // fails; the seeds themselves are the restarts.
  bool solve(robot::KinematicChain& c, const Eigen::Isometry3d& X, Eigen::VectorXd& q) {
    robot::InverseKinematicsParams ik;
    ik.max_iterations = params.ik_iterations;
    robot::InverseKinematicsSearch search;
    search.max_attempts = params.ik_attempts;
    search.timeout = std::max(0.0, ik_budget - seconds_since(ik_start));
    return c.solve_inverse_kinematics(X, q, rng, ik, search).success;
  }

  void find_goals() {
    ik_start = Clock::now();
    ik_budget = params.ik_time_share * budget;
    rng.seed(params.seed ^ std::hash<std::string>()(problem.request_id));
    angles = turns();
    const Eigen::Isometry3d X_WR = X_WB * self.X_BR_;
    if (group.chains.size() == 1) {
      goals_of_one_hand(X_WR);
    } else {
      goals_of_two_hands(X_WR);
    }
    result.ik_time = seconds_since(ik_start);
  }

  // Every turn from the start first, then from seeded random configurations: one goal per seed.
  void goals_of_one_hand(const Eigen::Isometry3d& X_WR) {
    robot::KinematicChain chain(self.model_, self.model_->links()[0].name, group.chains[0]->tool_link);
    for (int s = 0; s < params.ik_seeds; ++s) {
      if (static_cast<int>(goals.size()) >= params.max_goals || !ik_time_left()) break;
      const Eigen::VectorXd seed = s == 0 ? start : random_over(start, group.joints);
      for (const auto& a : angles) {
        if (!ik_time_left()) break;
        const auto [X_R_pre, X_R_grasp] = targets_in(0, a, X_WR);
        Eigen::VectorXd pre = seed;
        if (!solve(chain, X_R_pre, pre)) continue;
        Eigen::VectorXd grasp = pre;
        if (!solve(chain, X_R_grasp, grasp)) continue;
        if (accept(pre, grasp)) break;
      }
    }
  }

  // Both arms from the torso of each seed, each target at its first turn that both poses reach.
  void goals_of_two_hands(const Eigen::Isometry3d& X_WR) {
    std::vector<robot::KinematicChain> arms;
    for (const auto* c : group.chains) arms.emplace_back(self.model_, params.torso_link, c->tool_link);
    const int torso = self.model_->link_index(params.torso_link);
    robot::LinkPoses X_RL;
    for (int s = 0;
         s < params.ik_seeds && ik_time_left() && static_cast<int>(goals.size()) < params.max_goals; ++s) {
      Eigen::VectorXd pre = s == 0 ? start : random_over(start, group.joints);
      self.model_->forward_kinematics(pre, X_RL);
      const Eigen::Isometry3d X_WT = X_WR * X_RL[torso];
      Eigen::VectorXd grasp = pre;
      bool both = true;
      for (std::size_t t = 0; t < 2 && both; ++t) both = arm_goal(arms[t], t, X_WT, pre, grasp);
      if (both) accept(pre, grasp);
    }
  }

  // Target t for one arm from the torso pose X_WT: its joints in `pre` and `grasp` at the first
  // turn whose pre-grasp and grasp it reaches.
  bool arm_goal(robot::KinematicChain& arm, std::size_t t, const Eigen::Isometry3d& X_WT,
                Eigen::VectorXd& pre, Eigen::VectorXd& grasp) {
    for (const auto& a : angles) {
      if (!ik_time_left()) break;
      const auto [X_T_pre, X_T_grasp] = targets_in(t, a, X_WT);
      Eigen::VectorXd p = pre;
      if (!solve(arm, X_T_pre, p)) continue;
      Eigen::VectorXd g = grasp;
      for (int j : arm.joint_indices()) g(j) = p(j);
      if (!solve(arm, X_T_grasp, g)) continue;
      for (int j : arm.joint_indices()) {
        pre(j) = p(j);
        grasp(j) = g(j);
      }
      return true;
    }
    return false;
  }

  ReachResult no_goals() {
    std::string where;
    for (const auto& t : problem.targets) {
      const Eigen::Vector3d p = t.X_W_grasp.translation();
      where += fmt::format("{}{} at ({:.3f}, {:.3f}, {:.3f})", where.empty() ? "" : ", ", t.end_effector,
                           p.x(), p.y(), p.z());
    }
    if (ik_converged == 0) {
      return finish(
          PlanStatus::IkFailed,
          fmt::format("no inverse kinematics solution within the joint limits for {} ({} seeds x {} "
                      "turns of the grasp, {:.2f} s)",
                      where, params.ik_seeds, angles.size(), result.ik_time));
    }
    return finish(PlanStatus::IkFailed,
                  fmt::format("{} inverse kinematics solution(s) for {}, all in collision (last: {})",
                              ik_converged, where, last_collision));
  }

  // ---- 2. Transit with OMPL, re-checked densely ----

  Eigen::VectorXd to_full(const ob::State* state) const {
    Eigen::VectorXd q = start;
    const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t k = 0; k < group.joints.size(); ++k) q(group.joints[k]) = v[k];
    return q;
  }
  void set_state(ob::State* state, const Eigen::VectorXd& q) const {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t k = 0; k < group.joints.size(); ++k) v[k] = q(group.joints[k]);
  }
  // A full configuration's planned joints.
  Eigen::VectorXd planned(const Eigen::VectorXd& q) const {
    Eigen::VectorXd v(group.joints.size());
    for (std::size_t k = 0; k < group.joints.size(); ++k) v(k) = q(group.joints[k]);
    return v;
  }

  // Sampling planners' solve times are heavy-tailed: a run that has not connected within
  // transit_slice is restarted with fresh trees (Luby et al.'s argument for restarts), until the
  // budget ends. A path that fails the dense re-check is planned again with a 4x finer motion
  // check, at most twice.
  ReachResult transit() {
    si->setStateValidityChecker([this](const ob::State* state) { return checker->valid(to_full(state)); });
    limits.resize(group.joints.size());
    for (std::size_t k = 0; k < group.joints.size(); ++k) {
      const double v = self.model_->joints()[group.joints[k]].velocity;
      limits(k) = v > 0.0 ? v : params.default_velocity;
    }
    const auto transit_start = Clock::now();
    double resolution = params.validity_resolution;
    int restarts = 0, refinements = 0;
    bool reached = false;
    std::string failure;
    for (int attempt = 0; !reached; ++attempt) {
      const double left = budget - seconds_since(started);
      if (left <= 0.0) break;
      std::vector<Eigen::VectorXd> path;
      const Goal* end = solve_transit(attempt, resolution, left, path);
      if (!end) {
        failure = fmt::format("no collision-free path within {:.2f} s ({}: {}, {} goal(s), {} restart(s))",
                              budget, result.planner, last_status, goals.size(), restarts);
        ++restarts;
        continue;
      }
      std::string what;
      if (time_path(path, *end, what)) {
        reached = true;
      } else {
        failure = "the path failed the dense re-check (" + what + ") at every motion-check resolution tried";
        if (++refinements == 3) break;
        resolution *= 0.25;
      }
    }
    result.transit_time = seconds_since(transit_start);
    result.collision_checks = checker->checks() + exact->checks();
    if (!reached) {
      const bool out_of_time = seconds_since(started) >= budget;
      return finish(out_of_time ? PlanStatus::Timeout : PlanStatus::PlanningFailed,
                    failure.empty() ? "no time left for the transit after inverse kinematics" : failure);
    }
    return finish(PlanStatus::Success, "");
  }

  // One OMPL run from the start to any goal's pre-grasp, within `left` seconds (or a slice of it),
  // simplified; `path` receives its full configurations, ending exactly at the goal it reached,
  // which is returned (nullptr when the planner found no exact solution).
  const Goal* solve_transit(int attempt, double resolution, double left, std::vector<Eigen::VectorXd>& path) {
    si->setStateValidityCheckingResolution(resolution);
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> s(si->getStateSpace());
    set_state(s.get(), start);
    pdef->addStartState(s);
    auto goal = std::make_shared<ob::GoalStates>(si);
    for (const auto& g : goals) {
      ob::ScopedState<> gs(si->getStateSpace());
      set_state(gs.get(), g.pre);
      goal->addState(gs);
    }
    pdef->setGoal(goal);
    if (attempt > 0) planner = make_planner(result.planner, si, planner_parameters());
    planner->setProblemDefinition(pdef);
    planner->setup();
    // Optimizing planners (RRT*, PRM*, ...) improve their path until their budget ends: no slices.
    const bool sliced = params.transit_slice > 0.0 && !planner->getSpecs().optimizingPaths;
    const double slice = sliced ? std::min(left, params.transit_slice) : left;
    const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(slice));
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      last_status = status.asString();
      return nullptr;
    }
    auto& solution = *pdef->getSolutionPath()->as<og::PathGeometric>();
    const auto simplify_start = Clock::now();
    const double simplify = std::min(params.simplify_time, std::max(0.0, budget - seconds_since(started)));
    if (simplify > 0.0) {
      og::PathSimplifier simplifier(si);
      simplifier.simplify(solution, simplify);
    }
    result.simplify_time += seconds_since(simplify_start);
    path.clear();
    for (std::size_t k = 0; k < solution.getStateCount(); ++k) path.push_back(to_full(solution.getState(k)));
    // Which goal it ended at.
    const Goal* end = nullptr;
    for (const auto& g : goals) {
      if (!end || (g.pre - path.back()).norm() < (end->pre - path.back()).norm()) end = &g;
    }
    path.back() = end->pre;
    return end;
  }

  // 3. The approach, and 4. timing. The timed curve is re-checked densely first (without the
  // padding, as verify() does): free, the plan is done. Its monotone velocities bend it off the
  // straight segments; when that bend touches something, the straight segments themselves are
  // re-checked densely (with the padding) and, free, become the motion with a stop at every
  // waypoint, which follows them exactly. False (and `what` touched) when they are not free.
  bool time_path(const std::vector<Eigen::VectorXd>& path, const Goal& end, std::string& what) {
    std::vector<Eigen::VectorXd> timed_path;
    for (const auto& q : path) timed_path.push_back(planned(q));
    timed_path.push_back(planned(end.grasp));
    const Eigen::VectorXd accelerations = Eigen::VectorXd::Constant(limits.size(), params.max_acceleration);
    result.trajectory = time_parameterize(timed_path, limits, accelerations, params.velocity_scale);
    // The approach index on the de-duplicated waypoints.
    result.approach_start = std::min(path.size() - 1, result.trajectory.positions.size() - 1);
    if (!self.verify_trajectory(result, *exact, reach, params.dense_step_angle, params.dense_step_distance)) {
      return true;
    }
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      if (!segment_free(path[k], path[k + 1], &what)) return false;
    }
    for (auto& v : result.trajectory.velocities) v.setZero();
    return true;
  }

  const ReachPlanner& self;
  const ReachPlannerParams& params;
  const ReachProblem& problem;
  const ObstacleScene& scene;
  const Eigen::Isometry3d X_WB;
  const Clock::time_point started = Clock::now();
  ReachResult result;
  double budget = 0.0;

  Group group;
  Eigen::VectorXd start;
  ob::PlannerPtr planner;
  ob::SpaceInformationPtr si;
  std::optional<CollisionChecker> exact, checker;  // without and with the padding
  double reach = 0.0;                              // the moving links' reach bound

  std::mt19937_64 rng;
  Clock::time_point ik_start;
  double ik_budget = 0.0;
  Rotations angles;
  std::vector<Goal> goals;
  std::size_t ik_converged = 0;
  std::string last_collision;
  std::optional<Clock::time_point> first_goal;

  Eigen::VectorXd limits;   // joint velocities
  std::string last_status;  // of the last OMPL run without an exact solution
};

ReachResult ReachPlanner::plan(const ReachProblem& problem, const ObstacleScene& scene,
                               const Eigen::Isometry3d& X_WB) const {
  return Planning(*this, problem, scene, X_WB).run();
}

std::optional<std::string> ReachPlanner::verify(const ReachResult& result, const ReachProblem& problem,
                                                const ObstacleScene& scene, const Eigen::Isometry3d& X_WB,
                                                double step_angle, double step_distance) const {
  if (result.trajectory.positions.empty()) return std::string("empty trajectory");
  Group group;
  try {
    group = group_for(problem);
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  double reach = 0.0;
  CollisionChecker checker = checker_for(group, problem, scene, X_WB, result.start, &reach);
  return verify_trajectory(result, checker, reach, step_angle, step_distance);
}

CollisionChecker ReachPlanner::checker_for(const Group& group, const ReachProblem& problem,
                                           const ObstacleScene& scene, const Eigen::Isometry3d& X_WB,
                                           const Eigen::VectorXd& start, double* reach) const {
  Contact contact;
  contact.primitive_ids = problem.contact_primitive_ids;
  for (std::size_t t = 0; t < problem.targets.size(); ++t) {
    Contact::Hand hand;
    hand.tool_link = group.tool_links[t];
    hand.links =
        subtree_links(*model_, model_->link_index(contact_link(*group.chains[t], problem.affordance_label)));
    hand.grasp_point = problem.targets[t].X_W_grasp.translation();
    contact.hands.push_back(std::move(hand));
  }
  contact.robot_configuration = start;
  const std::vector<int> moving = links_moved_by(*model_, group.joints);
  if (reach) {
    *reach = 0.0;
    for (int l : moving) *reach = std::max(*reach, model_->link_reach(l));
  }
  return CollisionChecker(model_, X_WB * X_BR_, scene, moving, std::move(contact));
}

CollisionChecker ReachPlanner::collision_checker(const ReachProblem& problem, const ObstacleScene& scene,
                                                 const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& start,
                                                 double padding) const {
  require_input(static_cast<std::size_t>(start.size()) == model_->num_joints() && start.allFinite(),
                "collision checker: the start needs one finite value per joint");
  CollisionChecker exact = checker_for(group_for(problem), problem, scene, X_WB, start, nullptr);
  return padding > 0.0 ? CollisionChecker(exact, padding) : std::move(exact);
}

std::optional<std::string> ReachPlanner::verify_trajectory(const ReachResult& result,
                                                           CollisionChecker& checker, double reach,
                                                           double step_angle, double step_distance) const {
  // Time steps so that consecutive samples move no joint more than step_angle and no link point
  // more than step_distance; halved until they do.
  const auto full = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd q = result.start;
    for (std::size_t k = 0; k < result.joint_indices.size(); ++k) q(result.joint_indices[k]) = v(k);
    return q;
  };
  Eigen::VectorXd q, v, q_next, v_next;
  evaluate(result.trajectory, 0.0, q, v);
  std::string what;
  if (!checker.valid(full(q), &what)) return "at t = 0 s: " + what;
  if (const auto self = full_self_collision(*model_, checker.link_poses())) return "at t = 0 s: " + *self;
  double t = 0.0, dt = 0.01;
  const double end = result.trajectory.duration();
  while (t < end) {
    double step = std::min(dt, end - t);
    for (;;) {
      evaluate(result.trajectory, t + step, q_next, v_next);
      const Eigen::ArrayXd d = (q_next - q).cwiseAbs();
      if (d.maxCoeff() <= step_angle && d.sum() * reach <= step_distance) break;
      step *= 0.5;
    }
    t += step;
    q = q_next;
    dt = 2.0 * step;
    if (!checker.valid(full(q), &what)) return "at t = " + std::to_string(t) + " s: " + what;
  }
  return std::nullopt;
}

}  // namespace afford::reach_planner
