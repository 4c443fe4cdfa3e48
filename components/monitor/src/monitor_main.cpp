// afford_monitor: listens to afford's topics and prints what arrives — topic, DDS type name,
// points (decoded and validated like any consumer would), rate. With --count it is also the
// check that frames arrive: exit 0 once N clouds came, 3 on timeout; --until TOPIC=N waits the
// same way for any topic (what the fault test waits on after each restart).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/cli.hpp"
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

namespace {

// Colour and depth of an organized cloud side by side, so a person can see what arrived.
void write_snapshot(const afford::cloud::Cloud& cloud, const std::string& path) {
  const int w = static_cast<int>(cloud.points.width), h = static_cast<int>(cloud.points.height);
  if (h <= 1)
    throw afford::InvalidInput("--snapshot: the last cloud is unorganized (" + std::to_string(w) +
                               " points)");
  float z_min = INFINITY, z_max = -INFINITY;
  for (const auto& p : cloud.points) {
    if (std::isfinite(p.z)) {
      z_min = std::min(z_min, p.z);
      z_max = std::max(z_max, p.z);
    }
  }
  cv::Mat image(h, 2 * w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat depth(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud.points[std::size_t(v) * w + u];
      if (!std::isfinite(p.z)) continue;
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(p.b, p.g, p.r);
      const float t = z_max > z_min ? (p.z - z_min) / (z_max - z_min) : 0.0f;
      depth.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(255 - 230 * t);
    }
  }
  cv::Mat depth_colour;
  cv::applyColorMap(depth, depth_colour, cv::COLORMAP_INFERNO);
  depth_colour.setTo(cv::Scalar(0, 0, 0), depth == 0);
  depth_colour.copyTo(image(cv::Rect(w, 0, w, h)));
  if (!cv::imwrite(path, image)) throw afford::InvalidInput(path + ": cannot write PNG");
}

// One primitive as a person reads it, and as JSON.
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

}  // namespace

int main(int argc, char** argv) {
  afford::cli::App app{
      "afford_monitor: subscribes to /afford/camera/points, /afford/camera/imu, /afford/primitives, "
      "/afford/patches, "
      "/afford/occupancy, /afford/affordances, /afford/hypotheses, /afford/reachable and /afford/status and "
      "prints what arrives (topic, DDS type, points, primitives, rate). "
      "Clouds are decoded and validated as a consumer would."};
  afford::dds::CommonOptions common;
  common.node.status_period = 0.0;  // a listener, not a component: no heartbeat of its own
  afford::dds::add_common_options(app, common);
  double duration = 0.0, timeout = 0.0;
  std::uint64_t expect = 0;
  std::string json_file;
  bool quiet = false;
  std::string snapshot_file;
  std::vector<std::string> until_args;
  app.add_option("--duration", duration, "stop after this many seconds (0: until Ctrl-C)");
  app.add_option("--count", expect, "stop with exit 0 once this many valid clouds arrived");
  app.add_option(
      "--until", until_args,
      "stop with exit 0 once TOPIC (points, imu, primitives, patches, occupancy, affordances, hypotheses, "
      "reachable, status) received N messages; TOPIC=N, repeatable (all must hold)");
  app.add_option("--timeout", timeout, "with --count or --until: give up after this many seconds (exit 3)");
  app.add_option("--json", json_file, "write a summary (counts, rates, last cloud) as JSON here");
  app.add_flag("-q,--quiet", quiet, "print only the summary");
  app.add_option("--snapshot", snapshot_file,
                 "write the last organized cloud as a PNG here: colours left, depth right (near = bright)");

  return afford::dds::run_main(app, common, "monitor", argc, argv, [&]() -> int {
    auto log = afford::log::get("monitor");
    afford::dds::Participant participant(
        afford::dds::component_participant(common.node.participant, "monitor"));
    std::mutex mutex;
    afford::monitor::TopicStats cloud_stats, imu_stats, status_stats, primitive_stats, patch_stats,
        occupancy_stats;
    nlohmann::json last_primitives = nlohmann::json::array(), last_occupancy = nlohmann::json::object();
    std::string primitives_frame;
    std::size_t last_patch_count = 0;
    std::uint64_t valid_clouds = 0, invalid_clouds = 0;
    nlohmann::json last_cloud = nlohmann::json::object();
    afford::cloud::CloudMessage cloud_message;
    afford::cloud::Cloud decoded;
    const std::string points_type = sensor_msgs::msg::PointCloud2PubSubType().getName();

    auto on_error = [&](const std::string& topic, afford::dds::ReaderFault, const std::string& what) {
      log->error("{}: {}", topic, what);
    };
    afford::dds::Reader<sensor_msgs::msg::PointCloud2PubSubType> points(
        participant, afford::dds::ports::kCameraPoints,
        [&](sensor_msgs::msg::PointCloud2& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          const std::size_t bytes = m.data().size();
          cloud_stats.add(bytes);
          afford::dds::to_cloud_message(m, cloud_message);
          try {
            afford::cloud::decode(cloud_message, decoded);
          } catch (const std::exception& e) {
            ++invalid_clouds;
            log->warn("rt/afford/camera/points: invalid cloud: {}", e.what());
            return;
          }
          ++valid_clouds;
          std::string fields;
          for (const auto& f : cloud_message.fields) fields += (fields.empty() ? "" : ",") + f.name;
          last_cloud = {{"width", cloud_message.width},
                        {"height", cloud_message.height},
                        {"finite_points", decoded.finite_count()},
                        {"fields", fields},
                        {"frame_id", cloud_message.frame_id},
                        {"bytes", bytes}};
          if (!quiet) {
            std::cout << "rt/afford/camera/points  " << points_type << "  " << cloud_message.width << "x"
                      << cloud_message.height << "  " << decoded.finite_count() << " finite points  fields "
                      << fields << "  frame '" << cloud_message.frame_id << "'  " << bytes / 1024 << " KiB  "
                      << std::fixed << std::setprecision(1) << cloud_stats.rate() << " Hz" << std::endl;
          }
        },
        on_error);
    afford::dds::Reader<sensor_msgs::msg::ImuPubSubType> imu(
        participant, afford::dds::ports::kCameraImu,
        [&](sensor_msgs::msg::Imu& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          imu_stats.add(sizeof(m));
          if (!quiet && imu_stats.count() % 10 == 1) {
            const auto& a = m.linear_acceleration();
            std::cout << "rt/afford/camera/imu     " << sensor_msgs::msg::ImuPubSubType().getName()
                      << "  linear_acceleration (" << std::setprecision(2) << a.x() << ", " << a.y() << ", "
                      << a.z() << ") m/s^2  " << std::setprecision(1) << imu_stats.rate() << " Hz"
                      << std::endl;
          }
        },
        on_error);
    afford::dds::Reader<afford_msgs::msg::ComponentStatusPubSubType> status(
        participant, afford::dds::ports::kStatus,
        [&](afford_msgs::msg::ComponentStatus& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          status_stats.add(sizeof(m));
          if (!quiet) {
            std::string counters;
            for (const auto& c : m.counters()) counters += " " + c.name() + "=" + std::to_string(c.value());
            std::cout << "rt/afford/status         "
                      << afford_msgs::msg::ComponentStatusPubSubType().getName() << "  " << m.component_name()
                      << " pid " << m.pid() << " state " << int(m.state()) << counters
                      << (m.last_error().empty() ? "" : "  last_error: " + m.last_error()) << std::endl;
          }
        },
        on_error);

    afford::dds::Reader<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(
        participant, afford::dds::ports::kPrimitives,
        [&](afford_msgs::msg::PrimitiveArray& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          primitive_stats.add(m.primitives().size());
          last_primitives = nlohmann::json::array();
          std::map<std::string, int> kinds;
          for (const auto& p : m.primitives()) {
            last_primitives.push_back(describe(p));
            kinds[last_primitives.back()["type"].get<std::string>()]++;
          }
          primitives_frame = m.header().frame_id();
          if (!quiet && primitive_stats.count() % 10 == 1) {
            std::string text;
            for (const auto& [k, n] : kinds) text += " " + std::to_string(n) + " " + k + (n > 1 ? "s" : "");
            std::cout << "rt/afford/primitives     " << afford_msgs::msg::PrimitiveArrayPubSubType().getName()
                      << " " << m.primitives().size() << " primitives:" << text << "  frame '"
                      << primitives_frame << "'  " << std::fixed << std::setprecision(1)
                      << primitive_stats.rate() << " Hz" << std::endl;
            for (const auto& j : last_primitives) {
              std::cout << "    #" << j["id"] << " " << std::setw(8) << std::left
                        << j["type"].get<std::string>() << std::right << std::setprecision(3) << " area "
                        << j["area"].get<double>() << " m^2" << std::setprecision(1) << "  up "
                        << j["up_deg"].get<double>() << " deg" << std::setprecision(2) << "  planar "
                        << j["planar"].get<double>() << " circular " << j["circular"].get<double>()
                        << " cylindrical " << j["cylindrical"].get<double>() << " spherical "
                        << j["spherical"].get<double>();
              if (j.contains("radius"))
                std::cout << std::setprecision(1) << "  r " << j["radius"].get<double>() * 100 << " cm";
              std::cout << std::endl;
            }
          }
        },
        on_error);
    afford::dds::Reader<afford_msgs::msg::SurfacePatchArrayPubSubType> patches(
        participant, afford::dds::ports::kPatches,
        [&](afford_msgs::msg::SurfacePatchArray& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          patch_stats.add(m.patches().size());
          last_patch_count = m.patches().size();
          if (!quiet && patch_stats.count() % 10 == 1) {
            std::cout << "rt/afford/patches        "
                      << afford_msgs::msg::SurfacePatchArrayPubSubType().getName() << " "
                      << m.patches().size() << " surface patches  " << std::fixed << std::setprecision(1)
                      << patch_stats.rate() << " Hz" << std::endl;
          }
        },
        on_error);
    afford::monitor::TopicStats affordance_stats;
    nlohmann::json last_affordances = nlohmann::json::object();  // label -> {count, best}
    afford::dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType> affordances(
        participant, afford::dds::ports::kAffordances,
        [&](afford_msgs::msg::AffordanceArray& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          affordance_stats.add(m.affordances().size());
          std::map<std::string, std::pair<std::size_t, double>> by_label;
          for (const auto& a : m.affordances()) {
            auto& [count, best] = by_label[a.label()];
            ++count;
            best = std::max(best, a.certainty());
          }
          last_affordances = nlohmann::json::object();
          std::ostringstream text;
          for (const auto& [label, cb] : by_label) {
            last_affordances[label] = {{"count", cb.first}, {"best", cb.second}};
            text << " " << label << " " << cb.first;
          }
          if (!quiet && affordance_stats.count() % 10 == 1) {
            std::cout << "rt/afford/affordances    "
                      << afford_msgs::msg::AffordanceArrayPubSubType().getName() << " "
                      << m.affordances().size() << " affordances on " << m.poses().size() << " poses ("
                      << m.embodiment() << "):" << text.str() << std::endl;
          }
        },
        on_error);
    afford::monitor::TopicStats hypothesis_stats;
    nlohmann::json last_hypotheses = nlohmann::json::object();  // label -> {count, best existence}
    std::size_t last_hypothesis_count = 0;
    afford::dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType> hypotheses(
        participant, afford::dds::ports::kHypotheses,
        [&](afford_msgs::msg::HypothesisArray& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          hypothesis_stats.add(m.hypotheses().size());
          last_hypothesis_count = m.hypotheses().size();
          std::map<std::string, std::pair<std::size_t, double>> by_label;
          for (const auto& h : m.hypotheses()) {
            for (const auto& b : h.affordances()) {
              auto& [count, best] = by_label[b.label()];
              ++count;
              best = std::max(best, b.existence());
            }
          }
          last_hypotheses = nlohmann::json::object();
          std::ostringstream text;
          for (const auto& [label, cb] : by_label) {
            last_hypotheses[label] = {{"count", cb.first}, {"best_existence", cb.second}};
            text << " " << label << " " << cb.first;
          }
          if (!quiet && hypothesis_stats.count() % 10 == 1) {
            std::cout << "rt/afford/hypotheses     "
                      << afford_msgs::msg::HypothesisArrayPubSubType().getName() << " "
                      << m.hypotheses().size() << " hypotheses:" << text.str() << std::endl;
          }
        },
        on_error);
    // /afford/reachable: H_R with stability per end effector and hotspots (reachability).
    afford::monitor::TopicStats reachable_stats;
    nlohmann::json last_reachable = nlohmann::json::object();  // label -> {count, hotspots, best stability}
    std::size_t last_reachable_count = 0;
    afford::dds::Reader<afford_msgs::msg::HypothesisArrayPubSubType> reachable(
        participant, afford::dds::ports::kReachable,
        [&](afford_msgs::msg::HypothesisArray& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          reachable_stats.add(m.hypotheses().size());
          last_reachable_count = m.hypotheses().size();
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
          last_reachable = nlohmann::json::object();
          std::ostringstream text;
          for (const auto& [label, e] : by_label) {
            last_reachable[label] = {
                {"count", e.count}, {"hotspots", e.hotspots}, {"best_stability", e.best}};
            text << " " << label << " " << e.count << " (" << e.hotspots << " hotspots, best "
                 << std::setprecision(2) << e.best << ")";
          }
          if (!quiet && reachable_stats.count() % 10 == 1) {
            std::cout << "rt/afford/reachable      "
                      << afford_msgs::msg::HypothesisArrayPubSubType().getName() << " "
                      << m.hypotheses().size() << " reachable:" << text.str() << std::endl;
          }
        },
        on_error);
    afford::dds::Reader<octomap_msgs::msg::OctomapPubSubType> occupancy(
        participant, afford::dds::ports::kOccupancy,
        [&](octomap_msgs::msg::Octomap& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          occupancy_stats.add(m.data().size());
          last_occupancy = {{"id", m.id()}, {"resolution", m.resolution()}, {"bytes", m.data().size()}};
          if (!quiet && occupancy_stats.count() % 10 == 1) {
            std::cout << "rt/afford/occupancy      " << octomap_msgs::msg::OctomapPubSubType().getName()
                      << " " << m.id() << " at " << m.resolution() * 100 << " cm, " << m.data().size() / 1024
                      << " KiB" << std::endl;
          }
        },
        on_error);

    const std::map<std::string, const afford::monitor::TopicStats*> by_topic = {
        {"points", &cloud_stats},          {"imu", &imu_stats},
        {"primitives", &primitive_stats},  {"patches", &patch_stats},
        {"occupancy", &occupancy_stats},   {"affordances", &affordance_stats},
        {"hypotheses", &hypothesis_stats}, {"reachable", &reachable_stats},
        {"status", &status_stats}};
    std::vector<std::pair<std::string, std::uint64_t>> until;
    for (const auto& arg : until_args) {
      const auto eq = arg.find('=');
      const std::string topic = arg.substr(0, eq);
      std::uint64_t n = 0;
      std::size_t used = 0;
      try {
        if (eq != std::string::npos) n = std::stoull(arg.substr(eq + 1), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (eq == std::string::npos || used == 0 || used != arg.size() - eq - 1 || n == 0) {
        throw afford::InvalidInput("--until '" + arg + "': expected TOPIC=N with N a positive count");
      }
      if (!by_topic.count(topic))
        throw afford::InvalidInput("--until '" + arg + "': no topic '" + topic + "'");
      until.emplace_back(topic, n);
    }
    auto until_text = [&] {
      std::string text;
      for (const auto& [topic, n] : until) {
        text += (text.empty() ? "" : ", ") + topic + " " + std::to_string(by_topic.at(topic)->count()) +
                " of " + std::to_string(n);
      }
      return text;
    };
    const auto start = std::chrono::steady_clock::now();
    int exit_code = 0;
    while (!afford::dds::shutdown_requested()) {
      afford::dds::wait_for_shutdown(std::chrono::milliseconds(100));
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      {
        std::lock_guard<std::mutex> lock(mutex);
        const bool clouds_done = expect == 0 || valid_clouds >= expect;
        const bool until_done = std::all_of(until.begin(), until.end(), [&](const auto& u) {
          return by_topic.at(u.first)->count() >= u.second;
        });
        if ((expect > 0 || !until.empty()) && clouds_done && until_done) break;
        if ((expect > 0 || !until.empty()) && timeout > 0.0 && elapsed >= timeout) {
          if (!clouds_done)
            log->error("timeout: {} of {} clouds after {:.1f} s", valid_clouds, expect, elapsed);
          if (!until_done) log->error("timeout after {:.1f} s waiting for {}", elapsed, until_text());
          exit_code = 3;
          break;
        }
      }
      if (duration > 0.0 && elapsed >= duration) break;
    }
    std::lock_guard<std::mutex> lock(mutex);
    nlohmann::json summary = {
        {"points",
         {{"topic", "rt/afford/camera/points"},
          {"type", points_type},
          {"received", cloud_stats.count()},
          {"valid", valid_clouds},
          {"invalid", invalid_clouds},
          {"rate_hz", cloud_stats.rate()},
          {"last", last_cloud}}},
        {"imu", {{"received", imu_stats.count()}}},
        {"primitives",
         {{"received", primitive_stats.count()}, {"frame_id", primitives_frame}, {"last", last_primitives}}},
        {"patches", {{"received", patch_stats.count()}, {"last_count", last_patch_count}}},
        {"occupancy", {{"received", occupancy_stats.count()}, {"last", last_occupancy}}},
        {"affordances", {{"received", affordance_stats.count()}, {"last", last_affordances}}},
        {"hypotheses",
         {{"received", hypothesis_stats.count()},
          {"last_count", last_hypothesis_count},
          {"last", last_hypotheses}}},
        {"reachable",
         {{"received", reachable_stats.count()},
          {"last_count", last_reachable_count},
          {"last", last_reachable}}},
        {"status", {{"received", status_stats.count()}}}};
    if (!snapshot_file.empty() && valid_clouds > 0) {
      write_snapshot(decoded, snapshot_file);
      std::cout << "snapshot of the last cloud written to " << snapshot_file << std::endl;
    }
    std::cout << "summary: " << cloud_stats.count() << " clouds (" << valid_clouds << " valid, "
              << invalid_clouds << " invalid), " << imu_stats.count() << " imu, " << primitive_stats.count()
              << " primitive arrays (last: " << last_primitives.size() << " primitives), "
              << patch_stats.count() << " patch arrays, " << occupancy_stats.count() << " occupancy maps, "
              << affordance_stats.count() << " affordance arrays, " << hypothesis_stats.count()
              << " hypothesis arrays (last: " << last_hypothesis_count << " hypotheses), "
              << reachable_stats.count() << " reachable arrays (last: " << last_reachable_count
              << " reachable), " << status_stats.count() << " status messages" << std::endl;
    if (!json_file.empty()) {
      std::ofstream out(json_file);
      if (!out) throw afford::InvalidInput(json_file + ": cannot open for writing");
      out << summary.dump(2) << "\n";
    }
    return exit_code;
  });
}
