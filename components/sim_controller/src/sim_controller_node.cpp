#include "afford/sim_controller/sim_controller_node.hpp"

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/action.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"
#include "afford/robot/robot_model.hpp"
#include "afford/sim_controller/trajectory_follower.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"

namespace afford::sim_controller {

namespace {

using Action = dds::FollowJointTrajectoryAction;
using Clock = std::chrono::steady_clock;
namespace Codes = control_msgs::action::FollowJointTrajectory_Result_Constants;

double seconds(const builtin_interfaces::msg::Duration& d) { return d.sec() + 1e-9 * d.nanosec(); }

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The goal's joint trajectory; a multi-DOF part cannot be followed (no such joint is owned).
JointTrajectoryGoal from_msg(const Action::Goal& g) {
  JointTrajectoryGoal out;
  out.joints = g.trajectory().joint_names();
  bool velocities = !g.trajectory().points().empty();
  for (const auto& p : g.trajectory().points()) velocities = velocities && !p.velocities().empty();
  for (const auto& p : g.trajectory().points()) {
    out.times.push_back(seconds(p.time_from_start()));
    out.positions.push_back(to_vector(p.positions()));
    if (velocities) out.velocities.push_back(to_vector(p.velocities()));
  }
  return out;
}

Action::Result result(std::int32_t code, const std::string& text) {
  Action::Result r;
  r.error_code(code);
  r.error_string(text);
  return r;
}

void set_point(trajectory_msgs::msg::JointTrajectoryPoint& p, const Eigen::VectorXd& q,
               const Eigen::VectorXd& qd) {
  p.positions().assign(q.data(), q.data() + q.size());
  p.velocities().assign(qd.data(), qd.data() + qd.size());
}

}  // namespace

struct SimControllerNodeState {
  struct Active {
    dds::GoalId id;
    JointTrajectoryGoal goal;
    std::vector<Eigen::Index> index;  // each goal joint's place among the owned joints
    Eigen::VectorXd start;            // the goal joints' positions when it began
    Clock::time_point began;
    bool cancel = false;
  };

  SimControllerNodeState(dds::Node& node, const SimControllerParams& p)
      : node(node),
        params(p),
        model(robot::RobotModel::from_urdf_file(p.robot.empty() ? robot::default_robot_path() : p.robot)),
        writer(node.participant(), p.joint_states_topic, "sensor_stream") {
    require_input(std::isfinite(p.rate) && p.rate > 0.0 && p.rate <= 2000.0, "rate must be in (0, 2000] Hz");
    require_input(std::isfinite(p.feedback_rate) && p.feedback_rate > 0.0, "feedback_rate must be positive");
    require_input(std::isfinite(p.start_tolerance) && p.start_tolerance >= 0.0,
                  "start_tolerance must not be negative");
    const Eigen::VectorXd q0 = model->clamp(robot::with_positions(*model, model->neutral_configuration(),
                                                                  {p.initial_joints, p.initial_positions},
                                                                  "initial_joints and initial_positions"));
    state = controller_state(*model, p.joints, q0);
    velocities.setZero(state.positions.size());
    server.emplace(node.participant(), p.action,
                   dds::ActionServer<Action>::Handlers{
                       [this](const dds::GoalId& id, const Action::Goal& g) { return accept(id, g); },
                       [this](const dds::GoalId& id) { cancel(id); }});
  }

  bool accept(const dds::GoalId& id, const Action::Goal& g) {
    JointTrajectoryGoal goal = from_msg(g);
    std::string why;
    if (!g.multi_dof_trajectory().joint_names().empty())
      why = "multi-DOF joints are not owned by this controller";
    std::lock_guard<std::mutex> lock(mutex);
    if (why.empty()) why = check_goal(goal, state, params.start_tolerance);
    if (!why.empty()) {
      node.count("goals_rejected");
      node.log().warn("goal {} rejected: {}", dds::to_string(id), why);
      return false;
    }
    Active a;
    a.id = id;
    for (const auto& j : goal.joints) {
      a.index.push_back(std::find(state.joints.begin(), state.joints.end(), j) - state.joints.begin());
    }
    a.goal = std::move(goal);
    if (incoming) preempted.push_back(incoming->id);  // accepted, never begun
    incoming = std::move(a);
    node.count("goals_accepted");
    node.log().info("goal {} accepted: {} joints, {} points, {:.2f} s", dds::to_string(id),
                    incoming->goal.joints.size(), incoming->goal.positions.size(), incoming->goal.duration());
    return true;
  }

  void cancel(const dds::GoalId& id) {
    std::lock_guard<std::mutex> lock(mutex);
    if (active && active->id == id) active->cancel = true;
    if (incoming && incoming->id == id) incoming->cancel = true;
  }

  // One control period: start a new goal, follow the active one, publish the state. Returns
  // whether a goal ended.
  bool tick() {
    next_tick +=
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / params.rate));
    const auto now = Clock::now();
    if (next_tick > now) {
      std::this_thread::sleep_until(next_tick);
    } else if (now - next_tick > std::chrono::milliseconds(100)) {
      next_tick = now;  // fell far behind (a stalled machine): no burst of catch-up ticks
    }
    bool ended = false;
    std::unique_lock<std::mutex> lock(mutex);
    for (const auto& id : preempted)
      server->canceled(id, result(Codes::SUCCESSFUL, "preempted by a newer goal"));
    ended = !preempted.empty();
    preempted.clear();
    if (incoming) {
      if (active) {
        server->canceled(active->id,
                         result(Codes::SUCCESSFUL, "preempted by goal " + dds::to_string(incoming->id)));
        node.count("goals_canceled");
        ended = true;
      }
      active = std::move(incoming);
      incoming.reset();
      active->began = Clock::now();
      active->start.resize(static_cast<Eigen::Index>(active->index.size()));
      for (std::size_t k = 0; k < active->index.size(); ++k)
        active->start(static_cast<Eigen::Index>(k)) = state.positions(active->index[k]);
      server->executing(active->id);
    }
    velocities.setZero();
    if (active) {
      const double t = std::chrono::duration<double>(Clock::now() - active->began).count();
      if (active->cancel) {
        server->canceled(active->id, result(Codes::SUCCESSFUL, "canceled at " + std::to_string(t) + " s"));
        node.count("goals_canceled");
        node.log().info("goal {} canceled after {:.2f} s", dds::to_string(active->id), t);
        active.reset();
        ended = true;
      } else {
        sample(active->goal, active->start, t, q, qd);
        for (std::size_t k = 0; k < active->index.size(); ++k) {
          state.positions(active->index[k]) = q(static_cast<Eigen::Index>(k));
          velocities(active->index[k]) = qd(static_cast<Eigen::Index>(k));
        }
        if (++ticks % std::max<std::uint64_t>(
                          1, static_cast<std::uint64_t>(std::lround(params.rate / params.feedback_rate))) ==
            0) {
          Action::Feedback f;
          f.header().stamp(dds::stamp_now());
          f.joint_names(active->goal.joints);
          set_point(f.desired(), q, qd);
          set_point(f.actual(), q, qd);
          set_point(f.error(), Eigen::VectorXd::Zero(q.size()), Eigen::VectorXd::Zero(q.size()));
          server->feedback(active->id, f);
        }
        if (t >= active->goal.duration()) {
          server->succeed(active->id, result(Codes::SUCCESSFUL, ""));
          node.count("goals_succeeded");
          node.log().info("goal {} succeeded after {:.2f} s", dds::to_string(active->id), t);
          active.reset();
          ended = true;
        }
      }
    }
    message.name(state.joints);
    message.position().assign(state.positions.data(), state.positions.data() + state.positions.size());
    message.velocity().assign(velocities.data(), velocities.data() + velocities.size());
    lock.unlock();
    message.header().stamp(dds::stamp_now());
    writer.write(message);
    node.count("joint_states_published");
    return ended;
  }

  dds::Node& node;
  SimControllerParams params;
  std::shared_ptr<const robot::RobotModel> model;
  dds::Writer<sensor_msgs::msg::JointStatePubSubType> writer;
  std::mutex mutex;
  ControllerState state;       // guarded by mutex
  Eigen::VectorXd velocities;  // guarded by mutex
  std::optional<Active> active, incoming;
  std::vector<dds::GoalId> preempted;  // accepted goals replaced before they began
  Eigen::VectorXd q, qd;
  std::uint64_t ticks = 0;
  Clock::time_point next_tick = Clock::now();
  sensor_msgs::msg::JointState message;
  std::optional<dds::ActionServer<Action>> server;  // last: its handlers use everything above
};

SimControllerNode::SimControllerNode(const SimControllerParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("sim_controller", options);
  impl_ = std::make_unique<SimControllerNodeState>(*node_, params);
  node_->log().info("robot '{}': {} joints on {} at {:.0f} Hz; serving {} (start tolerance {})",
                    impl_->model->name(), impl_->state.joints.size(), params.joint_states_topic, params.rate,
                    params.action, params.start_tolerance);
}

SimControllerNode::~SimControllerNode() = default;

std::uint64_t SimControllerNode::run(std::uint64_t max_goals) {
  impl_->next_tick = std::chrono::steady_clock::now();
  return dds::run_frames(*node_, stop_, max_goals, [this] { return impl_->tick(); });
}

}  // namespace afford::sim_controller
