// bench_latency: the latency harness (launch_scripts/latency.sh runs every case and plots them).
//
//   bench_latency pingpong --impl afford|raw --transport intra|shm|udp|peers --csv FILE
//     sensor_msgs/PointCloud2 ping-pong for payloads from 1 KiB to 8 MiB. "afford" goes through our
//     node runtime (dds::Participant, Writer, Reader); "raw" through plain Fast DDS DataWriter,
//     DataReader and listener, with the same QoS profile from the same XML, so the difference is
//     what the runtime adds. intra: both ends in one process; shm: a second process over shared
//     memory only (participant profile realtime); udp: a second process over UDP on 127.0.0.1
//     (profile loopback); peers: --role ping or pong on two hosts (profile cross_host, AFFORD_PEERS).
//     The pong end stamps the sample when it arrives and sends it back whole. Reported: one-way
//     latency (pong's arrival minus ping's send, one host and one clock) and half the round trip
//     (any hosts).
//
//   bench_latency pipeline --seconds S --csv FILE
//     Observes a running pipeline (afford_pipeline --serve, or one process per component): for every
//     output, receive time minus the camera stamp its header carries, per stage and per hop; sends a
//     task every --task-period seconds and measures camera stamp -> reach plan; counts the camera
//     frames perception skipped and the samples lost on reliable topics (ComponentStatus counters);
//     and each stage's own compute time (its component's last-frame counter, sampled from every
//     status after a new frame) beside its hop, so compute, transport and queueing can be told apart.
//
// CSV columns: case,impl,transport,qos,stage,payload_bytes,samples,lost,metric,p50_us,p90_us,p99_us,max_us
#include <fastrtps/utils/IPLocator.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/realtime.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using afford::dds::Participant;
using afford::dds::ParticipantOptions;
using Cloud = sensor_msgs::msg::PointCloud2;
using CloudType = sensor_msgs::msg::PointCloud2PubSubType;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
std::int64_t stamp_ns(const builtin_interfaces::msg::Time& t) {
  return std::int64_t(t.sec()) * 1000000000 + t.nanosec();
}
void set_ns(builtin_interfaces::msg::Time& t, std::int64_t ns) {
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
}

struct Percentiles {
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
};
// Nearest-rank percentiles of `us` (microseconds).
Percentiles percentiles(std::vector<double> us) {
  Percentiles p;
  if (us.empty()) return p;
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(std::ceil(q * us.size())) - 1)];
  };
  p.p50 = at(0.50), p.p90 = at(0.90), p.p99 = at(0.99), p.max = us.back();
  return p;
}

class Csv {
 public:
  explicit Csv(const std::string& path) : path_(path) {
    if (path.empty()) return;
    const bool fresh = !std::ifstream(path).good();
    out_.open(path, std::ios::app);
    if (!out_) throw afford::InvalidInput(path + ": cannot open for appending");
    if (fresh)
      out_ << "case,impl,transport,qos,stage,payload_bytes,samples,lost,metric,p50_us,p90_us,p99_us,max_us\n";
  }
  void row(const std::string& kase, const std::string& impl, const std::string& transport,
           const std::string& qos, const std::string& stage, std::size_t bytes, std::size_t samples,
           std::size_t lost, const std::string& metric, const Percentiles& p) {
    std::printf(
        "%-9s %-6s %-9s %-13s %-22s %9zu B %5zu n %3zu lost %-9s p50 %9.1f  p90 %9.1f  p99 %9.1f  max %9.1f "
        "us\n",
        kase.c_str(), impl.c_str(), transport.c_str(), qos.c_str(), stage.c_str(), bytes, samples, lost,
        metric.c_str(), p.p50, p.p90, p.p99, p.max);
    std::fflush(stdout);
    if (!out_.is_open()) return;
    out_ << kase << ',' << impl << ',' << transport << ',' << qos << ',' << stage << ',' << bytes << ','
         << samples << ',' << lost << ',' << metric << ',' << p.p50 << ',' << p.p90 << ',' << p.p99 << ','
         << p.max << '\n';
    out_.flush();
  }

 private:
  std::string path_;
  std::ofstream out_;
};

// ---------------------------------------------------------------------------------------------
// Ping-pong ends: the same two operations through our runtime or through plain Fast DDS.

using OnCloud = std::function<void(Cloud&)>;

struct End {
  virtual ~End() = default;
  virtual void write(Cloud& m) = 0;
  virtual bool matched() const = 0;
};

class AffordEnd : public End {
 public:
  AffordEnd(const ParticipantOptions& o, const std::string& out_topic, const std::string& in_topic,
            const std::string& qos, OnCloud on)
      : participant_(o),
        writer_(participant_, out_topic, qos),
        reader_(participant_, in_topic, qos, [on](Cloud& m, const fdds::SampleInfo&) { on(m); }) {}
  void write(Cloud& m) override { writer_.write(m); }
  bool matched() const override { return writer_.matched_readers() > 0 && reader_.matched_writers() > 0; }

 private:
  Participant participant_;
  afford::dds::Writer<CloudType> writer_;
  afford::dds::Reader<CloudType> reader_;
};

// Plain Fast DDS: the entities a hand-written application creates, QoS from the same profiles.
class RawEnd : public End, private fdds::DataReaderListener {
 public:
  RawEnd(const ParticipantOptions& o, const std::string& out_topic, const std::string& in_topic,
         const std::string& qos, OnCloud on)
      : on_(std::move(on)) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    afford::dds::load_qos_file(afford::dds::resolve_qos_file(o.qos_file));
    fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
    factory->get_participant_qos_from_profile(o.realtime ? "realtime" : o.transport, pqos);
    if (const char* peers = std::getenv("AFFORD_PEERS"); peers != nullptr && o.transport == "cross_host") {
      // The runtime reads AFFORD_PEERS; a hand-written application lists its peers the same way.
      std::stringstream list(peers);
      std::string address;
      while (std::getline(list, address, ',')) {
        eprosima::fastrtps::rtps::Locator_t l;
        if (eprosima::fastrtps::rtps::IPLocator::setIPv4(l, address))
          pqos.wire_protocol().builtin.initialPeersList.push_back(l);
      }
    }
    participant_ = factory->create_participant(
        static_cast<fdds::DomainId_t>(afford::dds::resolve_domain_id(o.domain_id)), pqos);
    if (participant_ == nullptr) throw std::runtime_error("raw: cannot create the participant");
    fdds::TypeSupport type(new CloudType());
    type.register_type(participant_);
    auto* out = participant_->create_topic("rt" + out_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* in = participant_->create_topic("rt" + in_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    const std::string profile = (o.realtime ? "realtime." : "") + qos;
    fdds::DataWriterQos wqos = publisher_->get_default_datawriter_qos();
    publisher_->get_datawriter_qos_from_profile(profile, wqos);
    fdds::DataReaderQos rqos = subscriber_->get_default_datareader_qos();
    subscriber_->get_datareader_qos_from_profile(profile, rqos);
    writer_ = publisher_->create_datawriter(out, wqos);
    reader_ = subscriber_->create_datareader(in, rqos, this);
    if (writer_ == nullptr || reader_ == nullptr)
      throw std::runtime_error("raw: cannot create the endpoints");
  }
  ~RawEnd() override {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  void write(Cloud& m) override { writer_->write(&m); }
  bool matched() const override {
    fdds::PublicationMatchedStatus pub;
    fdds::SubscriptionMatchedStatus sub;
    writer_->get_publication_matched_status(pub);
    reader_->get_subscription_matched_status(sub);
    return pub.current_count > 0 && sub.current_count > 0;
  }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) on_(sample_);
  }
  OnCloud on_;
  Cloud sample_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

struct PingPongOptions {
  std::string impl = "afford", transport = "intra", role = "both", qos = "state", csv;
  int domain = 90;
  std::vector<std::size_t> sizes = {1024, 16384, 65536, 262144, 1048576, 5000000, 8388608};
  std::size_t samples = 200, warmup = 10;
  afford::dds::RealtimeOptions realtime;  // both ends (the forked pong inherits it)
  double size_budget = 10.0;              // seconds per payload size at most
};

ParticipantOptions participant_options(const PingPongOptions& o) {
  ParticipantOptions p;
  p.domain_id = o.domain;
  if (o.transport == "shm")
    p.realtime = true;  // the shared-memory-only profile
  else if (o.transport == "udp")
    p.transport = "loopback";
  else if (o.transport == "peers")
    p.transport = "cross_host";
  else if (o.transport == "intra")
    p.transport = "shm_udp";
  else
    throw afford::InvalidInput("--transport '" + o.transport + "': expected intra, shm, udp or peers");
  return p;
}

std::unique_ptr<End> make_end(const PingPongOptions& o, bool ping, OnCloud on) {
  const std::string out = ping ? "/afford/bench/ping" : "/afford/bench/pong";
  const std::string in = ping ? "/afford/bench/pong" : "/afford/bench/ping";
  if (o.impl == "afford")
    return std::make_unique<AffordEnd>(participant_options(o), out, in, o.qos, std::move(on));
  if (o.impl == "raw") return std::make_unique<RawEnd>(participant_options(o), out, in, o.qos, std::move(on));
  throw afford::InvalidInput("--impl '" + o.impl + "': expected afford or raw");
}

// The pong end: every ping goes back at once, stamped with its arrival.
std::unique_ptr<End> make_pong(const PingPongOptions& o) {
  auto holder = std::make_shared<End*>(nullptr);
  auto end = make_end(o, false, [holder](Cloud& m) {
    set_ns(m.header().stamp(), now_ns());
    if (*holder != nullptr) (*holder)->write(m);
  });
  *holder = end.get();
  return end;
}

int run_pong(const PingPongOptions& o) {
  auto end = make_pong(o);
  while (!afford::dds::wait_for_shutdown(std::chrono::milliseconds(200))) {
  }
  return 0;
}

// The pong end as a process of its own (this executable again), on the same options.
pid_t spawn_pong(const PingPongOptions& o, char** argv) {
  const pid_t child = fork();
  if (child == 0) {
    const std::string domain = std::to_string(o.domain);
    // Scheduling and affinity are inherited through fork and exec; locked memory is not.
    std::vector<std::string> args = {argv[0],       "pingpong",  "--role", "pong", "--impl",   o.impl,
                                     "--transport", o.transport, "--qos",  o.qos,  "--domain", domain};
    if (o.realtime.lock_memory) args.push_back("--mlockall");
    std::vector<char*> c_args;
    for (auto& a : args) c_args.push_back(a.data());
    c_args.push_back(nullptr);
    execv("/proc/self/exe", c_args.data());
    std::_Exit(127);
  }
  return child;
}

// A PointCloud2 of `bytes` bytes of x y z rgb points.
Cloud ping_cloud(std::size_t bytes) {
  Cloud m;
  m.header().frame_id("0");
  m.height(1);
  m.point_step(16);
  m.width(static_cast<std::uint32_t>(std::max<std::size_t>(1, bytes / 16)));
  m.row_step(m.width() * 16);
  m.fields().resize(4);
  const char* names[] = {"x", "y", "z", "rgb"};
  for (int i = 0; i < 4; ++i)
    m.fields()[i].name(names[i]), m.fields()[i].offset(4 * i), m.fields()[i].datatype(7),
        m.fields()[i].count(1);
  m.data().assign(bytes, 0x5a);
  return m;
}

int run_ping(const PingPongOptions& o, char** argv) {
  Csv csv(o.csv);
  std::optional<pid_t> child;
  std::unique_ptr<End> local_pong;
  if (o.transport == "intra") {
    local_pong = make_pong(o);
  } else if (o.role == "both") {
    child = spawn_pong(o, argv);
  }
  std::mutex mutex;
  std::condition_variable arrived;
  std::uint64_t waiting_for = 0;
  std::int64_t pong_arrival = 0, ping_arrival = 0;
  bool got = false;
  auto end = make_end(o, true, [&](Cloud& m) {
    const std::int64_t t = now_ns();
    std::lock_guard<std::mutex> lock(mutex);
    if (std::strtoull(m.header().frame_id().c_str(), nullptr, 10) != waiting_for) return;  // a late echo
    pong_arrival = stamp_ns(m.header().stamp()), ping_arrival = t, got = true;
    arrived.notify_one();
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!end->matched() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  int status = 0;
  if (!end->matched()) {
    std::fprintf(stderr, "bench_latency: no pong matched within 30 s (%s, %s)\n", o.impl.c_str(),
                 o.transport.c_str());
    status = 1;
  }
  std::uint64_t seq = 0;
  for (std::size_t bytes : o.sizes) {
    if (status != 0 || afford::dds::shutdown_requested()) break;
    Cloud m = ping_cloud(bytes);
    std::vector<double> one_way, rtt_half;
    std::size_t lost = 0;
    const auto started = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < o.warmup + o.samples; ++i) {
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() > o.size_budget &&
          i > o.warmup + 20)
        break;
      std::int64_t sent = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        waiting_for = ++seq;
        got = false;
      }
      m.header().frame_id(std::to_string(seq));
      sent = now_ns();
      set_ns(m.header().stamp(), sent);
      end->write(m);
      std::unique_lock<std::mutex> lock(mutex);
      if (!arrived.wait_for(lock, std::chrono::seconds(2), [&] { return got; })) {
        ++lost;
        continue;
      }
      if (i < o.warmup) continue;
      one_way.push_back((pong_arrival - sent) / 1e3);
      rtt_half.push_back((ping_arrival - sent) / 2e3);
    }
    const std::string tr =
        (o.transport == "peers" ? "netns" : o.transport) + (o.realtime.priority > 0 ? "_rt" : "");
    if (o.transport != "peers")
      csv.row("pingpong", o.impl, tr, o.qos, "one_way", bytes, one_way.size(), lost, "one_way",
              percentiles(one_way));
    csv.row("pingpong", o.impl, tr, o.qos, "rtt_half", bytes, rtt_half.size(), lost, "rtt_half",
            percentiles(rtt_half));
  }
  end.reset();
  local_pong.reset();
  if (child) {
    kill(*child, SIGTERM);
    waitpid(*child, nullptr, 0);
  }
  return status;
}

// ---------------------------------------------------------------------------------------------
// The pipeline, observed from outside.

struct PipelineOptions {
  double seconds = 60.0, warmup = 10.0, task_period = 5.0;
  std::string task = "Bi-Tn", csv, label = "pipeline";
};

struct StageLog {
  std::mutex mutex;
  std::map<std::string, std::map<std::int64_t, std::int64_t>> arrival;  // stage -> camera stamp -> arrival
  std::map<std::string, std::vector<double>> latency_us;                // stage -> arrival - camera stamp
  void add(const std::string& stage, std::int64_t stamp, std::int64_t at) {
    std::lock_guard<std::mutex> lock(mutex);
    arrival[stage].emplace(stamp, at);
    latency_us[stage].push_back((at - stamp) / 1e3);
  }
};

// Each stage's own compute time: the component's counter of its last frame, taken from every
// status message that follows a new frame (one sample a status period).
struct ComputeCounter {
  const char* component;
  const char* counter;
  const char* stage;
  double to_us;
};
constexpr ComputeCounter kCompute[] = {{"perception", "stage_us_total", "primitives", 1.0},
                                       {"affordance_hierarchy", "extract_us", "affordances", 1.0},
                                       {"hypothesis_fusion", "fuse_us", "hypotheses", 1.0},
                                       {"reachability", "score_us", "reachable", 1.0},
                                       {"reach_planner", "plan_ms", "reach_plan", 1000.0}};

// Per hop: the difference between consecutive stages for the same camera frame (only frames that
// reached both). Fusion publishes a frame's hypotheses when the first of its inputs (patches or
// affordances) arrives, so its hop is measured from the patches.
const std::vector<std::pair<std::string, std::string>> kHops = {
    {"camera/points", "primitives"}, {"camera/points", "patches"}, {"primitives", "affordances"},
    {"patches", "hypotheses"},       {"hypotheses", "reachable"},  {"reachable", "reach_plan"}};

// The running pipeline seen from outside: every stage's output stamped on arrival, the tasks sent
// and their plans, the components' status counters; then the report.
class PipelineProbe {
 public:
  PipelineProbe(const PipelineOptions& o, const afford::dds::CommonOptions& common)
      : o_(o), common_(common), node_("bench_latency", [&] {
          auto n = common.node;
          n.status_period = 0.0;
          return n;
        }()) {}

  int run() {
    Csv csv(o_.csv);
    open_readers();
    afford::dds::Writer<afford_msgs::msg::TaskRequestPubSubType> tasks(node_.participant(), "/afford/task",
                                                                       "command");
    double next_task = o_.warmup, last_progress = 0;
    while (elapsed() < o_.seconds && !afford::dds::shutdown_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (o_.task_period > 0 && elapsed() >= next_task) {
        send_task(tasks);
        next_task += o_.task_period;
      }
      if (elapsed() - last_progress >= 10) {
        last_progress = elapsed();
        print_progress();
      }
    }
    report(csv);
    return 0;
  }

 private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }

  auto stage(const std::string& name) {
    return [this, name](auto& m, const fdds::SampleInfo&) {
      if (elapsed() >= o_.warmup) log_.add(name, stamp_ns(m.header().stamp()), now_ns());
    };
  }

  void open_readers() {
    using namespace afford_msgs::msg;
    auto& p = node_.participant();
    points_.emplace(p, "/afford/camera/points", "sensor_stream", stage("camera/points"));
    primitives_.emplace(p, "/afford/primitives", "state", stage("primitives"));
    patches_.emplace(p, "/afford/patches", "state", stage("patches"));
    occupancy_.emplace(p, "/afford/occupancy", "state", stage("occupancy"));
    affordances_.emplace(p, "/afford/affordances", "state", stage("affordances"));
    hypotheses_.emplace(p, "/afford/hypotheses", "state", stage("hypotheses"));
    reachable_.emplace(p, "/afford/reachable", "state", stage("reachable"));
    plans_.emplace(p, "/afford/reach_plan", "command",
                   [this](ReachPlan& m, const fdds::SampleInfo&) { on_plan(m); });
    statuses_.emplace(p, "/afford/status", "status",
                      [this](ComponentStatus& m, const fdds::SampleInfo&) { on_status(m); });
  }

  void on_plan(const afford_msgs::msg::ReachPlan& m) {
    const std::int64_t t = now_ns();
    const std::string id = m.request_id().substr(0, m.request_id().find('#'));
    std::lock_guard<std::mutex> lock(plans_mutex_);
    const auto it = task_sent_.find(id);
    if (it == task_sent_.end()) return;
    if (m.status() == afford_msgs::msg::ReachPlan_Constants::SUCCESS) {
      log_.add("reach_plan", stamp_ns(m.header().stamp()), t);
      task_to_plan_us_.push_back((t - it->second) / 1e3);
      ++plans_ok_;
      task_sent_.erase(it);
    } else if (m.request_id() == id) {
      ++plans_failed_;
      task_sent_.erase(it);
    }
  }

  void on_status(const afford_msgs::msg::ComponentStatus& m) {
    std::lock_guard<std::mutex> lock(status_mutex_);
    auto& c = status_[m.component_name()];
    std::map<std::string, std::uint64_t> before = c;
    for (const auto& k : m.counters()) c[k.name()] = k.value();
    for (const auto& k : kCompute) {
      if (m.component_name() != k.component || !c.count(k.counter) || elapsed() < o_.warmup) continue;
      // A new frame since the last status: frames_processed moved (or, without it, the value).
      const char* progress = c.count("frames_processed") ? "frames_processed" : k.counter;
      if (before.count(progress) && before[progress] == c[progress]) continue;
      compute_us_[k.stage].push_back(double(c[k.counter]) * k.to_us);
    }
  }

  void send_task(afford::dds::Writer<afford_msgs::msg::TaskRequestPubSubType>& tasks) {
    afford_msgs::msg::TaskRequest t;
    t.header().frame_id("world");
    afford::dds::set_stamp(t.header().stamp(), std::chrono::system_clock::now());
    t.request_id("latency-" + std::to_string(++task_index_));
    t.affordance_label(o_.task);
    {
      std::lock_guard<std::mutex> lock(plans_mutex_);
      task_sent_[t.request_id()] = now_ns();
    }
    tasks.write(t);
  }

  void print_progress() {
    // The fusion's state size (its `hypotheses` counter), beside the soak's memory samples.
    std::string tracked;
    {
      std::lock_guard<std::mutex> slock(status_mutex_);
      const auto f = status_.find("hypothesis_fusion");
      if (f != status_.end() && f->second.count("hypotheses")) {
        tracked = ", " + std::to_string(f->second.at("hypotheses")) + " hypotheses tracked";
      }
    }
    std::lock_guard<std::mutex> lock(log_.mutex);
    std::printf("[bench_latency] %.0f s: %zu clouds, %zu primitives, %zu reachable, %zu plans%s\n", elapsed(),
                log_.latency_us["camera/points"].size(), log_.latency_us["primitives"].size(),
                log_.latency_us["reachable"].size(), plans_ok_, tracked.c_str());
    std::fflush(stdout);
  }

  // The hop `from` -> `to` of every camera frame that reached both [us]. Under log_.mutex.
  std::vector<double> hop(const std::string& from, const std::string& to) {
    std::vector<double> d;
    for (const auto& [stamp, at] : log_.arrival[to]) {
      const auto f = log_.arrival[from].find(stamp);
      if (f != log_.arrival[from].end()) d.push_back((at - f->second) / 1e3);
    }
    return d;
  }

  void report(Csv& csv) {
    const std::string transport =
        common_.node.participant.realtime ? "realtime" : common_.node.participant.transport;
    std::lock_guard<std::mutex> lock(log_.mutex);
    // Per stage: camera stamp -> arrival here; per hop; task -> plan.
    for (const char* s : {"camera/points", "primitives", "patches", "occupancy", "affordances", "hypotheses",
                          "reachable", "reach_plan"}) {
      csv.row(o_.label, "afford", transport, "profiles", s, 0, log_.latency_us[s].size(), 0, "from_camera",
              percentiles(log_.latency_us[s]));
    }
    for (const auto& [from, to] : kHops) {
      const auto d = hop(from, to);
      csv.row(o_.label, "afford", transport, "profiles", from + "->" + to, 0, d.size(), 0, "hop",
              percentiles(d));
    }
    csv.row(o_.label, "afford", transport, "command", "task->reach_plan", 0, task_to_plan_us_.size(),
            plans_failed_, "task", percentiles(task_to_plan_us_));
    report_compute(csv, transport);
    report_losses();
  }

  // Compute beside transport and queueing: a stage's latency from the camera is the stages before
  // it plus its hop, and its hop is its own compute plus the wait for it. Under log_.mutex.
  void report_compute(Csv& csv, const std::string& transport) {
    const auto p50_p99 = [](const std::vector<double>& v) {
      const auto q = percentiles(v);
      char text[64];
      std::snprintf(text, sizeof(text), "%.1f / %.1f", q.p50 / 1e3, q.p99 / 1e3);
      return std::string(text);
    };
    std::lock_guard<std::mutex> slock(status_mutex_);
    std::printf("[bench_latency] %-12s %22s %22s\n", "stage", "compute p50 / p99 ms", "hop p50 / p99 ms");
    for (const auto& k : kCompute) {
      const auto& samples = compute_us_[k.stage];
      csv.row(o_.label, "afford", transport, "profiles", k.stage, 0, samples.size(), 0, "compute",
              percentiles(samples));
      std::string hop_text = "-";
      for (const auto& [from, to] : kHops) {
        if (to != k.stage) continue;
        const auto d = hop(from, to);
        if (!d.empty()) hop_text = p50_p99(d);
        break;
      }
      std::printf("[bench_latency] %-12s %22s %22s\n", k.stage,
                  samples.empty() ? "-" : p50_p99(samples).c_str(), hop_text.c_str());
    }
  }

  // Frames perception skipped (newest-first under load), tasks never answered and samples lost
  // on any reader. Under log_.mutex.
  void report_losses() {
    const std::size_t clouds = log_.arrival["camera/points"].size();
    const std::size_t perceived = log_.arrival["primitives"].size();
    std::printf(
        "[bench_latency] camera frames seen %zu, perceived %zu (%.0f%% skipped by perception under load); "
        "plans %zu ok, %zu failed\n",
        clouds, perceived, clouds ? 100.0 * (1.0 - double(perceived) / clouds) : 0.0, plans_ok_,
        plans_failed_);
    {
      // A task still unanswered long after it was sent is a lost command (execution planning
      // answers every task, planned or failed, within its task_timeout, 20 s by default, plus a
      // budget).
      std::lock_guard<std::mutex> plock(plans_mutex_);
      const std::int64_t cutoff = now_ns() - static_cast<std::int64_t>(40e9);
      std::size_t old_unanswered = 0;
      for (const auto& [id, sent_ns] : task_sent_) old_unanswered += sent_ns < cutoff ? 1 : 0;
      std::printf(
          "[bench_latency] tasks sent %d, answered %zu, unanswered %zu of which sent over 40 s before the "
          "end "
          "%zu\n",
          task_index_, plans_ok_ + plans_failed_, task_sent_.size(), old_unanswered);
    }
    std::lock_guard<std::mutex> slock(status_mutex_);
    std::uint64_t lost_total = 0;
    for (const auto& [component, counters] : status_) {
      for (const auto& [name, value] : counters) {
        if (name.rfind("samples_lost ", 0) == 0 && value > 0) {
          std::printf("[bench_latency] %s: %s = %llu\n", component.c_str(), name.c_str(),
                      static_cast<unsigned long long>(value));
        }
      }
      const auto it = counters.find("samples_lost");
      if (it != counters.end()) lost_total += it->second;
    }
    std::printf(
        "[bench_latency] samples lost, all components' readers: %llu (best-effort camera frames included)\n",
        static_cast<unsigned long long>(lost_total));
  }

  const PipelineOptions& o_;
  const afford::dds::CommonOptions& common_;
  afford::dds::Node node_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  StageLog log_;
  std::optional<afford::dds::Reader<CloudType>> points_;
  std::optional<afford::dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType>> primitives_;
  std::optional<afford::dds::Reader<afford_msgs::msg::SurfacePatchArrayPubSubType>> patches_;
  std::optional<afford::dds::Reader<octomap_msgs::msg::OctomapPubSubType>> occupancy_;
  std::optional<afford::dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType>> affordances_;
  std::optional<afford::dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType>> hypotheses_, reachable_;
  std::optional<afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType>> plans_;
  std::optional<afford::dds::Reader<afford_msgs::msg::ComponentStatusPubSubType>> statuses_;

  std::mutex plans_mutex_;
  std::map<std::string, std::int64_t> task_sent_;
  std::vector<double> task_to_plan_us_;
  std::size_t plans_ok_ = 0, plans_failed_ = 0;
  int task_index_ = 0;
  std::mutex status_mutex_;
  std::map<std::string, std::map<std::string, std::uint64_t>> status_;  // component -> counters
  std::map<std::string, std::vector<double>> compute_us_;               // stage -> samples
};

int run_pipeline(const PipelineOptions& o, const afford::dds::CommonOptions& common) {
  return PipelineProbe(o, common).run();
}

std::size_t parse_size(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  const std::string unit = end;
  const double scale = unit.empty() || unit == "B" ? 1
                       : unit == "KiB"             ? 1024
                       : unit == "MiB"             ? 1048576
                       : unit == "kB"              ? 1e3
                       : unit == "MB"              ? 1e6
                                                   : -1;
  if (end == s.c_str() || scale < 0 || v <= 0)
    throw afford::InvalidInput("payload size '" + s + "': expected e.g. 1KiB, 64KiB, 5MB, 8MiB");
  return static_cast<std::size_t>(v * scale);
}

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{
      "bench_latency: DDS latency of afford's node runtime against plain Fast DDS (pingpong), and of the "
      "whole "
      "pipeline from the camera stamp to every stage and to the reach plan (pipeline). "
      "launch_scripts/latency.sh runs "
      "every case, with Cyclone's ddsperf, and plots them."};
  app.require_subcommand(1);
  afford::dds::CommonOptions common;
  PingPongOptions po;
  std::vector<std::string> sizes;
  auto* pp = app.add_subcommand("pingpong", "PointCloud2 ping-pong, 1 KiB to 8 MiB");
  pp->add_option("--impl", po.impl, "afford (our runtime) or raw (plain Fast DDS)")->capture_default_str();
  pp->add_option("--transport", po.transport, "intra, shm, udp, or peers (cross_host with AFFORD_PEERS)")
      ->capture_default_str();
  pp->add_option("--role", po.role,
                 "both (ping forks its pong process), ping (the pong runs elsewhere) or pong")
      ->capture_default_str();
  pp->add_option("--qos", po.qos,
                 "endpoint QoS profile: state (reliable), sensor_stream (best effort), command")
      ->capture_default_str();
  pp->add_option("--domain", po.domain, "DDS domain")->capture_default_str();
  pp->add_option("--sizes", sizes, "payload sizes (default 1KiB 16KiB 64KiB 256KiB 1MiB 5MB 8MiB)");
  pp->add_option("--samples", po.samples, "round trips per size")->capture_default_str();
  pp->add_option("--size-budget", po.size_budget, "seconds per size at most")->capture_default_str();
  pp->add_option("--csv", po.csv, "append the figures to this CSV file");
  pp->add_option("--rt-priority", po.realtime.priority,
                 "SCHED_FIFO priority of both ends (0: normal scheduling)");
  pp->add_option("--cpu-affinity", po.realtime.cpus, "CPUs of both ends, e.g. 1 or 0-1");
  pp->add_flag("--mlockall", po.realtime.lock_memory, "lock both ends' memory");
  PipelineOptions pl;
  auto* pipe =
      app.add_subcommand("pipeline", "observe a running pipeline: camera stamp -> every stage -> reach plan");
  afford::dds::add_common_options(*pipe, common);
  pipe->add_option("--seconds", pl.seconds, "observe this long")->capture_default_str();
  pipe->add_option("--warmup", pl.warmup, "ignore the first seconds")->capture_default_str();
  pipe->add_option("--task", pl.task, "affordance label of the tasks sent")->capture_default_str();
  pipe->add_option("--task-period", pl.task_period, "send a task this often [s] (0: none)")
      ->capture_default_str();
  pipe->add_option("--label", pl.label, "the CSV's case column")->capture_default_str();
  pipe->add_option("--csv", pl.csv, "append the figures to this CSV file");
  if (const auto exit_code = app.parse(argc, argv)) return *exit_code;
  try {
    afford::log::set_level(pipe->parsed() ? common.log_level : "warn");
    afford::dds::install_shutdown_handlers();
    if (pp->parsed()) {
      auto log = afford::log::get("bench_latency");
      afford::dds::apply_realtime(po.realtime, *log);
      if (!sizes.empty()) {
        po.sizes.clear();
        for (const auto& s : sizes) po.sizes.push_back(parse_size(s));
      }
      if (po.role == "pong") return run_pong(po);
      if (po.role != "ping" && po.role != "both")
        throw afford::InvalidInput("--role '" + po.role + "': expected ping, pong or both");
      return run_ping(po, argv);
    }
    return run_pipeline(pl, common);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_latency: %s\n", e.what());
    return 2;
  }
}
