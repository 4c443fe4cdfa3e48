// ROS 2 services over DDS, on the wire exactly as rmw_fastrtps_cpp (ROS 2's default RMW) puts
// them, so that a ROS 2 client or server on Fast DDS talks to these directly:
//  - the service /x/y is the request topic rq/x/yRequest and the reply topic rr/x/yReply, of the
//    types pkg::srv::dds_::T_Request_ and _Response_ (pkg::action::dds_::A_SendGoal_Request_
//    ... for an action's services), with ROS 2's service QoS (profile "service");
//  - a request is matched to its reply by DDS sample identities: the client writes the request
//    with related_sample_identity.writer_guid set to its reply reader's GUID; the server replies
//    with related_sample_identity = (that reader GUID, the request's sequence number), once its
//    reply writer has matched that reader; the client takes the replies whose related GUID is
//    its reader's (or its request writer's, as older clients and other vendors set it) and
//    pairs them with its requests by sequence number.
// Cross-vendor service calls do not interoperate this way: rmw_cyclonedds carries the request
// id inside the payload instead (ros2/rmw_cyclonedds#184).
#pragma once

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/WriteParams.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "afford/dds/participant.hpp"

namespace afford::dds {

// The DDS topics of the ROS 2 service `service` ("/ctrl/_action/send_goal" ->
// "rq/ctrl/_action/send_goalRequest", "rr/ctrl/_action/send_goalReply"). Throws InvalidInput for
// a name that is not an absolute ROS 2 name.
std::string service_request_topic(const std::string& service);
std::string service_reply_topic(const std::string& service);

// One request as the server saw it (rmw's rmw_request_id_t): whom to answer and which request.
struct RequestId {
  eprosima::fastrtps::rtps::GUID_t client;  // the client's reply reader, or its request writer
  std::int64_t sequence = 0;
};

namespace detail {
std::int64_t to_int64(const eprosima::fastrtps::rtps::SequenceNumber_t& s);
eprosima::fastrtps::rtps::SequenceNumber_t to_sequence_number(std::int64_t n);
// Whether an entity id names a reader (RTPS 9.3.1.2: the reader kinds have bit 0x04 set).
bool is_reader(const eprosima::fastrtps::rtps::GUID_t& guid);

// One side of a service: a writer on one of its two topics and a reader on the other, with
// ROS 2's service QoS, their counters and GUIDs registered with the participant, and the readers
// its writer has matched (from the start: matching may begin before the constructor ends). Data
// reaches the derived class once it attaches itself (listen()), whole.
class ServiceEndpoints : protected eprosima::fastdds::dds::DataReaderListener,
                         protected eprosima::fastdds::dds::DataWriterListener {
 public:
  ServiceEndpoints(const ServiceEndpoints&) = delete;
  ServiceEndpoints& operator=(const ServiceEndpoints&) = delete;
  const std::string& service() const { return service_; }

 protected:
  // `client`: requests written, replies read; else the other way round.
  ServiceEndpoints(Participant& participant, const std::string& service, bool client,
                   eprosima::fastdds::dds::TypeSupport request_type,
                   eprosima::fastdds::dds::TypeSupport reply_type, const std::string& qos_profile);
  ~ServiceEndpoints() override;
  // Attaches this object as both endpoints' listener; unlisten() detaches it (a derived class's
  // destructor calls it before its members go).
  void listen();
  void unlisten();
  // Waits until the writer has matched `reader`; false after `timeout`.
  bool wait_matched(const eprosima::fastrtps::rtps::GUID_t& reader, std::chrono::milliseconds timeout);
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override;
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& status) override;

  Participant& participant_;
  std::string service_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  EndpointCounters writer_counters_, reader_counters_;

 private:
  std::mutex matched_mutex_;
  std::condition_variable matched_cv_;
  std::set<eprosima::fastrtps::rtps::GUID_t> matched_readers_;
};
}  // namespace detail

// The client side of a service. Requests go out with send(); replies are taken on Fast DDS's
// listener thread, kept by sequence number and handed out by wait(), or passed to on_reply.
template <class RequestType, class ResponseType>
class ServiceClient : public detail::ServiceEndpoints {
 public:
  using Request = typename RequestType::type;
  using Response = typename ResponseType::type;
  // Called for every reply to one of this client's requests, with its request's sequence number,
  // on Fast DDS's thread; the reply is then not kept for wait().
  using OnReply = std::function<void(std::int64_t sequence, Response&)>;

  ServiceClient(Participant& participant, const std::string& service, OnReply on_reply = {},
                const std::string& qos_profile = "service")
      : ServiceEndpoints(participant, service, true,
                         eprosima::fastdds::dds::TypeSupport(new CheckedType<RequestType>()),
                         eprosima::fastdds::dds::TypeSupport(new CheckedType<ResponseType>()), qos_profile),
        on_reply_(std::move(on_reply)) {
    listen();
  }
  ~ServiceClient() override { unlisten(); }

  // Whether a server's request reader and reply writer have both matched this client.
  bool server_ready() const {
    return writer_counters_.matched.load() > 0 && reader_counters_.matched.load() > 0;
  }
  // Sends `request`; its sequence number, or nullopt when Fast DDS refused the sample.
  std::optional<std::int64_t> send(Request& request) {
    eprosima::fastrtps::rtps::WriteParams params;
    params.related_sample_identity().writer_guid() = reader_->guid();
    if (!writer_->write(&request, params)) return std::nullopt;
    writer_counters_.samples++;
    return detail::to_int64(params.sample_identity().sequence_number());
  }
  // The reply to request `sequence`, once it has come, waiting for it until `deadline`.
  std::optional<Response> wait(std::int64_t sequence, std::chrono::steady_clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_until(lock, deadline, [&] { return replies_.count(sequence) != 0; })) return std::nullopt;
    Response out = std::move(replies_[sequence]);
    replies_.erase(sequence);
    return out;
  }
  // Forgets a request that will not be waited for (its reply, if it comes, is dropped).
  void forget(std::int64_t sequence) {
    std::lock_guard<std::mutex> lock(mutex_);
    replies_.erase(sequence);
  }
  eprosima::fastrtps::rtps::GUID_t reply_reader_guid() const { return reader_->guid(); }

 private:
  // Replies nobody has claimed yet are kept up to this many (the oldest go first).
  static constexpr std::size_t kKeptReplies = 64;

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    Response response;
    while (reader->take_next_sample(&response, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto& related = info.related_sample_identity;
      // Replies to other clients of the same service come here too: only ours are taken.
      if (related.writer_guid() != reader_->guid() && related.writer_guid() != writer_->guid()) continue;
      reader_counters_.samples++;
      const std::int64_t sequence = detail::to_int64(related.sequence_number());
      if (on_reply_) {
        on_reply_(sequence, response);
        continue;
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        replies_[sequence] = std::move(response);
        order_.push_back(sequence);
        while (order_.size() > kKeptReplies) {
          replies_.erase(order_.front());
          order_.pop_front();
        }
      }
      cv_.notify_all();
    }
  }

  OnReply on_reply_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::int64_t, Response> replies_;
  std::deque<std::int64_t> order_;
};

// The server side of a service: `handler` is called for every request on Fast DDS's listener
// thread with the request's id, and answers it with reply(), then or later (an action's
// get_result is answered when its goal ends).
template <class RequestType, class ResponseType>
class ServiceServer : public detail::ServiceEndpoints {
 public:
  using Request = typename RequestType::type;
  using Response = typename ResponseType::type;
  using Handler = std::function<void(const RequestId&, Request&)>;

  ServiceServer(Participant& participant, const std::string& service, Handler handler,
                const std::string& qos_profile = "service")
      : ServiceEndpoints(participant, service, false,
                         eprosima::fastdds::dds::TypeSupport(new CheckedType<RequestType>()),
                         eprosima::fastdds::dds::TypeSupport(new CheckedType<ResponseType>()), qos_profile),
        handler_(std::move(handler)) {
    listen();
  }
  ~ServiceServer() override { unlisten(); }

  // Answers request `id`. When the client named its reply reader, waits (up to `match_wait`)
  // for this server's reply writer to match it, as rmw_fastrtps does: a reply written before
  // that would reach no one. False when the reader did not match in time or Fast DDS refused
  // the sample.
  bool reply(const RequestId& id, Response& response,
             std::chrono::milliseconds match_wait = std::chrono::milliseconds(2000)) {
    if (detail::is_reader(id.client) && !wait_matched(id.client, match_wait)) return false;
    eprosima::fastrtps::rtps::WriteParams params;
    params.related_sample_identity().writer_guid() = id.client;
    params.related_sample_identity().sequence_number() = detail::to_sequence_number(id.sequence);
    const bool ok = writer_->write(&response, params);
    if (ok) writer_counters_.samples++;
    return ok;
  }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (true) {
      detail::undecodable_in_take = 0;
      const bool taken = reader->take_next_sample(&request_, &info) == ReturnCode_t::RETCODE_OK;
      reader_counters_.undecodable += detail::undecodable_in_take;
      if (!taken) break;
      if (!info.valid_data) continue;
      reader_counters_.samples++;
      RequestId id;
      id.sequence = detail::to_int64(info.sample_identity.sequence_number());
      // The client's reply reader when it named one (rmw_fastrtps's clients do), else its writer.
      const auto& named = info.related_sample_identity.writer_guid();
      id.client =
          named != eprosima::fastrtps::rtps::GUID_t::unknown() ? named : info.sample_identity.writer_guid();
      try {
        handler_(id, request_);
      } catch (const std::exception&) {
        reader_counters_.callback_errors++;  // the handler reports its own errors; the server goes on
      }
    }
  }
  Handler handler_;
  Request request_;
};

}  // namespace afford::dds
