// afford_hostile_peer: an unauthenticated peer on the pipeline's domain replaying, one after the
// other, what a security audit sent to the split pipeline, and checking from the pipeline's own
// answers and ComponentStatus (and, on this host, /proc of the components' pids) that each is
// refused at once, bounded and survived:
//   planner   a ReachRequest for RRTstar with 120 s, and one for a planner that is no planner;
//   fields    PointCloud2s with 20 003 and 200 003 one-byte fields (decoding them asked 49 GB);
//   pose      a camera pose from a stranger, 50 m off;
//   strings   a cloud whose frame_id is 8 MB; tasks with a 1 MB label, a label carrying a newline,
//             a forged log line and ANSI escapes, and a label no hierarchy has;
//   outsized  a 1280x960 cloud (20 MB) among the camera's 640x480 ones: perception's memory
//             must come back after it.
// Every wait is for an event, with one generous deadline, and a failure names what was awaited.
// Exit 0 when every check held, 1 when one failed, 2 on bad options.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "afford/common/command_line.hpp"
#include "afford/dds/participant.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/ReachPlanPubSubTypes.h"
#include "afford_msgs/msg/ReachRequestPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "reach_requests.hpp"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace C = afford_msgs::msg::ReachPlan_Constants;

struct Options {
  afford::dds::ParticipantOptions participant;
  double deadline = 120.0;  // s, for every awaited event
  std::string forged = "[00:00:00.000] [execution_planning] [info] FORGED";
  std::string camera_frame = "camera_optical";
  // Perception keeps one grown reader-history slot of the outsized cloud (Fast DDS), 20 MB;
  // without releasing its own buffers it kept 69 MB more.
  double max_rss_growth_mb = 48.0;  // perception's resident set after the outsized cloud vs before
  double max_peak_mb = 1536.0;      // any component's peak resident set
  std::size_t max_error_bytes = 1024;
};

// Resident and peak set of `pid` from /proc [MB]; negative when the process is gone.
std::pair<double, double> memory_mb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  double rss = -1, hwm = -1;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stod(line.substr(6)) / 1024.0;
    if (line.rfind("VmHWM:", 0) == 0) hwm = std::stod(line.substr(6)) / 1024.0;
  }
  return {rss, hwm};
}

// What the pipeline says: every component's newest status, the longest last_error each ever sent,
// and every ReachPlan with its arrival time.
class Observer {
 public:
  struct Status {
    int pid = 0;
    std::map<std::string, std::uint64_t> counters;
    std::string last_error;
  };
  void on_status(const afford_msgs::msg::ComponentStatus& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& s = status_[m.component_name()];
    s.pid = m.pid();
    s.counters.clear();
    for (const auto& c : m.counters()) s.counters[c.name()] = c.value();
    s.last_error = m.last_error();
    auto& longest = longest_error_[m.component_name()];
    longest = std::max(longest, m.last_error().size());
  }
  void on_primitives(const afford_msgs::msg::PrimitiveArray& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    stamps_.insert(m.header().stamp().sec());
  }
  bool answered(std::int32_t stamp_sec) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stamps_.count(stamp_sec) > 0;
  }
  void on_plan(const afford_msgs::msg::ReachPlan& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    plans_[m.request_id()] = {m, Clock::now()};
  }
  bool has(const std::string& component) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_.count(component) > 0;
  }
  Status status(const std::string& component) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = status_.find(component);
    return it == status_.end() ? Status{} : it->second;
  }
  std::uint64_t counter(const std::string& component, const std::string& name) const {
    const auto s = status(component);
    const auto it = s.counters.find(name);
    return it == s.counters.end() ? 0 : it->second;
  }
  std::map<std::string, std::size_t> longest_errors() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return longest_error_;
  }
  std::map<std::string, Status> statuses() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }
  bool plan(const std::string& id, afford_msgs::msg::ReachPlan& out, Clock::time_point& at) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = plans_.find(id);
    if (it == plans_.end()) return false;
    out = it->second.first;
    at = it->second.second;
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Status> status_;
  std::map<std::string, std::size_t> longest_error_;
  std::set<std::int32_t> stamps_;  // of the PrimitiveArrays perception published
  std::map<std::string, std::pair<afford_msgs::msg::ReachPlan, Clock::time_point>> plans_;
};

class HostilePeer {
 public:
  explicit HostilePeer(const Options& o)
      : o_(o),
        participant_(o.participant),
        points_(participant_, "/afford/camera/points", "sensor_stream"),
        pose_(participant_, "/afford/camera/pose", "state"),
        tasks_(participant_, "/afford/task", "command"),
        requests_(participant_, "/afford/reach_request", "command"),
        status_reader_(participant_, "/afford/status", "status",
                       [this](afford_msgs::msg::ComponentStatus& m, const auto&) { observer_.on_status(m); }),
        plan_reader_(participant_, "/afford/reach_plan", "command",
                     [this](afford_msgs::msg::ReachPlan& m, const auto&) { observer_.on_plan(m); }),
        primitives_reader_(
            participant_, "/afford/primitives", "state",
            [this](afford_msgs::msg::PrimitiveArray& m, const auto&) { observer_.on_primitives(m); }) {}

  int run() {
    const std::vector<std::string> components = {"scene_source",      "perception",   "affordance_hierarchy",
                                                 "hypothesis_fusion", "reachability", "reach_planner",
                                                 "execution_planning"};
    await("the status of every component and the pipeline's readers of the topics sent to", [&] {
      for (const auto& c : components)
        if (!observer_.has(c)) return false;
      return points_.matched_readers() > 0 && pose_.matched_readers() >= 2 && tasks_.matched_readers() > 0 &&
             requests_.matched_readers() > 0 && plan_reader_.matched_writers() >= 2;
    });
    for (const auto& c : components) pids_[c] = observer_.status(c).pid;
    planner();
    fields();
    pose();
    strings();
    outsized();
    // Everyone alive, memory bounded, errors bounded.
    for (const auto& [c, pid] : pids_) {
      const auto [rss, hwm] = memory_mb(pid);
      check(rss >= 0, c + " (pid " + std::to_string(pid) + ") is alive");
      if (rss >= 0) {
        std::printf("[hostile] %s: resident %.0f MB, peak %.0f MB\n", c.c_str(), rss, hwm);
        check(hwm <= o_.max_peak_mb, c + "'s peak resident set " + std::to_string(int(hwm)) +
                                         " MB is within " + std::to_string(int(o_.max_peak_mb)) + " MB");
      }
    }
    for (const auto& [c, bytes] : observer_.longest_errors()) {
      check(bytes <= o_.max_error_bytes, c + "'s longest last_error (" + std::to_string(bytes) +
                                             " bytes) is within " + std::to_string(o_.max_error_bytes) +
                                             " bytes");
    }
    std::printf("[hostile] %d check(s) held, %d failed\n", held_, failed_);
    return failed_ == 0 ? 0 : 1;
  }

 private:
  // Waits for `done` until the deadline; false (and a failed check naming `what`) when it passed.
  bool await(const std::string& what, const std::function<bool()>& done,
             const std::function<void()>& each = {}) {
    const auto start = Clock::now();
    const auto deadline = start + std::chrono::duration<double>(o_.deadline);
    while (Clock::now() < deadline) {
      if (each) each();
      if (done()) {
        std::printf("[hostile]   awaited %s: %.1f s\n", what.c_str(),
                    std::chrono::duration<double>(Clock::now() - start).count());
        return true;
      }
      std::this_thread::sleep_for(200ms);
    }
    check(false, "waited " + std::to_string(int(o_.deadline)) + " s for " + what);
    return false;
  }
  void check(bool ok, const std::string& what) {
    (ok ? held_ : failed_) += 1;
    if (!ok) std::printf("[hostile] FAIL: %s\n", what.c_str());
  }
  // The answer to request or task `id`, refused (INVALID_REQUEST) within `within` of sending.
  void expect_refused(const std::string& id, Clock::time_point sent, double within,
                      const std::string& reason_part) {
    afford_msgs::msg::ReachPlan plan;
    Clock::time_point at;
    if (!await("the answer to '" + id.substr(0, 40) + "'", [&] { return observer_.plan(id, plan, at); }))
      return;
    const double after = std::chrono::duration<double>(at - sent).count();
    std::printf("[hostile]   '%s' answered %s in %.2f s: %s\n", id.substr(0, 40).c_str(),
                plan.status() == C::INVALID_REQUEST ? "INVALID_REQUEST" : "other", after,
                plan.reason().substr(0, 160).c_str());
    check(plan.status() == C::INVALID_REQUEST, "'" + id.substr(0, 40) + "' is refused as INVALID_REQUEST");
    check(after <= within, "'" + id.substr(0, 40) + "' is refused within " + std::to_string(within) + " s");
    check(plan.reason().find(reason_part) != std::string::npos,
          "the refusal of '" + id.substr(0, 40) + "' says '" + reason_part + "'");
    check(plan.reason().size() <= o_.max_error_bytes, "the refusal of '" + id.substr(0, 40) + "' is bounded");
  }

  // Finding: one ReachRequest kept the planner busy as long as it asked.
  void planner() {
    std::printf("[hostile] planner: RRTstar for 120 s, and a planner that is none\n");
    // A left-hand grasp 0.5 m ahead at 1 m, asking for `planner_name` and `seconds`.
    auto request = [](const std::string& id, const std::string& planner_name, double seconds) {
      auto r = afford::test::grasp_request(id, Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.0, 1.0)));
      r.planner(planner_name);
      r.planning_time(seconds);
      return r;
    };
    auto hog = request("hostile-hog", "RRTstar", 120.0);
    auto t0 = Clock::now();
    requests_.write(hog);
    expect_refused("hostile-hog", t0, 10.0, "grants");
    auto bogus = request("hostile-planner", std::string(4096, 'P'), 1.0);
    t0 = Clock::now();
    requests_.write(bogus);
    expect_refused("hostile-planner", t0, 10.0, "planner");
  }

  static sensor_msgs::msg::PointCloud2 cloud(std::uint32_t width, std::uint32_t height,
                                             std::uint32_t point_step) {
    sensor_msgs::msg::PointCloud2 m;
    m.width(width);
    m.height(height);
    m.point_step(point_step);
    m.row_step(width * point_step);
    m.is_dense(false);
    m.data().assign(std::size_t(m.row_step()) * height, 0);
    return m;
  }
  // x, y, z as float32 at 0, 4, 8 and `value` in every point.
  void xyz(sensor_msgs::msg::PointCloud2& m, float value) {
    for (const char* name : {"x", "y", "z"}) {
      m.fields().emplace_back();
      m.fields().back().name(name);
      m.fields().back().offset(std::uint32_t(4 * (name[0] - 'x')));
      m.fields().back().datatype(7);  // FLOAT32
      m.fields().back().count(1);
    }
    for (std::size_t p = 0; p + 12 <= m.data().size(); p += m.point_step())
      for (int k = 0; k < 3; ++k) std::memcpy(m.data().data() + p + 4 * k, &value, 4);
  }
  // Sends `m` under a stamp of its own until perception answered it with a PrimitiveArray of that
  // stamp (it answers every cloud, an empty array for one it refuses; best effort drops samples),
  // then checks that `counter` (if any) counted it.
  void feed_perception(sensor_msgs::msg::PointCloud2& m, const std::string& counter,
                       const std::string& what) {
    const std::uint64_t before = counter.empty() ? 0 : observer_.counter("perception", counter);
    const std::int32_t stamp = next_stamp_++;
    m.header().stamp().sec(stamp);
    int tick = 0;
    if (!await(
            "perception's answer to " + what, [&] { return observer_.answered(stamp); },
            [&] {
              if (tick++ % 5 == 0) points_.write(m);
            }))
      return;
    if (!counter.empty()) {
      await("perception's " + counter + " counting " + what,
            [&] { return observer_.counter("perception", counter) > before; });
    }
  }

  // Finding: many distinct one-byte fields made decoding allocate width x height doubles each.
  void fields() {
    for (const auto& [w, h, n] :
         {std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>{640, 480, 20003}, {64, 48, 200003}}) {
      std::printf("[hostile] fields: %ux%u with %u one-byte fields\n", w, h, n);
      auto m = cloud(w, h, 16);
      m.header().frame_id(o_.camera_frame);
      xyz(m, 1.0f);
      for (std::uint32_t i = 3; i < n; ++i) {
        m.fields().emplace_back();
        m.fields().back().name("f" + std::to_string(i));
        m.fields().back().offset(12 + i % 4);
        m.fields().back().datatype(2);  // UINT8
        m.fields().back().count(1);
      }
      feed_perception(m, "bad_inputs", "the cloud of " + std::to_string(n) + " fields");
      const auto [rss, hwm] = memory_mb(pids_["perception"]);
      check(rss >= 0, "perception is alive after the cloud of " + std::to_string(n) + " fields");
      std::printf("[hostile]   perception: %s; resident %.0f MB, peak %.0f MB\n",
                  observer_.status("perception").last_error.substr(0, 140).c_str(), rss, hwm);
    }
  }

  // Finding: anyone could re-define the camera pose for good.
  void pose() {
    std::printf("[hostile] pose: a camera pose from a stranger, 50 m off\n");
    const std::uint64_t p0 = observer_.counter("perception", "foreign_writer_samples");
    const std::uint64_t f0 = observer_.counter("hypothesis_fusion", "foreign_writer_samples");
    geometry_msgs::msg::PoseStamped m;
    m.header().frame_id("world");
    m.pose().position().x(50.0);
    m.pose().position().z(1.5);
    m.pose().orientation().w(1.0);
    pose_.write(m);
    await("perception and fusion refusing the stranger's camera pose", [&] {
      return observer_.counter("perception", "foreign_writer_samples") > p0 &&
             observer_.counter("hypothesis_fusion", "foreign_writer_samples") > f0;
    });
  }

  // Finding: attacker-controlled strings were logged and re-published unbounded.
  void strings() {
    std::printf("[hostile] strings: an 8 MB frame_id, a 1 MB label, a forged log line, an unknown label\n");
    auto m = cloud(64, 48, 16);
    xyz(m, 1.0f);
    m.header().frame_id(std::string(8u << 20, 'F'));
    feed_perception(m, "", "the cloud with an 8 MB frame_id");
    auto task = [&](const std::string& id, const std::string& label) {
      afford_msgs::msg::TaskRequest t;
      t.header().frame_id("world");
      t.request_id(id);
      t.affordance_label(label);
      const auto sent_at = Clock::now();
      tasks_.write(t);
      return sent_at;
    };
    expect_refused("hostile-long-label", task("hostile-long-label", std::string(1u << 20, 'L')), 10.0,
                   "is not an affordance label");
    expect_refused("hostile-forged", task("hostile-forged", "Sp\n" + o_.forged + "\x1b[31m"), 10.0,
                   "is not an affordance label");
    expect_refused("hostile-unknown", task("hostile-unknown", "Grasp"), 10.0, "known: G-Pl");
    // A 1 MB request id cannot be answered under its id: counted and dropped.
    const std::uint64_t bad = observer_.counter("execution_planning", "bad_inputs");
    task(std::string(1u << 20, 'I'), "Sp");
    await("execution planning counting the task with a 1 MB id",
          [&] { return observer_.counter("execution_planning", "bad_inputs") > bad; });
  }

  // Finding: buffers kept the size of the largest sample ever received.
  void outsized() {
    const int pid = pids_["perception"];
    const double before = memory_mb(pid).first;
    std::printf("[hostile] outsized: a 1280x960 cloud; perception resident before: %.0f MB\n", before);
    auto m = cloud(1280, 960, 16);
    m.header().frame_id(o_.camera_frame);
    xyz(m, std::numeric_limits<float>::quiet_NaN());  // decoded in full, then "no finite points"
    const std::uint64_t released = observer_.counter("perception", "buffers_released");
    feed_perception(m, "frames_rejected", "the 1280x960 cloud");
    const double peak = memory_mb(pid).second;
    await("perception releasing the outsized cloud's buffers (at the camera's next usual cloud)",
          [&] { return observer_.counter("perception", "buffers_released") > released; });
    // The resident set comes down as the usual frames go on (each frees what the last one grew,
    // and glibc hands pages back when it trims): the lowest over up to 20 s of usual frames is
    // what perception keeps.
    double after = memory_mb(pid).first;
    for (const auto until = Clock::now() + 20s;
         after - before > o_.max_rss_growth_mb && Clock::now() < until;) {
      std::this_thread::sleep_for(500ms);
      const double now = memory_mb(pid).first;
      if (now >= 0) after = std::min(after, now);
    }
    std::printf(
        "[hostile]   perception resident: before %.0f MB, peak %.0f MB, after %.0f MB (the lowest within 20 "
        "s)\n",
        before, peak, after);
    check(after >= 0 && after - before <= o_.max_rss_growth_mb,
          "perception's resident set comes back within " + std::to_string(int(o_.max_rss_growth_mb)) +
              " MB of where it was (" + std::to_string(int(before)) + " -> " + std::to_string(int(after)) +
              " MB)");
  }

  Options o_;
  Observer observer_;
  std::map<std::string, int> pids_;
  int held_ = 0, failed_ = 0;
  afford::dds::Participant participant_;
  afford::dds::Writer<sensor_msgs::msg::PointCloud2PubSubType> points_;
  afford::dds::Writer<geometry_msgs::msg::PoseStampedPubSubType> pose_;
  afford::dds::Writer<afford_msgs::msg::TaskRequestPubSubType> tasks_;
  afford::dds::Writer<afford_msgs::msg::ReachRequestPubSubType> requests_;
  afford::dds::Reader<afford_msgs::msg::ComponentStatusPubSubType> status_reader_;
  afford::dds::Reader<afford_msgs::msg::ReachPlanPubSubType> plan_reader_;
  afford::dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType> primitives_reader_;
  std::int32_t next_stamp_ = 1000000;  // far from the camera's stamps
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  afford::cli::App app{
      "afford_hostile_peer: replays hostile input (greedy reach requests, clouds of 20 003 and 200 003 "
      "fields, a "
      "stranger's camera pose, megabyte strings, a forged log line, an outsized cloud) against a running "
      "split "
      "pipeline on this host and checks that each is refused or bounded and every component survives.\n"
      "Example:\n"
      "  afford_hostile_peer --domain 205 --transport shm_udp --forged '[x] FORGED'"};
  app.add_option("--domain", o.participant.domain_id, "DDS domain of the pipeline")->capture_default_str();
  app.add_option("--transport", o.participant.transport, "participant profile")->capture_default_str();
  app.add_option("--deadline", o.deadline, "seconds to wait for each awaited event")->capture_default_str();
  app.add_option("--forged", o.forged, "the log line a task label tries to forge")->capture_default_str();
  app.add_option("--camera-frame", o.camera_frame, "frame_id of the clouds sent")->capture_default_str();
  app.add_option("--max-rss-growth", o.max_rss_growth_mb, "MB perception may keep after the outsized cloud")
      ->capture_default_str();
  app.add_option("--max-peak", o.max_peak_mb, "MB of peak resident set allowed to any component")
      ->capture_default_str();
  if (const auto code = app.parse(argc, argv)) return *code;
  o.participant.name = "afford_hostile_peer";
  try {
    HostilePeer peer(o);
    return peer.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "afford_hostile_peer: %s\n", e.what());
    return 2;
  }
}
