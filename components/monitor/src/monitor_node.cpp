#include "afford/monitor/monitor_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/ports.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/monitor/topic_stats.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/HypothesisArrayPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/SurfacePatchArrayPubSubTypes.h"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace afford::monitor {
namespace {

using eprosima::fastdds::dds::SampleInfo;

// One primitive as a person reads it, and as JSON: the raw message, as it came.
nlohmann::json describe(const afford_msgs::msg::Primitive& p) {
  static const char* kTypes[] = {"plane", "cylinder", "sphere", "torus"};
  const auto& q = p.pose().orientation();
  // The frame's z axis (plane normal, cylinder axis) from the quaternion.
  const double zx = 2 * (q.x() * q.z() + q.w() * q.y()), zy = 2 * (q.y() * q.z() - q.w() * q.x()),
               zz = 1 - 2 * (q.x() * q.x() + q.y() * q.y());
  const double up_deg =
      std::acos(std::clamp(zx * p.up().x() + zy * p.up().y() + zz * p.up().z(), -1.0, 1.0)) * 180.0 / M_PI;
  nlohmann::json j = {
      {"id", p.id()},
      {"type", p.type() < 4 ? kTypes[p.type()] : "unknown"},
      {"position", {p.pose().position().x(), p.pose().position().y(), p.pose().position().z()}},
      {"extents", {p.extents().x(), p.extents().y(), p.extents().z()}},
      {"area", p.area()},
      {"up_deg", up_deg},
      {"planar", p.planar_score()},
      {"circular", p.circular_score()},
      {"cylindrical", p.cylindrical_score()},
      {"spherical", p.spherical_score()},
      {"boundary_points", p.boundary().size()},
      {"inliers", p.inlier_count()}};
  if (p.type() != 0 && !p.parameters().empty()) j["radius"] = p.parameters().back();
  return j;
}

void print_primitive(const nlohmann::json& j) {
  std::cout << "    #" << j["id"] << " " << std::setw(8) << std::left << j["type"].get<std::string>()
            << std::right << std::setprecision(3) << " area " << j["area"].get<double>() << " m^2"
            << std::setprecision(1) << "  up " << j["up_deg"].get<double>() << " deg" << std::setprecision(2)
            << "  planar " << j["planar"].get<double>() << " circular " << j["circular"].get<double>()
            << " cylindrical " << j["cylindrical"].get<double>() << " spherical "
            << j["spherical"].get<double>();
  if (j.contains("radius"))
    std::cout << std::setprecision(1) << "  r " << j["radius"].get<double>() * 100 << " cm";
  std::cout << std::endl;
}

// Per label: how many, and the best of a value (certainty, existence).
using LabelTally = std::map<std::string, std::pair<std::size_t, double>>;

std::string tally_text(const LabelTally& tally, nlohmann::json& out, const char* best_name) {
  out = nlohmann::json::object();
  std::ostringstream text;
  for (const auto& [label, cb] : tally) {
    out[label] = {{"count", cb.first}, {best_name, cb.second}};
    text << " " << label << " " << cb.first;
  }
  return text.str();
}

}  // namespace

std::pair<std::string, std::uint64_t> parse_until(const std::string& arg) {
  const auto eq = arg.find('=');
  const std::string topic = arg.substr(0, eq);
  // Digits only: std::stoull would take "-1" for 2^64 - 1.
  const std::string count = eq == std::string::npos ? "" : arg.substr(eq + 1);
  std::uint64_t n = 0;
  const bool digits = !count.empty() && count.size() <= 18 &&
                      std::all_of(count.begin(), count.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (digits) n = std::stoull(count);
  if (!digits || n == 0)
    throw InvalidInput("--until '" + arg + "': expected TOPIC=N with N a positive count");
  if (std::find(kTopicNames.begin(), kTopicNames.end(), topic) == kTopicNames.end()) {
    throw InvalidInput("--until '" + arg + "': no topic '" + topic + "'");
  }
  return {topic, n};
}

struct MonitorState {
  MonitorState(const MonitorParams& p, const dds::ParticipantOptions& options)
      : params(p), log(log::get("monitor")), participant(dds::component_participant(options, "monitor")) {
    auto on_error = [this](const std::string& topic, dds::ReaderFault, const std::string& what) {
      log->error("{}: {}", topic, what);
    };
    points.emplace(
        participant, dds::ports::kCameraPoints,
        [this](sensor_msgs::msg::PointCloud2& m, const SampleInfo&) { on_points(m); }, on_error);
    imu.emplace(
        participant, dds::ports::kCameraImu,
        [this](sensor_msgs::msg::Imu& m, const SampleInfo&) { on_imu(m); }, on_error);
    status.emplace(
        participant, dds::ports::kStatus,
        [this](afford_msgs::msg::ComponentStatus& m, const SampleInfo&) { on_status(m); }, on_error);
    primitives.emplace(
        participant, dds::ports::kPrimitives,
        [this](afford_msgs::msg::PrimitiveArray& m, const SampleInfo&) { on_primitives(m); }, on_error);
    patches.emplace(
        participant, dds::ports::kPatches,
        [this](afford_msgs::msg::SurfacePatchArray& m, const SampleInfo&) { on_patches(m); }, on_error);
    affordances.emplace(
        participant, dds::ports::kAffordances,
        [this](afford_msgs::msg::AffordanceArray& m, const SampleInfo&) { on_affordances(m); }, on_error);
    hypotheses.emplace(
        participant, dds::ports::kHypotheses,
        [this](afford_msgs::msg::HypothesisArray& m, const SampleInfo&) { on_hypotheses(m); }, on_error);
    reachable.emplace(
        participant, dds::ports::kReachable,
        [this](afford_msgs::msg::HypothesisArray& m, const SampleInfo&) { on_reachable(m); }, on_error);
    occupancy.emplace(
        participant, dds::ports::kOccupancy,
        [this](octomap_msgs::msg::Octomap& m, const SampleInfo&) { on_occupancy(m); }, on_error);
  }

  // Every n-th message of a topic is printed (clouds and status: every one), unless quiet.
  bool print(const TopicStats& stats, std::uint64_t every = 10) const {
    return !params.quiet && stats.count() % every == 1 % every;
  }

  void on_points(sensor_msgs::msg::PointCloud2& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const std::size_t bytes = m.data().size();
    stats.at("points").add(bytes);
    dds::to_cloud_message(m, cloud_message);
    try {
      cloud::decode(cloud_message, decoded);
    } catch (const std::exception& e) {
      ++invalid_clouds;
      log->warn("rt/afford/camera/points: invalid cloud: {}", e.what());
      return;
    }
    ++valid_clouds;
    std::string fields;
    for (const auto& f : cloud_message.fields) fields += (fields.empty() ? "" : ",") + f.name;
    last["points"] = {{"width", cloud_message.width},
                      {"height", cloud_message.height},
                      {"finite_points", decoded.finite_count()},
                      {"fields", fields},
                      {"frame_id", cloud_message.frame_id},
                      {"bytes", bytes}};
    if (print(stats.at("points"), 1)) {
      std::cout << "rt/afford/camera/points  " << points_type << "  " << cloud_message.width << "x"
                << cloud_message.height << "  " << decoded.finite_count() << " finite points  fields "
                << fields << "  frame '" << cloud_message.frame_id << "'  " << bytes / 1024 << " KiB  "
                << std::fixed << std::setprecision(1) << stats.at("points").rate() << " Hz" << std::endl;
    }
  }

  void on_imu(const sensor_msgs::msg::Imu& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("imu").add(sizeof(m));
    if (!print(stats.at("imu"))) return;
    const auto& a = m.linear_acceleration();
    std::cout << "rt/afford/camera/imu     " << sensor_msgs::msg::ImuPubSubType().getName()
              << "  linear_acceleration (" << std::setprecision(2) << a.x() << ", " << a.y() << ", " << a.z()
              << ") m/s^2  " << std::setprecision(1) << stats.at("imu").rate() << " Hz" << std::endl;
  }

  void on_status(const afford_msgs::msg::ComponentStatus& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("status").add(sizeof(m));
    if (!print(stats.at("status"), 1)) return;
    std::string counters;
    for (const auto& c : m.counters()) counters += " " + c.name() + "=" + std::to_string(c.value());
    std::cout << "rt/afford/status         " << afford_msgs::msg::ComponentStatusPubSubType().getName()
              << "  " << m.component_name() << " pid " << m.pid() << " state " << int(m.state()) << counters
              << (m.last_error().empty() ? "" : "  last_error: " + m.last_error()) << std::endl;
  }

  void on_primitives(const afford_msgs::msg::PrimitiveArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("primitives").add(m.primitives().size());
    auto& described = last["primitives"] = nlohmann::json::array();
    std::map<std::string, int> kinds;
    for (const auto& p : m.primitives()) {
      described.push_back(describe(p));
      kinds[described.back()["type"].get<std::string>()]++;
    }
    primitives_frame = m.header().frame_id();
    if (!print(stats.at("primitives"))) return;
    std::string text;
    for (const auto& [k, n] : kinds) text += " " + std::to_string(n) + " " + k + (n > 1 ? "s" : "");
    std::cout << "rt/afford/primitives     " << afford_msgs::msg::PrimitiveArrayPubSubType().getName() << " "
              << m.primitives().size() << " primitives:" << text << "  frame '" << primitives_frame << "'  "
              << std::fixed << std::setprecision(1) << stats.at("primitives").rate() << " Hz" << std::endl;
    for (const auto& j : described) print_primitive(j);
  }

  void on_patches(const afford_msgs::msg::SurfacePatchArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("patches").add(m.patches().size());
    last_counts["patches"] = m.patches().size();
    if (!print(stats.at("patches"))) return;
    std::cout << "rt/afford/patches        " << afford_msgs::msg::SurfacePatchArrayPubSubType().getName()
              << " " << m.patches().size() << " surface patches  " << std::fixed << std::setprecision(1)
              << stats.at("patches").rate() << " Hz" << std::endl;
  }

  void on_affordances(const afford_msgs::msg::AffordanceArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("affordances").add(m.affordances().size());
    LabelTally by_label;
    for (const auto& a : m.affordances()) {
      auto& [count, best] = by_label[a.label()];
      ++count;
      best = std::max(best, a.certainty());
    }
    const std::string text = tally_text(by_label, last["affordances"], "best");
    if (!print(stats.at("affordances"))) return;
    std::cout << "rt/afford/affordances    " << afford_msgs::msg::AffordanceArrayPubSubType().getName() << " "
              << m.affordances().size() << " affordances on " << m.poses().size() << " poses ("
              << m.embodiment() << "):" << text << std::endl;
  }

  void on_hypotheses(const afford_msgs::msg::HypothesisArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("hypotheses").add(m.hypotheses().size());
    last_counts["hypotheses"] = m.hypotheses().size();
    LabelTally by_label;
    for (const auto& h : m.hypotheses()) {
      for (const auto& b : h.affordances()) {
        auto& [count, best] = by_label[b.label()];
        ++count;
        best = std::max(best, b.existence());
      }
    }
    const std::string text = tally_text(by_label, last["hypotheses"], "best_existence");
    if (!print(stats.at("hypotheses"))) return;
    std::cout << "rt/afford/hypotheses     " << afford_msgs::msg::HypothesisArrayPubSubType().getName() << " "
              << m.hypotheses().size() << " hypotheses:" << text << std::endl;
  }

  // H_R with stability per end effector and hotspots (reachability).
  void on_reachable(const afford_msgs::msg::HypothesisArray& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("reachable").add(m.hypotheses().size());
    last_counts["reachable"] = m.hypotheses().size();
    struct Entry {
      std::size_t count = 0, hotspots = 0;
      double best = 0.0;
    };
    std::map<std::string, Entry> by_label;
    for (const auto& h : m.hypotheses()) {
      if (h.affordances().empty()) continue;
      double stability = 0.0;
      for (const auto& s : h.stability()) stability = std::max(stability, s.stability());
      auto& e = by_label[h.affordances()[0].label()];
      ++e.count;
      e.hotspots += h.hotspot();
      e.best = std::max(e.best, stability);
    }
    auto& out = last["reachable"] = nlohmann::json::object();
    std::ostringstream text;
    for (const auto& [label, e] : by_label) {
      out[label] = {{"count", e.count}, {"hotspots", e.hotspots}, {"best_stability", e.best}};
      text << " " << label << " " << e.count << " (" << e.hotspots << " hotspots, best "
           << std::setprecision(2) << e.best << ")";
    }
    if (!print(stats.at("reachable"))) return;
    std::cout << "rt/afford/reachable      " << afford_msgs::msg::HypothesisArrayPubSubType().getName() << " "
              << m.hypotheses().size() << " reachable:" << text.str() << std::endl;
  }

  void on_occupancy(const octomap_msgs::msg::Octomap& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.at("occupancy").add(m.data().size());
    last["occupancy"] = {{"id", m.id()}, {"resolution", m.resolution()}, {"bytes", m.data().size()}};
    if (!print(stats.at("occupancy"))) return;
    std::cout << "rt/afford/occupancy      " << octomap_msgs::msg::OctomapPubSubType().getName() << " "
              << m.id() << " at " << m.resolution() * 100 << " cm, " << m.data().size() / 1024 << " KiB"
              << std::endl;
  }

  // With the mutex held: whether the clouds and every --until count came.
  bool clouds_done() const { return params.clouds == 0 || valid_clouds >= params.clouds; }
  bool until_done() const {
    return std::all_of(params.until.begin(), params.until.end(),
                       [&](const auto& u) { return stats.at(u.first).count() >= u.second; });
  }
  std::string until_text() const {
    std::string text;
    for (const auto& [topic, n] : params.until) {
      text += (text.empty() ? "" : ", ") + topic + " " + std::to_string(stats.at(topic).count()) + " of " +
              std::to_string(n);
    }
    return text;
  }

  MonitorParams params;
  std::shared_ptr<spdlog::logger> log;
  mutable std::mutex mutex;
  std::map<std::string, TopicStats> stats = [] {
    std::map<std::string, TopicStats> s;
    for (const auto& name : kTopicNames) s.emplace(name, TopicStats());
    return s;
  }();
  // The last message's summary per topic, and the counts of the array topics.
  std::map<std::string, nlohmann::json> last = {
      {"points", nlohmann::json::object()},     {"primitives", nlohmann::json::array()},
      {"occupancy", nlohmann::json::object()},  {"affordances", nlohmann::json::object()},
      {"hypotheses", nlohmann::json::object()}, {"reachable", nlohmann::json::object()}};
  std::map<std::string, std::size_t> last_counts = {{"patches", 0}, {"hypotheses", 0}, {"reachable", 0}};
  std::string primitives_frame;
  std::uint64_t valid_clouds = 0, invalid_clouds = 0;
  cloud::CloudMessage cloud_message;
  cloud::Cloud decoded;
  const std::string points_type = sensor_msgs::msg::PointCloud2PubSubType().getName();

  // The participant and then the readers last: their callbacks use everything above.
  dds::Participant participant;
  std::optional<dds::Reader<sensor_msgs::msg::PointCloud2PubSubType>> points;
  std::optional<dds::Reader<sensor_msgs::msg::ImuPubSubType>> imu;
  std::optional<dds::Reader<afford_msgs::msg::ComponentStatusPubSubType>> status;
  std::optional<dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType>> primitives;
  std::optional<dds::Reader<afford_msgs::msg::SurfacePatchArrayPubSubType>> patches;
  std::optional<dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType>> affordances;
  std::optional<dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType>> hypotheses, reachable;
  std::optional<dds::Reader<octomap_msgs::msg::OctomapPubSubType>> occupancy;
};

MonitorNode::MonitorNode(const MonitorParams& params, const dds::ParticipantOptions& participant)
    : impl_(std::make_unique<MonitorState>(params, participant)) {}

MonitorNode::~MonitorNode() = default;

int MonitorNode::run() {
  MonitorState& s = *impl_;
  const bool waits = s.params.clouds > 0 || !s.params.until.empty();
  const auto start = std::chrono::steady_clock::now();
  while (!dds::shutdown_requested()) {
    dds::wait_for_shutdown(std::chrono::milliseconds(100));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      if (waits && s.clouds_done() && s.until_done()) return 0;
      if (waits && s.params.timeout > 0.0 && elapsed >= s.params.timeout) {
        if (!s.clouds_done()) {
          s.log->error("timeout: {} of {} clouds after {:.1f} s", s.valid_clouds, s.params.clouds, elapsed);
        }
        if (!s.until_done()) s.log->error("timeout after {:.1f} s waiting for {}", elapsed, s.until_text());
        return 3;
      }
    }
    if (s.params.duration > 0.0 && elapsed >= s.params.duration) break;
  }
  return 0;
}

nlohmann::json MonitorNode::summary() const {
  const MonitorState& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  const auto received = [&](const char* topic) { return s.stats.at(topic).count(); };
  return {{"points",
           {{"topic", "rt/afford/camera/points"},
            {"type", s.points_type},
            {"received", received("points")},
            {"valid", s.valid_clouds},
            {"invalid", s.invalid_clouds},
            {"rate_hz", s.stats.at("points").rate()},
            {"last", s.last.at("points")}}},
          {"imu", {{"received", received("imu")}}},
          {"primitives",
           {{"received", received("primitives")},
            {"frame_id", s.primitives_frame},
            {"last", s.last.at("primitives")}}},
          {"patches", {{"received", received("patches")}, {"last_count", s.last_counts.at("patches")}}},
          {"occupancy", {{"received", received("occupancy")}, {"last", s.last.at("occupancy")}}},
          {"affordances", {{"received", received("affordances")}, {"last", s.last.at("affordances")}}},
          {"hypotheses",
           {{"received", received("hypotheses")},
            {"last_count", s.last_counts.at("hypotheses")},
            {"last", s.last.at("hypotheses")}}},
          {"reachable",
           {{"received", received("reachable")},
            {"last_count", s.last_counts.at("reachable")},
            {"last", s.last.at("reachable")}}},
          {"status", {{"received", received("status")}}}};
}

std::string MonitorNode::summary_line() const {
  const MonitorState& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  const auto n = [&](const char* topic) { return std::to_string(s.stats.at(topic).count()); };
  return n("points") + " clouds (" + std::to_string(s.valid_clouds) + " valid, " +
         std::to_string(s.invalid_clouds) + " invalid), " + n("imu") + " imu, " + n("primitives") +
         " primitive arrays (last: " + std::to_string(s.last.at("primitives").size()) + " primitives), " +
         n("patches") + " patch arrays, " + n("occupancy") + " occupancy maps, " + n("affordances") +
         " affordance arrays, " + n("hypotheses") +
         " hypothesis arrays (last: " + std::to_string(s.last_counts.at("hypotheses")) + " hypotheses), " +
         n("reachable") + " reachable arrays (last: " + std::to_string(s.last_counts.at("reachable")) +
         " reachable), " + n("status") + " status messages";
}

bool MonitorNode::last_cloud(cloud::Cloud& out) const {
  const MonitorState& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.valid_clouds == 0) return false;
  out = s.decoded;
  return true;
}

}  // namespace afford::monitor
