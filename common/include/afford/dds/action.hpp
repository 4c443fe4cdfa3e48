// ROS 2 actions over DDS, on the wire as rmw_fastrtps_cpp and rcl_action put them: the action
// /ctrl/follow_joint_trajectory is
//  - three services (service.hpp): /ctrl/follow_joint_trajectory/_action/send_goal (the goal
//    with its UUID -> accepted and the acceptance stamp), .../_action/get_result (UUID -> the
//    final status and the result, answered when the goal ends) and .../_action/cancel_goal
//    (action_msgs/srv/CancelGoal);
//  - two topics: rt/ctrl/follow_joint_trajectory/_action/feedback (the goal's UUID and its
//    feedback, ROS 2's default QoS) and .../_action/status (action_msgs/msg/GoalStatusArray of
//    every goal the server knows, reliable and transient local, keep last 1).
// An action type is a traits struct naming the fastddsgen type supports of its wire types (see
// FollowJointTrajectoryAction in follow_joint_trajectory.hpp).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "action_msgs/msg/GoalStatusArrayPubSubTypes.h"
#include "action_msgs/srv/CancelGoalPubSubTypes.h"
#include "afford/dds/service.hpp"

namespace afford::dds {

using GoalId = std::array<std::uint8_t, 16>;

// A random version-4 UUID, as rclcpp's action client makes for every goal.
GoalId random_goal_id();
// "1b4e28ba-2fa1-11d2-883f-0016d3cca427".
std::string to_string(const GoalId& id);

// action_msgs/msg/GoalStatus's codes.
enum class GoalStatus : std::int8_t {
  Unknown = 0,
  Accepted = 1,
  Executing = 2,
  Canceling = 3,
  Succeeded = 4,
  Canceled = 5,
  Aborted = 6,
};
const char* to_string(GoalStatus status);
// The system clock now, as a ROS 2 stamp.
builtin_interfaces::msg::Time stamp_now();
inline bool terminal(GoalStatus s) {
  return s == GoalStatus::Succeeded || s == GoalStatus::Canceled || s == GoalStatus::Aborted;
}

// The topic and service names of action `action` ("/ctrl/follow_joint_trajectory" ->
// "/ctrl/follow_joint_trajectory/_action/send_goal", ...).
std::string action_part(const std::string& action, const char* part);

// The server side of an action. `accept` decides on each new goal (false rejects it); accepted
// goals are then the caller's to carry out, on its own thread: executing(), feedback(), and one
// of succeed(), abort() or canceled() at the end. A cancel request marks a goal Canceling and
// calls `cancel`; the caller then ends it with canceled(). Ended goals keep their result for
// get_result for `result_keep` (rcl_action keeps them 15 min by default).
template <class Action>
class ActionServer {
 public:
  using Goal = typename Action::Goal;
  using Result = typename Action::Result;
  using Feedback = typename Action::Feedback;
  struct Handlers {
    std::function<bool(const GoalId&, const Goal&)> accept;
    std::function<void(const GoalId&)> cancel;
  };

  ActionServer(Participant& participant, const std::string& action, Handlers handlers,
               std::chrono::seconds result_keep = std::chrono::seconds(900))
      : action_(action),
        handlers_(std::move(handlers)),
        result_keep_(result_keep),
        status_(participant, action_part(action, "status"), "action_status"),
        feedback_(participant, action_part(action, "feedback"), "service"),
        send_goal_(
            participant, action_part(action, "send_goal"),
            [this](const RequestId& id, typename Action::SendGoalRequest::type& r) { on_send_goal(id, r); }),
        get_result_(participant, action_part(action, "get_result"),
                    [this](const RequestId& id, typename Action::GetResultRequest::type& r) {
                      on_get_result(id, r);
                    }),
        cancel_(participant, action_part(action, "cancel_goal"),
                [this](const RequestId& id, action_msgs::srv::CancelGoal_Request& r) { on_cancel(id, r); }) {
    publish_status();
  }

  void executing(const GoalId& id) { set_status(id, GoalStatus::Executing, nullptr); }
  void feedback(const GoalId& id, const Feedback& feedback) {
    typename Action::FeedbackMessage::type message;
    message.goal_id().uuid(id);
    message.feedback(feedback);
    feedback_.write(message);
  }
  void succeed(const GoalId& id, const Result& result) { set_status(id, GoalStatus::Succeeded, &result); }
  void abort(const GoalId& id, const Result& result) { set_status(id, GoalStatus::Aborted, &result); }
  void canceled(const GoalId& id, const Result& result) { set_status(id, GoalStatus::Canceled, &result); }
  GoalStatus status(const GoalId& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = goals_.find(id);
    return it == goals_.end() ? GoalStatus::Unknown : it->second.status;
  }
  const std::string& action() const { return action_; }

 private:
  struct GoalState {
    builtin_interfaces::msg::Time accepted;
    std::chrono::steady_clock::time_point ended;
    GoalStatus status = GoalStatus::Accepted;
    std::optional<Result> result;
    std::vector<RequestId> waiting;  // get_result requests answered when the goal ends
  };

  void on_send_goal(const RequestId& request, typename Action::SendGoalRequest::type& r) {
    const GoalId id = r.goal_id().uuid();
    typename Action::SendGoalResponse::type response;
    response.stamp(stamp_now());
    // The goal is known (Accepted) before the handler decides, so that the caller may act on it
    // (executing(), succeed()) from the moment it accepts. A goal id already in use is refused,
    // as rcl_action does.
    bool fresh = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      prune();
      fresh = goals_.count(id) == 0;
      if (fresh) goals_[id].accepted = response.stamp();
    }
    bool accepted = false;
    try {
      accepted = fresh && handlers_.accept && handlers_.accept(id, r.goal());
    } catch (const std::exception&) {
      accepted = false;  // a handler that throws rejects the goal
    }
    if (fresh && !accepted) {
      std::lock_guard<std::mutex> lock(mutex_);
      goals_.erase(id);
    }
    response.accepted(accepted);
    send_goal_.reply(request, response);
    if (accepted) publish_status();
  }

  void on_get_result(const RequestId& request, typename Action::GetResultRequest::type& r) {
    typename Action::GetResultResponse::type response;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = goals_.find(r.goal_id().uuid());
      if (it != goals_.end() && !it->second.result) {
        it->second.waiting.push_back(request);
        return;
      }
      // An unknown goal gets STATUS_UNKNOWN and an empty result, as from rcl_action.
      response.status(static_cast<std::int8_t>(it == goals_.end() ? GoalStatus::Unknown : it->second.status));
      if (it != goals_.end()) response.result(*it->second.result);
    }
    get_result_.reply(request, response);
  }

  void on_cancel(const RequestId& request, action_msgs::srv::CancelGoal_Request& r) {
    action_msgs::srv::CancelGoal_Response response;
    const GoalId& id = r.goal_info().goal_id().uuid();
    const bool any_id = id == GoalId{};
    const auto& stamp = r.goal_info().stamp();
    const bool any_time = stamp.sec() == 0 && stamp.nanosec() == 0;
    std::vector<GoalId> canceling;
    bool found = false, terminated = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& [gid, g] : goals_) {
        const bool by_id = !any_id && gid == id;
        // CancelGoal.srv: a zero id and a zero stamp cancel all goals; a stamp, those accepted
        // at or before it (besides the goal named).
        const bool by_time =
            (any_id && any_time) || (!any_time && std::make_pair(g.accepted.sec(), g.accepted.nanosec()) <=
                                                      std::make_pair(stamp.sec(), stamp.nanosec()));
        if (!by_id && !by_time) continue;
        found = true;
        if (terminal(g.status)) {
          terminated = terminated || by_id;
          continue;
        }
        g.status = GoalStatus::Canceling;
        canceling.push_back(gid);
        action_msgs::msg::GoalInfo info;
        info.goal_id().uuid(gid);
        info.stamp(g.accepted);
        response.goals_canceling().push_back(info);
      }
    }
    namespace Codes = action_msgs::srv::CancelGoal_Response_Constants;
    response.return_code(!canceling.empty()  ? Codes::ERROR_NONE
                         : terminated        ? Codes::ERROR_GOAL_TERMINATED
                         : !found && !any_id ? Codes::ERROR_UNKNOWN_GOAL_ID
                                             : Codes::ERROR_NONE);
    cancel_.reply(request, response);
    if (!canceling.empty()) publish_status();
    if (handlers_.cancel) {
      for (const auto& gid : canceling) handlers_.cancel(gid);
    }
  }

  void set_status(const GoalId& id, GoalStatus status, const Result* result) {
    std::vector<RequestId> waiting;
    typename Action::GetResultResponse::type response;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = goals_.find(id);
      if (it == goals_.end() || it->second.result) return;  // unknown, or ended already
      if (status == GoalStatus::Executing && it->second.status == GoalStatus::Canceling) return;
      it->second.status = status;
      if (result != nullptr) {
        it->second.result = *result;
        it->second.ended = std::chrono::steady_clock::now();
        waiting.swap(it->second.waiting);
        response.status(static_cast<std::int8_t>(status));
        response.result(*result);
      }
    }
    publish_status();
    for (const auto& request : waiting) get_result_.reply(request, response);
  }

  // Drops the goals that ended more than result_keep ago. Called with mutex_ held.
  void prune() {
    const auto now = std::chrono::steady_clock::now();
    for (auto it = goals_.begin(); it != goals_.end();) {
      it = it->second.result && now - it->second.ended > result_keep_ ? goals_.erase(it) : std::next(it);
    }
  }

  void publish_status() {
    action_msgs::msg::GoalStatusArray array;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [gid, g] : goals_) {
        action_msgs::msg::GoalStatus s;
        s.goal_info().goal_id().uuid(gid);
        s.goal_info().stamp(g.accepted);
        s.status(static_cast<std::int8_t>(g.status));
        array.status_list().push_back(s);
      }
    }
    std::lock_guard<std::mutex> lock(status_mutex_);
    status_.write(array);
  }

  std::string action_;
  Handlers handlers_;
  std::chrono::seconds result_keep_;
  mutable std::mutex mutex_;
  std::mutex status_mutex_;
  std::map<GoalId, GoalState> goals_;
  Writer<action_msgs::msg::GoalStatusArrayPubSubType> status_;
  Writer<typename Action::FeedbackMessage> feedback_;
  ServiceServer<typename Action::SendGoalRequest, typename Action::SendGoalResponse> send_goal_;
  ServiceServer<typename Action::GetResultRequest, typename Action::GetResultResponse> get_result_;
  ServiceServer<action_msgs::srv::CancelGoal_RequestPubSubType,
                action_msgs::srv::CancelGoal_ResponsePubSubType>
      cancel_;
};

// The client side of an action: calls that wait for the server's answer until a deadline, and
// the goals' feedback and status as they come.
template <class Action>
class ActionClient {
 public:
  using Goal = typename Action::Goal;
  using Result = typename Action::Result;
  using Feedback = typename Action::Feedback;
  using Clock = std::chrono::steady_clock;
  struct Answer {
    bool accepted = false;
    builtin_interfaces::msg::Time stamp;
  };
  struct Outcome {
    GoalStatus status = GoalStatus::Unknown;
    Result result;
  };

  ActionClient(Participant& participant, const std::string& action)
      : action_(action),
        send_goal_(participant, action_part(action, "send_goal")),
        get_result_(participant, action_part(action, "get_result")),
        cancel_(participant, action_part(action, "cancel_goal")),
        feedback_(participant, action_part(action, "feedback"), "service",
                  [this](typename Action::FeedbackMessage::type& m, const auto&) {
                    std::function<void(const GoalId&, const Feedback&)> f;
                    {
                      std::lock_guard<std::mutex> lock(mutex_);
                      f = on_feedback_;
                    }
                    if (f) f(m.goal_id().uuid(), m.feedback());
                  }),
        status_(participant, action_part(action, "status"), "action_status",
                [this](action_msgs::msg::GoalStatusArray& m, const auto&) {
                  std::lock_guard<std::mutex> lock(mutex_);
                  for (const auto& s : m.status_list())
                    statuses_[s.goal_info().goal_id().uuid()] = GoalStatus(s.status());
                }) {}

  // Whether a server's three services have matched this client (goals sent before that are lost).
  bool server_ready() const {
    return send_goal_.server_ready() && get_result_.server_ready() && cancel_.server_ready();
  }
  // Sends goal `id`; the server's answer, or nullopt when none came before `deadline`.
  std::optional<Answer> send_goal(const GoalId& id, const Goal& goal, Clock::time_point deadline) {
    typename Action::SendGoalRequest::type request;
    request.goal_id().uuid(id);
    request.goal(goal);
    const auto sequence = send_goal_.send(request);
    if (!sequence) return std::nullopt;
    auto response = send_goal_.wait(*sequence, deadline);
    if (!response) {
      send_goal_.forget(*sequence);
      return std::nullopt;
    }
    return Answer{response->accepted(), response->stamp()};
  }
  // The goal's final status and result, or nullopt when they did not come before `deadline`.
  std::optional<Outcome> get_result(const GoalId& id, Clock::time_point deadline) {
    typename Action::GetResultRequest::type request;
    request.goal_id().uuid(id);
    const auto sequence = get_result_.send(request);
    if (!sequence) return std::nullopt;
    auto response = get_result_.wait(*sequence, deadline);
    if (!response) {
      get_result_.forget(*sequence);
      return std::nullopt;
    }
    return Outcome{GoalStatus(response->status()), response->result()};
  }
  // Asks the server to cancel goal `id`; its answer (return_code and the goals canceling), or
  // nullopt when none came before `deadline`.
  std::optional<action_msgs::srv::CancelGoal_Response> cancel_goal(const GoalId& id,
                                                                   Clock::time_point deadline) {
    action_msgs::srv::CancelGoal_Request request;
    request.goal_info().goal_id().uuid(id);
    const auto sequence = cancel_.send(request);
    if (!sequence) return std::nullopt;
    auto response = cancel_.wait(*sequence, deadline);
    if (!response) cancel_.forget(*sequence);
    return response;
  }
  // The last status the server published for goal `id` (Unknown before any).
  GoalStatus status(const GoalId& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = statuses_.find(id);
    return it == statuses_.end() ? GoalStatus::Unknown : it->second;
  }
  void on_feedback(std::function<void(const GoalId&, const Feedback&)> f) {
    std::lock_guard<std::mutex> lock(mutex_);
    on_feedback_ = std::move(f);
  }
  const std::string& action() const { return action_; }

 private:
  std::string action_;
  ServiceClient<typename Action::SendGoalRequest, typename Action::SendGoalResponse> send_goal_;
  ServiceClient<typename Action::GetResultRequest, typename Action::GetResultResponse> get_result_;
  ServiceClient<action_msgs::srv::CancelGoal_RequestPubSubType,
                action_msgs::srv::CancelGoal_ResponsePubSubType>
      cancel_;
  mutable std::mutex mutex_;
  std::map<GoalId, GoalStatus> statuses_;
  std::function<void(const GoalId&, const Feedback&)> on_feedback_;
  Reader<typename Action::FeedbackMessage> feedback_;
  Reader<action_msgs::msg::GoalStatusArrayPubSubType> status_;
};

}  // namespace afford::dds
