#include "afford/dds/service.hpp"

namespace afford::dds {

std::string service_request_topic(const std::string& service) {
  // ros_to_dds_topic checks the name; rmw_fastrtps puts "rq" and "Request" around it.
  return "rq" + ros_to_dds_topic(service).substr(2) + "Request";
}

std::string service_reply_topic(const std::string& service) {
  return "rr" + ros_to_dds_topic(service).substr(2) + "Reply";
}

namespace detail {

std::int64_t to_int64(const eprosima::fastrtps::rtps::SequenceNumber_t& s) {
  return (static_cast<std::int64_t>(s.high) << 32) | static_cast<std::int64_t>(s.low);
}

eprosima::fastrtps::rtps::SequenceNumber_t to_sequence_number(std::int64_t n) {
  eprosima::fastrtps::rtps::SequenceNumber_t s;
  s.high = static_cast<std::int32_t>((static_cast<std::uint64_t>(n) >> 32) & 0xFFFFFFFFu);
  s.low = static_cast<std::uint32_t>(static_cast<std::uint64_t>(n) & 0xFFFFFFFFu);
  return s;
}

bool is_reader(const eprosima::fastrtps::rtps::GUID_t& guid) { return (guid.entityId.value[3] & 0x04) != 0; }

using namespace eprosima::fastdds::dds;

ServiceEndpoints::ServiceEndpoints(Participant& participant, const std::string& service, bool client,
                                   TypeSupport request_type, TypeSupport reply_type,
                                   const std::string& qos_profile)
    : participant_(participant), service_(service) {
  auto& requests = participant.topic(service_request_topic(service), request_type);
  auto& replies = participant.topic(service_reply_topic(service), reply_type);
  // Only the match statuses until listen(): their handlers are this class's own.
  writer_ = participant.publisher().create_datawriter(
      client ? &requests : &replies, writer_qos(participant, qos_profile),
      static_cast<DataWriterListener*>(this), StatusMask::publication_matched());
  reader_ = participant.subscriber().create_datareader(
      client ? &replies : &requests, reader_qos(participant, qos_profile),
      static_cast<DataReaderListener*>(this), StatusMask::subscription_matched());
  if (writer_ == nullptr || reader_ == nullptr) {
    throw std::runtime_error(
        "cannot create the " +
        std::string(client ? "request writer and reply reader" : "reply writer and request reader") +
        " of service " + service);
  }
  const char* written = client ? " (request)" : " (reply)";
  const char* read = client ? " (reply)" : " (request)";
  participant_.add_endpoint(service + read, false, &reader_counters_, reader_->guid());
  participant_.add_endpoint(service + written, true, &writer_counters_, writer_->guid());
}

ServiceEndpoints::~ServiceEndpoints() {
  unlisten();
  participant_.remove_endpoint(&writer_counters_);
  participant_.remove_endpoint(&reader_counters_);
  participant_.publisher().delete_datawriter(writer_);
  participant_.subscriber().delete_datareader(reader_);
}

void ServiceEndpoints::listen() {
  writer_->set_listener(static_cast<DataWriterListener*>(this), StatusMask::all());
  reader_->set_listener(static_cast<DataReaderListener*>(this), StatusMask::all());
}

void ServiceEndpoints::unlisten() {
  reader_->set_listener(nullptr);
  writer_->set_listener(nullptr);
}

void ServiceEndpoints::on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& status) {
  reader_counters_.matched = status.current_count;
}

void ServiceEndpoints::on_publication_matched(DataWriter*, const PublicationMatchedStatus& status) {
  writer_counters_.matched = status.current_count;
  eprosima::fastrtps::rtps::GUID_t reader;
  eprosima::fastrtps::rtps::iHandle2GUID(reader, status.last_subscription_handle);
  {
    std::lock_guard<std::mutex> lock(matched_mutex_);
    if (status.current_count_change > 0) matched_readers_.insert(reader);
    if (status.current_count_change < 0) matched_readers_.erase(reader);
  }
  matched_cv_.notify_all();
}

bool ServiceEndpoints::wait_matched(const eprosima::fastrtps::rtps::GUID_t& reader,
                                    std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(matched_mutex_);
  return matched_cv_.wait_for(lock, timeout, [&] { return matched_readers_.count(reader) != 0; });
}

}  // namespace detail

}  // namespace afford::dds
