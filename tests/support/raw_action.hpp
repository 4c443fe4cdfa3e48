// A FollowJointTrajectory action client and server on plain Fast DDS, written from the ROS 2
// wire mapping of rmw_fastrtps_cpp alone (not afford's runtime, which they test from outside):
// services as rq/<service>Request and rr/<service>Reply of pkg::action::dds_::A_..._Request_ /
// _Response_, a request's reply found by related_sample_identity (the client's reply reader GUID
// and the request's sequence number), the status topic rt/<action>/_action/status. Polling, no
// listeners; for tests only.
#pragma once

#include <fastdds/rtps/common/WriteParams.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "action_msgs/msg/GoalStatusArrayPubSubTypes.h"
#include "action_msgs/srv/CancelGoalPubSubTypes.h"
#include "control_msgs/action/FollowJointTrajectoryPubSubTypes.h"

namespace afford::test::raw {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace fjt = control_msgs::action;
using Clock = std::chrono::steady_clock;
using Uuid = std::array<std::uint8_t, 16>;

inline std::int64_t sequence(const rtps::SequenceNumber_t& s) {
  return (static_cast<std::int64_t>(s.high) << 32) | static_cast<std::int64_t>(s.low);
}

// A participant from an XML profile (the repository's QoS file), with reliable endpoints of
// ROS 2's service QoS (keep last 10, volatile) or its action status QoS (transient local, 1).
class Peer {
 public:
  Peer(const std::string& qos_file, const std::string& profile, int domain) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(qos_file) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("raw: " + qos_file);
    participant_ = factory->create_participant_with_profile(domain, profile);
    if (participant_ == nullptr) throw std::runtime_error("raw: no participant with profile " + profile);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Peer() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  template <class PubSubType>
  fdds::Topic* topic(const std::string& name) {
    fdds::TypeSupport type(new PubSubType());
    if (participant_->find_type(type.get_type_name()).empty()) type.register_type(participant_);
    if (auto* found = participant_->find_topic(name, {0, 0})) return found;
    return participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  template <class PubSubType>
  fdds::DataWriter* writer(const std::string& name, bool latched = false) {
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = latched ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = latched ? 1 : 10;
    return publisher_->create_datawriter(topic<PubSubType>(name), q);
  }
  template <class PubSubType>
  fdds::DataReader* reader(const std::string& name, bool latched = false) {
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = latched ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = latched ? 1 : 10;
    return subscriber_->create_datareader(topic<PubSubType>(name), q);
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

inline bool matched(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count > 0;
}
inline bool matched(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count > 0;
}

// One service's client side: a request writer and a reply reader.
template <class Req, class Rep>
struct Call {
  fdds::DataWriter* request;
  fdds::DataReader* reply;
  Call(Peer& peer, const std::string& service)
      : request(peer.writer<Req>("rq" + service + "Request")),
        reply(peer.reader<Rep>("rr" + service + "Reply")) {}
  bool ready() const { return matched(request) && matched(reply); }
  // Writes `r` naming the reply reader, then takes replies until the one to this request.
  std::optional<typename Rep::type> operator()(typename Req::type& r, Clock::time_point deadline) {
    rtps::WriteParams params;
    params.related_sample_identity().writer_guid() = reply->guid();
    if (!request->write(&r, params)) return std::nullopt;
    const std::int64_t asked = sequence(params.sample_identity().sequence_number());
    typename Rep::type out;
    fdds::SampleInfo info;
    while (Clock::now() < deadline) {
      reply->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000));
      while (reply->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && info.related_sample_identity.writer_guid() == reply->guid() &&
            sequence(info.related_sample_identity.sequence_number()) == asked) {
          return out;
        }
      }
    }
    return std::nullopt;
  }
};

class Client {
 public:
  Client(Peer& peer, const std::string& action)
      : send_goal_(peer, action + "/_action/send_goal"),
        get_result_(peer, action + "/_action/get_result"),
        status_(peer.reader<action_msgs::msg::GoalStatusArrayPubSubType>("rt" + action + "/_action/status",
                                                                         true)) {}
  bool ready() const { return send_goal_.ready() && get_result_.ready(); }
  std::optional<fjt::FollowJointTrajectory_SendGoal_Response> send_goal(
      const Uuid& id, const fjt::FollowJointTrajectory_Goal& g, Clock::time_point deadline) {
    fjt::FollowJointTrajectory_SendGoal_Request r;
    r.goal_id().uuid(id);
    r.goal(g);
    return send_goal_(r, deadline);
  }
  std::optional<fjt::FollowJointTrajectory_GetResult_Response> get_result(const Uuid& id,
                                                                          Clock::time_point deadline) {
    fjt::FollowJointTrajectory_GetResult_Request r;
    r.goal_id().uuid(id);
    return get_result_(r, deadline);
  }
  // The latest status array on the status topic (transient local: the last one written).
  std::optional<action_msgs::msg::GoalStatusArray> status(Clock::time_point deadline) {
    action_msgs::msg::GoalStatusArray out, latest;
    fdds::SampleInfo info;
    bool any = false;
    do {
      status_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000));
      while (status_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) latest = out, any = true;
      }
    } while (!any && Clock::now() < deadline);
    return any ? std::optional<action_msgs::msg::GoalStatusArray>(latest) : std::nullopt;
  }

 private:
  Call<fjt::FollowJointTrajectory_SendGoal_RequestPubSubType,
       fjt::FollowJointTrajectory_SendGoal_ResponsePubSubType>
      send_goal_;
  Call<fjt::FollowJointTrajectory_GetResult_RequestPubSubType,
       fjt::FollowJointTrajectory_GetResult_ResponsePubSubType>
      get_result_;
  fdds::DataReader* status_;
};

// A server that decides each goal with `accept`, ends every accepted goal at once with status
// SUCCEEDED (4) and error_string "raw", and answers get_result (UNKNOWN for goals it does not
// know). With `end_goals` false its goals execute for ever instead: get_result waits unanswered
// and a cancel request is accepted. Its thread polls the request readers.
class Server {
 public:
  Server(Peer& peer, const std::string& action,
         std::function<bool(const fjt::FollowJointTrajectory_Goal&)> accept, bool end_goals = true)
      : accept_(std::move(accept)),
        end_goals_(end_goals),
        goal_requests_(peer.reader<fjt::FollowJointTrajectory_SendGoal_RequestPubSubType>(
            "rq" + action + "/_action/send_goalRequest")),
        goal_replies_(peer.writer<fjt::FollowJointTrajectory_SendGoal_ResponsePubSubType>(
            "rr" + action + "/_action/send_goalReply")),
        result_requests_(peer.reader<fjt::FollowJointTrajectory_GetResult_RequestPubSubType>(
            "rq" + action + "/_action/get_resultRequest")),
        result_replies_(peer.writer<fjt::FollowJointTrajectory_GetResult_ResponsePubSubType>(
            "rr" + action + "/_action/get_resultReply")),
        cancel_requests_(peer.reader<action_msgs::srv::CancelGoal_RequestPubSubType>(
            "rq" + action + "/_action/cancel_goalRequest")),
        cancel_replies_(peer.writer<action_msgs::srv::CancelGoal_ResponsePubSubType>(
            "rr" + action + "/_action/cancel_goalReply")),
        status_(peer.writer<action_msgs::msg::GoalStatusArrayPubSubType>("rt" + action + "/_action/status",
                                                                         true)),
        thread_([this] { loop(); }) {}
  ~Server() {
    stop_ = true;
    thread_.join();
  }
  int goals() const { return goals_; }
  int cancels() const { return cancels_; }

 private:
  // The reply to the request `info` describes: related_sample_identity = (the reader the client
  // named, else its writer; the request's sequence number), once the reply writer has matched.
  template <class Msg>
  void reply(fdds::DataWriter* w, Msg& m, const fdds::SampleInfo& info) {
    rtps::WriteParams params;
    const auto& named = info.related_sample_identity.writer_guid();
    params.related_sample_identity().writer_guid() =
        named != rtps::GUID_t::unknown() ? named : info.sample_identity.writer_guid();
    params.related_sample_identity().sequence_number() = info.sample_identity.sequence_number();
    const auto until = Clock::now() + std::chrono::seconds(10);
    while (!matched(w) && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    w->write(&m, params);
  }
  void loop() {
    fdds::SampleInfo info;
    while (!stop_) {
      goal_requests_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 20000000));
      fjt::FollowJointTrajectory_SendGoal_Request goal;
      while (goal_requests_->take_next_sample(&goal, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        fjt::FollowJointTrajectory_SendGoal_Response r;
        r.accepted(accept_(goal.goal()));
        r.stamp().sec(1);
        if (r.accepted()) {
          ++goals_;
          ended_.push_back(goal.goal_id().uuid());
          action_msgs::msg::GoalStatusArray a;
          for (const auto& id : ended_) {
            action_msgs::msg::GoalStatus s;
            s.goal_info().goal_id().uuid(id);
            s.status(end_goals_ ? 4 : 2);
            a.status_list().push_back(s);
          }
          status_->write(&a);
        }
        reply(goal_replies_, r, info);
      }
      fjt::FollowJointTrajectory_GetResult_Request ask;
      while (result_requests_->take_next_sample(&ask, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        fjt::FollowJointTrajectory_GetResult_Response r;
        const bool known = std::find(ended_.begin(), ended_.end(), ask.goal_id().uuid()) != ended_.end();
        if (known && !end_goals_) continue;  // still executing: no answer yet, nor ever
        r.status(known ? 4 : 0);
        if (known) r.result().error_string("raw");
        reply(result_replies_, r, info);
      }
      action_msgs::srv::CancelGoal_Request cancel;
      while (cancel_requests_->take_next_sample(&cancel, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        action_msgs::srv::CancelGoal_Response r;
        ++cancels_;
        r.return_code(end_goals_ ? 3 : 0);  // ERROR_GOAL_TERMINATED, or ERROR_NONE: canceling
        reply(cancel_replies_, r, info);
      }
    }
  }

  std::function<bool(const fjt::FollowJointTrajectory_Goal&)> accept_;
  bool end_goals_;
  fdds::DataReader* goal_requests_;
  fdds::DataWriter* goal_replies_;
  fdds::DataReader* result_requests_;
  fdds::DataWriter* result_replies_;
  fdds::DataReader* cancel_requests_;
  fdds::DataWriter* cancel_replies_;
  fdds::DataWriter* status_;
  std::vector<Uuid> ended_;
  std::atomic<int> goals_{0}, cancels_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace afford::test::raw
