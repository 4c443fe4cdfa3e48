#include "afford/dds/participant.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/removal_guard.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"

#ifndef AFFORD_DEFAULT_QOS_FILE
#error "AFFORD_DEFAULT_QOS_FILE must be defined by the build"
#endif

namespace afford::dds {

using namespace eprosima::fastdds::dds;

std::string ros_to_dds_topic(const std::string& ros_topic) {
  if (ros_topic.size() < 2 || ros_topic[0] != '/' || ros_topic.back() == '/' ||
      ros_topic.find("//") != std::string::npos) {
    throw InvalidInput("topic '" + ros_topic + "' is not an absolute ROS 2 topic name (e.g. /afford/x)");
  }
  for (char c : ros_topic) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '/';
    if (!ok) throw InvalidInput("topic '" + ros_topic + "' contains '" + std::string(1, c) + "'");
  }
  return "rt" + ros_topic;
}

std::string resolve_qos_file(const std::string& configured) {
  if (!configured.empty()) return configured;
  for (const char* name : {"AFFORD_QOS_FILE", "FASTRTPS_DEFAULT_PROFILES_FILE"}) {
    const char* env = std::getenv(name);
    if (env != nullptr && env[0] != '\0') return env;
  }
  return AFFORD_DEFAULT_QOS_FILE;
}

namespace {

// AFFORD_FASTDDS_LOG=warning|info turns up Fast DDS's own log (errors only by default), e.g. to
// see the security handshakes: AFFORD_FASTDDS_LOG=info.
void apply_fastdds_log_level() {
  const char* env = std::getenv("AFFORD_FASTDDS_LOG");
  if (env == nullptr || env[0] == '\0') return;
  const std::string level = env;
  using eprosima::fastdds::dds::Log;
  if (level == "info") {
    Log::SetVerbosity(Log::Kind::Info);
  } else if (level == "warning") {
    Log::SetVerbosity(Log::Kind::Warning);
  } else if (level == "error") {
    Log::SetVerbosity(Log::Kind::Error);
  } else {
    throw InvalidInput("AFFORD_FASTDDS_LOG='" + level + "' is not one of error, warning, info");
  }
}

}  // namespace

void load_qos_file(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(path) != 0) return;
  if (loaded.empty()) apply_fastdds_log_level();
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw InvalidInput(path +
                       ": cannot load Fast DDS XML profiles (missing file or invalid XML; "
                       "Fast DDS logged the details above)");
  }
  loaded.insert(path);
}

int resolve_domain_id(int configured) {
  if (configured >= 0) {
    if (configured > 232) {
      throw InvalidInput("domain_id " + std::to_string(configured) + " is out of range 0..232");
    }
    return configured;
  }
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env == nullptr || env[0] == '\0') return 0;
  char* end = nullptr;
  const long value = std::strtol(env, &end, 10);
  if (*end != '\0' || value < 0 || value > 232) {
    throw InvalidInput(std::string("ROS_DOMAIN_ID='") + env + "' is not a domain id in 0..232");
  }
  return static_cast<int>(value);
}

namespace {

std::string from_environment(const std::string& configured, const char* variable) {
  if (!configured.empty()) return configured;
  const char* env = std::getenv(variable);
  return env == nullptr ? std::string() : std::string(env);
}

}  // namespace

ParticipantOptions component_participant(ParticipantOptions options, const std::string& component) {
  if (options.name == "afford") options.name = "afford_" + component;
  if (from_environment(options.enclave, "ROS_SECURITY_ENCLAVE").empty())
    options.enclave = "/afford/" + component;
  return options;
}

std::vector<std::pair<std::string, std::string>> security_properties(const std::string& keystore_option,
                                                                     const std::string& enclave_option) {
  const std::string keystore = from_environment(keystore_option, "ROS_SECURITY_KEYSTORE");
  const std::string enclave = from_environment(enclave_option, "ROS_SECURITY_ENCLAVE");
  if (keystore.empty()) {
    throw InvalidInput(
        "a secure participant needs a keystore: --keystore DIR (or keystore: in YAML, or "
        "ROS_SECURITY_KEYSTORE); launch_scripts/security.sh create DIR makes one");
  }
  if (enclave.empty() || enclave[0] != '/' || enclave.find("..") != std::string::npos) {
    throw InvalidInput("enclave '" + enclave + "' is not an absolute enclave name like /afford/perception");
  }
  // Fast DDS takes file:// URIs; an absolute path keeps a relative keystore valid wherever it runs.
  const std::string dir =
      std::filesystem::absolute(keystore + "/enclaves" + enclave).lexically_normal().string();
  const std::pair<const char*, const char*> files[] = {
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", "identity_ca.cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", "cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", "key.pem"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", "permissions_ca.cert.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", "governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", "permissions.p7s"},
  };
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [property, file] : files) {
    const std::string path = dir + "/" + file;
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
      std::fclose(f);
    } else {
      throw InvalidInput(path + ": cannot read the enclave's " + file + " (keystore '" + keystore +
                         "', enclave '" + enclave + "'; launch_scripts/security.sh enclave adds one)");
    }
    out.emplace_back(property, "file://" + path);
  }
  return out;
}

namespace {

// True when the participant QoS names a security plugin (a profile like "secure").
bool uses_security(const DomainParticipantQos& qos) {
  for (const auto& p : qos.properties().properties()) {
    if (p.name() == "dds.sec.auth.plugin" || p.name() == "dds.sec.access.plugin" ||
        p.name() == "dds.sec.crypto.plugin") {
      return true;
    }
  }
  return false;
}

// AFFORD_PEERS="10.0.0.2,10.0.0.3:7412" adds unicast initial peers (cross-host profile), so the
// same XML serves any set of hosts.
void add_initial_peers_from_environment(DomainParticipantQos& qos) {
  const char* env = std::getenv("AFFORD_PEERS");
  if (env == nullptr || env[0] == '\0') return;
  std::stringstream list(env);
  std::string item;
  while (std::getline(list, item, ',')) {
    if (item.empty()) continue;
    eprosima::fastrtps::rtps::Locator_t locator;
    std::string address = item;
    const auto colon = item.find(':');
    if (colon != std::string::npos) {
      address = item.substr(0, colon);
      locator.port = static_cast<std::uint32_t>(std::stoul(item.substr(colon + 1)));
    }
    if (!eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, address)) {
      throw InvalidInput("AFFORD_PEERS: '" + item + "' is not an IPv4 address[:port]");
    }
    qos.wire_protocol().builtin.initialPeersList.push_back(locator);
  }
}

// ROS_DISCOVERY_SERVER="10.0.0.1:11811;10.0.0.2:11811" (ROS 2's variable; position i is server id
// i, as `fastdds discovery -i i` numbers them) replaces the discovery_client profile's servers.
void use_discovery_servers_from_environment(DomainParticipantQos& qos) {
  const char* env = std::getenv("ROS_DISCOVERY_SERVER");
  if (env == nullptr || env[0] == '\0') return;
  eprosima::fastdds::rtps::RemoteServerList_t servers;
  if (!eprosima::fastdds::rtps::load_environment_server_info(env, servers)) {
    throw InvalidInput(std::string("ROS_DISCOVERY_SERVER='") + env +
                       "' is not a ';'-separated list of ip:port (an empty item skips a server id)");
  }
  qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers = servers;
}

}  // namespace

void Participant::PeerListener::on_participant_discovery(
    DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  const auto prefix = info.info.m_guid.guidPrefix;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::DISCOVERED_PARTICIPANT) {
    ++discovered;
    if (!secure_) known_.push_back(prefix);
  } else if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
    --discovered;
    if (info.status == Status::REMOVED_PARTICIPANT) ++removed;
    known_.erase(std::remove(known_.begin(), known_.end(), prefix), known_.end());
  }
}

bool Participant::PeerListener::knows(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::find(known_.begin(), known_.end(), prefix) != known_.end();
}

bool Participant::authenticated(const Participant& other) const {
  return peer_listener_.knows(other.participant_->guid().guidPrefix);
}

#if HAVE_SECURITY
void Participant::PeerListener::onParticipantAuthentication(
    DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
    ++authorized;
    std::lock_guard<std::mutex> lock(mutex_);
    known_.push_back(info.guid.guidPrefix);
    return;
  }
  ++unauthorized;
  std::ostringstream guid;
  guid << info.guid;
  afford::log::get(name_)->warn(
      "DDS Security refused participant {} (not secured, or its identity or "
      "permissions do not verify against this keystore's CAs, or its handshake failed)",
      guid.str());
}
#endif

PeerCounts Participant::peers() const {
  return {peer_listener_.discovered.load(), peer_listener_.authorized.load(),
          peer_listener_.unauthorized.load(), peer_listener_.removed.load(), removals_dropped_->load()};
}

// The ROS 2 graph entry of this participant (announce_node). The writer is a plain DataWriter,
// not a Writer, which would register itself as an endpoint of the node.
struct Participant::Graph {
  std::mutex mutex;  // taken before endpoints_mutex_
  DataWriter* writer = nullptr;
  std::string node_namespace, node_name;
};

Participant::Participant(const ParticipantOptions& options)
    : peer_listener_(options.name), graph_(std::make_unique<Graph>()) {
  qos_file_ = resolve_qos_file(options.qos_file);
  load_qos_file(qos_file_);
  domain_id_ = resolve_domain_id(options.domain_id);

  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos = factory->get_default_participant_qos();
  const std::string profile = options.realtime ? "realtime" : options.transport;
  if (options.realtime) endpoint_prefix_ = "realtime.";
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw InvalidInput(qos_file_ + ": no participant profile named '" + profile +
                       "' (expected shm_udp, loopback, cross_host, discovery_client, secure or realtime)");
  }
  qos.name(options.name);
  const bool secure = uses_security(qos);
  secure_ = secure;
  peer_listener_.secure_ = secure;
  if (secure || !options.intraprocess) {
    // Secured participants of one process talk through the transports, not Fast DDS's
    // intra-process delivery, which 2.9 also uses between secured participants, for their
    // builtin security endpoints too. With it, the nine secured participants of the one-process
    // pipeline took 60-250 s before every pair exchanged data (a monitor in another process was
    // served all along); without it, 14-20 s on a quiet machine. The setting is process-wide and
    // made before the first secured participant exists, so every match between secured
    // participants of the process uses it.
    auto settings = eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
    if (settings.intraprocess_delivery != eprosima::fastrtps::INTRAPROCESS_OFF) {
      settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
    }
  }
  if (secure) {
    for (const auto& [name, value] : security_properties(options.keystore, options.enclave)) {
      qos.properties().properties().emplace_back(name, value);
    }
    if (options.guard_removals) {
      for (auto& transport : qos.transport().user_transports) {
        if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPTransportDescriptor>(transport)) {
          transport = guard_participant_removals(transport, removals_dropped_);
        }
      }
    }
  }
  add_initial_peers_from_environment(qos);
  if (profile == "discovery_client") use_discovery_servers_from_environment(qos);
  participant_ = factory->create_participant(static_cast<DomainId_t>(domain_id_), qos, &peer_listener_,
                                             StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error(
        "cannot create a DDS participant on domain " + std::to_string(domain_id_) + " with profile '" +
        profile + "'" +
        (secure
             ? " (DDS Security refused the enclave's identity, governance or permissions: a certificate or "
               "document not signed by its CA, or permissions not granting this domain; Fast DDS logged why "
               "above)"
             : ""));
  }
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create a DDS publisher or subscriber");
  }
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(graph_->mutex);
    graph_->writer = nullptr;  // deleted with the contained entities below
  }
  participant_->set_listener(nullptr);
  // Writers and readers are owned by Writer/Reader objects, which must be gone by now.
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Topic& Participant::topic(const std::string& dds_topic, TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(dds_topic);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name()) {
      throw InvalidInput("topic " + dds_topic + " already has type " + it->second->get_type_name() +
                         ", not " + type.get_type_name());
    }
    return *it->second;
  }
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register type " + type_name);
  }
  Topic* topic = participant_->create_topic(dds_topic, type_name, TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create topic " + dds_topic);
  topics_.emplace(dds_topic, topic);
  return *topic;
}

void Participant::add_endpoint(const std::string& ros_topic, bool writer, const EndpointCounters* counters,
                               const eprosima::fastrtps::rtps::GUID_t& guid) {
  {
    std::lock_guard<std::mutex> lock(endpoints_mutex_);
    endpoints_.push_back({ros_topic, writer, counters, guid});
  }
  publish_graph();
}

void Participant::remove_endpoint(const EndpointCounters* counters) {
  {
    std::lock_guard<std::mutex> lock(endpoints_mutex_);
    endpoints_.erase(std::remove_if(endpoints_.begin(), endpoints_.end(),
                                    [&](const Endpoint& e) { return e.counters == counters; }),
                     endpoints_.end());
  }
  publish_graph();
}

namespace {
// rmw_fastrtps's GID of an entity: its GUID (prefix, then entity id) in the first 16 bytes.
rmw_dds_common::msg::Gid to_gid(const eprosima::fastrtps::rtps::GUID_t& guid) {
  rmw_dds_common::msg::Gid gid;
  gid.data().fill(0);
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), gid.data().begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), gid.data().begin() + 12);
  return gid;
}
}  // namespace

void Participant::announce_node(const std::string& node_namespace, const std::string& node_name) {
  {
    std::lock_guard<std::mutex> lock(graph_->mutex);
    graph_->node_namespace = node_namespace;
    graph_->node_name = node_name;
    if (graph_->writer == nullptr) {
      Topic& t =
          topic("ros_discovery_info",
                TypeSupport(new CheckedType<rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>()));
      DataWriterQos qos = publisher_->get_default_datawriter_qos();
      qos.reliability().kind = RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 1;
      graph_->writer = publisher_->create_datawriter(&t, qos);
      if (graph_->writer == nullptr) {
        afford::log::get("dds")->warn(
            "{}{}: cannot publish ros_discovery_info (not granted by the enclave's permissions?); the node "
            "is not "
            "in the ROS 2 graph",
            node_namespace == "/" ? "/" : node_namespace + "/", node_name);
        return;
      }
    }
  }
  publish_graph();
}

void Participant::publish_graph() {
  std::lock_guard<std::mutex> lock(graph_->mutex);
  if (graph_->writer == nullptr) return;
  rmw_dds_common::msg::ParticipantEntitiesInfo info;
  info.gid(to_gid(participant_->guid()));
  rmw_dds_common::msg::NodeEntitiesInfo node;
  node.node_namespace(graph_->node_namespace);
  node.node_name(graph_->node_name);
  {
    std::lock_guard<std::mutex> endpoints_lock(endpoints_mutex_);
    for (const auto& e : endpoints_)
      (e.writer ? node.writer_gid_seq() : node.reader_gid_seq()).push_back(to_gid(e.guid));
  }
  info.node_entities_info_seq().push_back(std::move(node));
  graph_->writer->write(&info);
}

std::vector<EndpointStatus> Participant::endpoints() const {
  std::lock_guard<std::mutex> lock(endpoints_mutex_);
  std::vector<EndpointStatus> out;
  for (const auto& e : endpoints_) {
    out.push_back({e.topic, e.writer, e.counters->deadlines_missed.load(), e.counters->liveliness_lost.load(),
                   e.counters->samples_lost.load(), e.counters->undecodable.load(),
                   e.counters->matched.load()});
  }
  return out;
}

DataWriterQos writer_qos(Participant& participant, const std::string& profile) {
  const std::string name = participant.endpoint_profile_prefix() + profile;
  DataWriterQos qos = participant.publisher().get_default_datawriter_qos();
  if (participant.publisher().get_datawriter_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK) {
    throw InvalidInput(participant.qos_file() + ": no data_writer profile named '" + name + "'");
  }
  return qos;
}

DataReaderQos reader_qos(Participant& participant, const std::string& profile) {
  const std::string name = participant.endpoint_profile_prefix() + profile;
  DataReaderQos qos = participant.subscriber().get_default_datareader_qos();
  if (participant.subscriber().get_datareader_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK) {
    throw InvalidInput(participant.qos_file() + ": no data_reader profile named '" + name + "'");
  }
  return qos;
}

}  // namespace afford::dds
