// The DDS node runtime: a participant made from a named profile of qos/afford_qos.xml, and
// typed writers and readers that apply ROS 2's topic naming (/afford/x -> rt/afford/x) and a
// named QoS profile (sensor_stream, state, command, status).
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "afford/dds/ports.hpp"

namespace afford::dds {

// "/afford/x" -> "rt/afford/x" (ROS 2's mapping; rmw_fastrtps does the same).
// Throws InvalidInput for names that are not absolute ROS topic names.
std::string ros_to_dds_topic(const std::string& ros_topic);

struct ParticipantOptions {
  // Participant profile in the QoS file: shm_udp (default), loopback, cross_host,
  // discovery_client, secure.
  std::string transport = "shm_udp";
  // DDS domain; -1 reads ROS_DOMAIN_ID, else 0 (as ROS 2 does).
  int domain_id = -1;
  // QoS XML; empty reads AFFORD_QOS_FILE, then FASTRTPS_DEFAULT_PROFILES_FILE, then the
  // qos/afford_qos.xml of the source tree this was built from.
  std::string qos_file;
  // Participant name as shown by discovery tools.
  std::string name = "afford";
  // The real-time profile: the participant profile "realtime" (shared memory only) and the
  // "realtime.<profile>" endpoint profiles (deadline, liveliness, preallocated history) in place
  // of transport and the plain endpoint profiles.
  bool realtime = false;
  // DDS Security (profiles that name the security plugins, e.g. "secure"): the keystore
  // (launch_scripts/security.sh; empty reads ROS_SECURITY_KEYSTORE) and this participant's
  // enclave in it (empty reads ROS_SECURITY_ENCLAVE; a Node falls back to /afford/<component>).
  std::string keystore;
  std::string enclave;
  // Fast DDS's intra-process delivery between the participants of this process. false turns it
  // off process-wide, before this participant is made (DDS Security always does): samples then
  // go through the transports, as between processes.
  bool intraprocess = true;
  // Under DDS Security: drop unauthenticated participant removals (SPDP disposes) arriving over
  // UDP, which Fast DDS 2.9.1 would obey (removal_guard.hpp). Off only to show the attack.
  bool guard_removals = true;

  template <class Visitor>
  void visit(Visitor& v) {
    v("transport", transport, "participant profile: shm_udp, loopback, cross_host, discovery_client");
    v("realtime", realtime, "real-time QoS: SHM-only participant and realtime.* endpoint profiles");
    v("domain_id", domain_id, "DDS domain; -1 = ROS_DOMAIN_ID or 0");
    v("qos_file", qos_file, "Fast DDS XML profiles; empty = AFFORD_QOS_FILE or the built-in one");
    v("keystore", keystore, "DDS Security keystore (transport secure); empty = ROS_SECURITY_KEYSTORE");
    v("enclave", enclave, "enclave in the keystore; empty = ROS_SECURITY_ENCLAVE or /afford/<component>");
  }
};

// The QoS file actually used for `options` (see ParticipantOptions::qos_file).
std::string resolve_qos_file(const std::string& configured);
// Loads a QoS XML file into Fast DDS once per process and path. Throws InvalidInput on failure.
void load_qos_file(const std::string& path);
// The options of `component`'s participant: named afford_<component> (unless named otherwise)
// and, when secured, in the enclave /afford/<component> unless the options or
// ROS_SECURITY_ENCLAVE name one (launch_scripts/security.sh makes one per component).
ParticipantOptions component_participant(ParticipantOptions options, const std::string& component);

// The files of `enclave` in `keystore` (SROS2's layout: KEYSTORE/enclaves/<enclave>/cert.pem, ...)
// as the builtin security plugins' properties. Empty arguments read ROS_SECURITY_KEYSTORE and
// ROS_SECURITY_ENCLAVE. Throws InvalidInput naming what is missing.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& keystore,
                                                                     const std::string& enclave);
// The domain id `configured` resolves to (see ParticipantOptions::domain_id).
int resolve_domain_id(int configured);

// Communication status counters of one endpoint, for ComponentStatus.
struct EndpointCounters {
  std::atomic<std::uint64_t> samples{0};
  std::atomic<std::uint64_t> callback_errors{0};
  std::atomic<std::uint64_t> deadlines_missed{0};
  std::atomic<std::uint64_t> liveliness_lost{0};
  std::atomic<std::uint64_t> samples_lost{0};
  std::atomic<std::uint64_t> undecodable{0};  // samples dropped because they do not deserialize
  std::atomic<int> matched{0};                // remote endpoints matched now
};

// One endpoint's counters as a snapshot, with what the endpoint is.
struct EndpointStatus {
  std::string topic;
  bool writer = false;
  std::uint64_t deadlines_missed = 0, liveliness_lost = 0, samples_lost = 0, undecodable = 0;
  int matched = 0;
};

// What a participant has learnt of the others on its domain: discovered, and under DDS Security
// authenticated (the handshake completed and the permissions were accepted) or refused.
struct PeerCounts {
  int discovered = 0;                  // remote participants known now
  int authorized = 0;                  // handshakes completed, in total
  int unauthorized = 0;                // handshakes or permissions refused, in total
  int removed = 0;                     // participants removed on their (or a spoofed) announcement of leaving
  std::uint64_t removals_dropped = 0;  // unauthenticated removals dropped (guard_removals)
};

namespace detail {
// Counted by CheckedType::deserialize for every sample that does not deserialize, on the thread
// that takes it. Fast DDS 2.9 removes such a sample from the reader's history inside
// take_next_sample and goes on to the next one without telling anyone (ReadTakeCommand), so
// Reader reads this count around every take to report what was dropped.
inline thread_local std::uint64_t undecodable_in_take = 0;
}  // namespace detail

// The fastddsgen type support with a deserialize that cannot throw. The generated code returns
// false for a truncated payload, but lets Fast CDR's other exceptions (BadParamException for a
// bool byte other than 0 or 1) out of Fast DDS's reader thread, which terminates the process:
// one malformed sample from anyone on the domain would kill the component (found by
// fuzz_point_cloud2). Here such a sample does not deserialize: Fast DDS drops it, Reader counts it.
template <class PubSubType>
class CheckedType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSubType::deserialize(payload, data);
    } catch (const std::exception&) {
      // Fast CDR's exceptions (std::exceptions), and std::bad_alloc / length_error from a
      // sequence length the payload cannot hold.
    }
    if (!ok) ++detail::undecodable_in_take;
    return ok;
  }
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant& get() { return *participant_; }
  eprosima::fastdds::dds::Publisher& publisher() { return *publisher_; }
  eprosima::fastdds::dds::Subscriber& subscriber() { return *subscriber_; }
  int domain_id() const { return domain_id_; }
  const std::string& qos_file() const { return qos_file_; }

  // The topic `dds_topic` of type `type`, created (and the type registered) on first use.
  eprosima::fastdds::dds::Topic& topic(const std::string& dds_topic,
                                       eprosima::fastdds::dds::TypeSupport type);

  // "realtime." with the realtime option, else "": the prefix of every endpoint profile name.
  const std::string& endpoint_profile_prefix() const { return endpoint_prefix_; }

  // Writers and readers register their counters here, so that the node reports them, and their
  // GUIDs, so that ros_discovery_info names them.
  void add_endpoint(const std::string& ros_topic, bool writer, const EndpointCounters* counters,
                    const eprosima::fastrtps::rtps::GUID_t& guid);
  void remove_endpoint(const EndpointCounters* counters);
  // Makes the participant a ROS 2 node in the ROS 2 graph (`ros2 node list`, `ros2 node info`),
  // as rmw_fastrtps_cpp does: rmw_dds_common/msg/ParticipantEntitiesInfo on the DDS topic
  // ros_discovery_info (reliable, transient local, keep last 1) with the participant's GID, the
  // node's name and namespace and the GIDs of its readers and writers, published again whenever
  // one is added or removed. A participant whose permissions do not grant the topic logs a
  // warning and goes on without it.
  void announce_node(const std::string& node_namespace, const std::string& node_name);
  std::vector<EndpointStatus> endpoints() const;
  // Whether the participant is secured, and what it knows of its peers.
  bool secure() const { return secure_; }
  PeerCounts peers() const;
  // Under DDS Security: whether this participant has authenticated `other` (its handshake with
  // it completed and its permissions were accepted). Without security: whether it discovered it.
  bool authenticated(const Participant& other) const;

 private:
  // Discovery and authentication events of the participant, counted (and refusals logged).
  class PeerListener : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    explicit PeerListener(std::string name) : name_(std::move(name)) {}
    void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                  eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
    void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                     eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif
    std::atomic<int> discovered{0}, authorized{0}, unauthorized{0}, removed{0};
    bool knows(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;

   private:
    std::string name_;
    mutable std::mutex mutex_;
    std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> known_;  // discovered (open) or authorized (secure)
    bool secure_ = false;
    friend class Participant;
  };
  PeerListener peer_listener_;
  bool secure_ = false;
  std::shared_ptr<std::atomic<std::uint64_t>> removals_dropped_ =
      std::make_shared<std::atomic<std::uint64_t>>(0);
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::mutex mutex_;
  struct Endpoint {
    std::string topic;
    bool writer;
    const EndpointCounters* counters;
    eprosima::fastrtps::rtps::GUID_t guid;
  };
  struct Graph;
  std::unique_ptr<Graph> graph_;
  void publish_graph();
  std::vector<Endpoint> endpoints_;
  mutable std::mutex endpoints_mutex_;
  std::string endpoint_prefix_;
  int domain_id_ = 0;
  std::string qos_file_;
};

// Writer QoS of a named profile; throws InvalidInput when the profile does not exist. With the
// participant's realtime option, "realtime.<profile>" is used instead.
eprosima::fastdds::dds::DataWriterQos writer_qos(Participant& participant, const std::string& profile);
eprosima::fastdds::dds::DataReaderQos reader_qos(Participant& participant, const std::string& profile);

// A typed data writer. PubSubType is the fastddsgen type support, e.g.
// sensor_msgs::msg::PointCloud2PubSubType.
template <class PubSubType>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  using Message = typename PubSubType::type;

  // On a port of the project (afford/dds/ports.hpp): its topic and profile, its type checked.
  Writer(Participant& participant, const Port<PubSubType>& port)
      : Writer(participant, port.topic, port.qos) {}
  Writer(Participant& participant, const std::string& ros_topic, const std::string& qos_profile)
      : participant_(participant), ros_topic_(ros_topic) {
    auto& topic = participant.topic(ros_to_dds_topic(ros_topic),
                                    eprosima::fastdds::dds::TypeSupport(new CheckedType<PubSubType>()));
    writer_ = participant.publisher().create_datawriter(&topic, writer_qos(participant, qos_profile), this,
                                                        eprosima::fastdds::dds::StatusMask::all());
    if (writer_ == nullptr) {
      throw std::runtime_error("cannot create a writer on " + ros_topic + " with QoS profile '" +
                               qos_profile + "'");
    }
    participant_.add_endpoint(ros_topic_, true, &counters_, writer_->guid());
  }
  ~Writer() override {
    participant_.remove_endpoint(&counters_);
    writer_->set_listener(nullptr);
    participant_.publisher().delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // False when Fast DDS refused the sample (e.g. history full on a reliable topic).
  bool write(Message& message) {
    const bool ok = writer_->write(&message);
    if (ok) counters_.samples++;
    return ok;
  }
  // Kept by the listener, so that asking takes no Fast DDS lock: get_publication_matched_status
  // takes the writer's mutex, and a caller holding a lock its own reader callbacks also take
  // (while Fast DDS holds that mutex to call them) would deadlock.
  std::size_t matched_readers() const {
    return static_cast<std::size_t>(std::max(0, counters_.matched.load()));
  }
  const std::string& ros_topic() const { return ros_topic_; }
  EndpointCounters& counters() { return counters_; }
  eprosima::fastdds::dds::DataWriter& get() { return *writer_; }

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
    counters_.matched = status.current_count;
  }
  void on_offered_deadline_missed(
      eprosima::fastdds::dds::DataWriter*,
      const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& status) override {
    counters_.deadlines_missed = static_cast<std::uint64_t>(status.total_count);
  }
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                          const eprosima::fastdds::dds::LivelinessLostStatus& status) override {
    counters_.liveliness_lost = static_cast<std::uint64_t>(status.total_count);
  }

  Participant& participant_;
  std::string ros_topic_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  EndpointCounters counters_;
};

// What went wrong with a sample a Reader took; either way the reader keeps going.
enum class ReaderFault {
  CallbackThrew,  // the callback threw: `what` is the exception's message
  Undecodable,    // the sample does not deserialize as the topic's type (malformed CDR): dropped
};
// Called with the topic, the fault and a description.
using ErrorHandler =
    std::function<void(const std::string& topic, ReaderFault fault, const std::string& what)>;

// A typed data reader calling `callback` for every valid sample, from Fast DDS's listener
// thread. The sample object is reused between calls (no allocation per sample once its
// buffers have grown); the callback may move data out of it. Exceptions thrown by the
// callback are caught, counted and passed to `on_error`; so are the samples that do not
// deserialize (malformed CDR), which Fast DDS drops before the callback.
template <class PubSubType>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using Message = typename PubSubType::type;
  using Callback = std::function<void(Message&, const eprosima::fastdds::dds::SampleInfo&)>;

  Reader(Participant& participant, const Port<PubSubType>& port, Callback callback,
         ErrorHandler on_error = {})
      : Reader(participant, port.topic, port.qos, std::move(callback), std::move(on_error)) {}
  Reader(Participant& participant, const std::string& ros_topic, const std::string& qos_profile,
         Callback callback, ErrorHandler on_error = {})
      : participant_(participant),
        ros_topic_(ros_topic),
        callback_(std::move(callback)),
        on_error_(std::move(on_error)) {
    auto& topic = participant.topic(ros_to_dds_topic(ros_topic),
                                    eprosima::fastdds::dds::TypeSupport(new CheckedType<PubSubType>()));
    reader_ = participant.subscriber().create_datareader(&topic, reader_qos(participant, qos_profile), this,
                                                         eprosima::fastdds::dds::StatusMask::all());
    if (reader_ == nullptr) {
      throw std::runtime_error("cannot create a reader on " + ros_topic + " with QoS profile '" +
                               qos_profile + "'");
    }
    participant_.add_endpoint(ros_topic_, false, &counters_, reader_->guid());
  }
  ~Reader() override {
    participant_.remove_endpoint(&counters_);
    reader_->set_listener(nullptr);
    participant_.subscriber().delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Kept by the listener: get_subscription_matched_status takes the reader's mutex, which Fast
  // DDS holds while it calls on_data_available; asking it while holding a lock the callback
  // takes deadlocked afford_pipeline's observer.
  std::size_t matched_writers() const {
    return static_cast<std::size_t>(std::max(0, counters_.matched.load()));
  }
  // Whether the writer of `publication_handle` (SampleInfo::publication_handle) is matched now.
  bool writer_matched(const eprosima::fastrtps::rtps::InstanceHandle_t& publication_handle) const {
    std::lock_guard<std::mutex> lock(matched_mutex_);
    return std::find(matched_handles_.begin(), matched_handles_.end(), publication_handle) !=
           matched_handles_.end();
  }
  const std::string& ros_topic() const { return ros_topic_; }
  EndpointCounters& counters() { return counters_; }
  eprosima::fastdds::dds::DataReader& get() { return *reader_; }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (true) {
      detail::undecodable_in_take = 0;
      const bool taken = reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK;
      if (const std::uint64_t dropped = detail::undecodable_in_take; dropped > 0) {
        counters_.undecodable += dropped;
        if (on_error_) {
          on_error_(ros_topic_, ReaderFault::Undecodable,
                    "dropped " + std::to_string(dropped) + " sample(s) that do not deserialize as " +
                        reader->type().get_type_name() + " (malformed CDR; " +
                        std::to_string(counters_.undecodable.load()) + " so far)");
        }
      }
      if (!taken) break;
      if (!info.valid_data) continue;
      counters_.samples++;
      try {
        callback_(sample_, info);
      } catch (const std::exception& e) {
        counters_.callback_errors++;
        if (on_error_) on_error_(ros_topic_, ReaderFault::CallbackThrew, e.what());
      } catch (...) {
        counters_.callback_errors++;
        if (on_error_) on_error_(ros_topic_, ReaderFault::CallbackThrew, "unknown exception");
      }
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    counters_.matched = status.current_count;
    std::lock_guard<std::mutex> lock(matched_mutex_);
    auto& h = matched_handles_;
    if (status.current_count_change > 0) {
      h.push_back(status.last_publication_handle);
    } else if (status.current_count_change < 0) {
      h.erase(std::remove(h.begin(), h.end(), status.last_publication_handle), h.end());
    }
  }
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override {
    counters_.deadlines_missed = static_cast<std::uint64_t>(status.total_count);
  }
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
    if (status.not_alive_count_change > 0) counters_.liveliness_lost += status.not_alive_count_change;
  }
  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus& status) override {
    counters_.samples_lost = static_cast<std::uint64_t>(status.total_count);
  }

  Participant& participant_;
  std::string ros_topic_;
  Callback callback_;
  ErrorHandler on_error_;
  mutable std::mutex matched_mutex_;
  std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> matched_handles_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  Message sample_;
  EndpointCounters counters_;
};

}  // namespace afford::dds
